#include "scenes/parallel.h"

#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace sgcal {

void ParallelForOrdered(std::size_t n, int threads, const std::function<void(std::size_t)>& work,
                        const std::function<void(std::size_t)>& consume) {
  if (threads <= 1 || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) {
      work(i);
      if (consume) consume(i);
    }
    return;
  }
  std::mutex mu;
  std::condition_variable cv;
  std::vector<char> ready(n, 0);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  auto worker = [&] {
    for (std::size_t i = next++; i < n && !stop; i = next++) {
      try {
        work(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        ready[i] = 1;
      }
      cv.notify_all();
    }
  };
  std::vector<std::thread> pool;
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(threads), n);
  for (std::size_t t = 0; t < workers; ++t) pool.emplace_back(worker);
  std::exception_ptr first;
  for (std::size_t i = 0; i < n && !first; ++i) {
    {
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return ready[i] != 0; });
    }
    if (errors[i]) {
      first = errors[i];
      break;
    }
    try {
      if (consume) consume(i);
    } catch (...) {
      first = std::current_exception();
    }
  }
  stop = true;
  for (std::thread& t : pool) t.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace sgcal
