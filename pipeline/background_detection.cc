#include "pipeline/background_detection.h"

#include <pthread.h>
#include <sched.h>

#include <chrono>

#include <opencv2/core/utility.hpp>

#include "pipeline/log.h"
#include "scenes/errors.h"

namespace sgcal {

BackgroundDetection::BackgroundDetection(const Scene& scene, const DetectDatasetOptions& options,
                                         bool score_against_truth)
    : scene_(scene), options_(options), score_against_truth_(score_against_truth) {
  if (const std::string invalid = options_.Validate(); !invalid.empty())
    throw InputError("detector options: " + invalid);
  CreateOverlayFolder(options_);
  // OpenCV's own worker threads (its parallel loops inside the detector) take
  // the scheduling class of the thread that starts them: start them here, at
  // normal priority, before an idle worker's first OpenCV call could.
  cv::parallel_for_(cv::Range(0, 4 * std::max(1, cv::getNumThreads())),
                    [](const cv::Range&) { std::this_thread::sleep_for(std::chrono::microseconds(200)); });
  for (int k = 0; k < options_.threads; ++k) idle_workers_.emplace_back([this] { IdleWorker(); });
}

BackgroundDetection::~BackgroundDetection() { Stop(); }

void BackgroundDetection::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finishing_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  for (std::thread& w : idle_workers_)
    if (w.joinable()) w.join();
}

void BackgroundDetection::FrameWritten(std::size_t index, const std::string& root_dir, const DatasetEntry& entry,
                                       GrayImage&& pixels) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool keep = !pixels.values.empty() && queued_with_pixels_ < kFramesKeptInMemory;
    queued_with_pixels_ += keep;
    queue_.push_back(Job{index, root_dir, entry, keep ? std::move(pixels) : GrayImage{}});
  }
  wake_.notify_one();
}

void BackgroundDetection::PopLocked(Job* job) {
  *job = std::move(queue_.front());
  queue_.pop_front();
  queued_with_pixels_ -= !job->pixels.values.empty();
}

void BackgroundDetection::Process(const Job& job) {
  Result r;
  try {
    DatasetManifest at;  // the frame's files where they lie now (the dataset's staging folder)
    at.dir = job.root_dir;
    cv::Mat grey;  // the image as the detector read it, for the truth's contrast (read once)
    r.observation = DetectDatasetFrame(at, job.entry, scene_, options_, score_against_truth_ ? &grey : nullptr,
                                       job.pixels.values.empty() ? nullptr : &job.pixels);
    if (score_against_truth_) r.truth = EvaluateFrameAgainstTruth(at, &job.entry, r.observation, grey);
  } catch (...) {
    r.error = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  results_[job.index] = std::move(r);
}

void BackgroundDetection::IdleWorker() {
  // SCHED_IDLE: this thread runs only when a core has nothing else to run.
  // Where the system refuses, it stays at normal priority (the same results,
  // a slower render).
  sched_param param{};
  param.sched_priority = 0;
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &param) != 0)
    LogDebug("background detection: SCHED_IDLE refused; detecting at normal priority");
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return finishing_ || !queue_.empty(); });
      if (finishing_) return;
      PopLocked(&job);
    }
    Process(job);
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_in_background_;
  }
}

void BackgroundDetection::Finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finishing_ = true;  // the idle workers finish the frame they hold and stop
  }
  wake_.notify_all();
  // The idle workers' frames in hand must not starve behind other programs'
  // threads now that we wait for them: back to the normal class. Linux lets
  // a process do so with CAP_SYS_NICE or an RLIMIT_NICE of 20; otherwise they
  // finish at idle priority (the same results, later on a busy machine).
  sched_param normal{};
  normal.sched_priority = 0;
  for (std::thread& w : idle_workers_)
    if (w.joinable() && pthread_setschedparam(w.native_handle(), SCHED_OTHER, &normal) != 0)
      LogDebug("background detection: a worker's frame finishes at idle priority (no permission to raise it)");
  // What is waiting, at the caller's priority: new threads inherit it.
  const auto drain = [this] {
    for (;;) {
      Job job;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (queue_.empty()) return;
        PopLocked(&job);
      }
      Process(job);
    }
  };
  std::vector<std::thread> helpers;
  for (int k = 1; k < options_.threads; ++k) helpers.emplace_back(drain);
  drain();
  for (std::thread& h : helpers) h.join();
  for (std::thread& w : idle_workers_)
    if (w.joinable()) w.join();
}

BackgroundDetection::Results BackgroundDetection::Take(std::size_t frames) {
  std::lock_guard<std::mutex> lock(mutex_);
  SGCAL_CHECK(results_.size() == frames, "every frame handed over and done before Take()");
  Results out;
  out.observations.reserve(frames);
  if (score_against_truth_) out.truth.reserve(frames);
  for (auto& [index, r] : results_) {
    SGCAL_CHECK(index == out.observations.size(), "frames handed over as 0..n-1");
    if (r.error) std::rethrow_exception(r.error);
    out.observations.push_back(std::move(r.observation));
    if (score_against_truth_) out.truth.push_back(std::move(r.truth));
  }
  results_.clear();
  return out;
}

int BackgroundDetection::frames_in_background() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_in_background_;
}

}  // namespace sgcal
