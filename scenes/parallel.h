// The one way sgcal runs independent work items in parallel.
//
// ParallelForOrdered(n, threads, work, consume) calls work(i) for every i in
// [0, n) on `threads` worker threads, and consume(i) on the calling thread
// in increasing order of i, each as soon as work(i) and every earlier item
// are done. Whatever the thread count, consume sees the same sequence, so
// results assembled there are the same bytes on 1 or 64 threads.
//
// The first exception (in item order) from work or consume stops the loop:
// items not started are skipped, running ones finish, then it is rethrown.
// With threads <= 1 everything runs on the calling thread, work(i) then
// consume(i).
#pragma once

#include <cstddef>
#include <functional>

namespace sgcal {

void ParallelForOrdered(std::size_t n, int threads, const std::function<void(std::size_t)>& work,
                        const std::function<void(std::size_t)>& consume = {});

}  // namespace sgcal
