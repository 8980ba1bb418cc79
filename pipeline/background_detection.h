// Detection overlapped with rendering (`sgcal run`).
//
// While a dataset renders, the machine is not quite busy: llvmpipe's threads
// wait on the main thread's draws and read-backs, so 2 cores run ~1.75 busy.
// That is enough to detect every frame meanwhile. Each frame is handed over
// as soon as its image and truth are on disk (DatasetOptions::frame_written),
// then detected (vision/detect_dataset.h, DetectDatasetFrame) and scored
// against the truth (pipeline/detection_truth.h) by workers in the Linux
// SCHED_IDLE class: they get only the CPU time nothing else wants, so the
// render is not slowed. When the render is done, Finish() gives the frames
// still waiting to workers of normal priority, and puts the idle workers'
// frames in hand back in the normal class where Linux allows it (root,
// CAP_SYS_NICE or RLIMIT_NICE 20; else those few frames finish at idle
// priority, which on a machine kept busy by other programs can take seconds).
//
// The results do not depend on which worker took a frame, or when: every
// frame is detected on its own and the results are kept in frame order, so
// the observations are the bytes `sgcal detect` writes for the same dataset.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "io/dataset_file.h"
#include "io/image_io.h"
#include "io/observations.h"
#include "pipeline/detection_truth.h"
#include "scenes/scene.h"
#include "vision/detect_dataset.h"

namespace sgcal {

class BackgroundDetection {
 public:
  // `scene`: the a priori model the detector predicts with (kept by reference:
  // it must outlive this object). options.threads workers; the truth scored
  // too when score_against_truth.
  BackgroundDetection(const Scene& scene, const DetectDatasetOptions& options, bool score_against_truth);
  ~BackgroundDetection();  // stops: frames not started are dropped, running ones finish
  BackgroundDetection(const BackgroundDetection&) = delete;
  BackgroundDetection& operator=(const BackgroundDetection&) = delete;

  // Frame `index` of the dataset (its place in the manifest) lies under
  // root_dir; `pixels`, the image file's content (DatasetOptions::
  // frame_written), is kept for the detector while few frames wait (at most
  // kFramesKeptInMemory, ~1.5 MB each), else the file is read back. Thread-
  // safe; any order.
  void FrameWritten(std::size_t index, const std::string& root_dir, const DatasetEntry& entry, GrayImage&& pixels = {});
  static constexpr int kFramesKeptInMemory = 16;

  // Blocks until every frame handed over is done: what is waiting goes to
  // options.threads workers of normal priority (the calling thread among
  // them). A frame's error is kept for Take(), not thrown here.
  void Finish();

  // After Finish(), once: the frames 0..frames-1 in order, with their shares
  // of the truth summary (empty unless score_against_truth). Rethrows the
  // first frame's error (in frame order); SGCAL_CHECK that every frame was
  // handed over.
  struct Results {
    std::vector<FrameObservation> observations;
    std::vector<DetectionTruthFrame> truth;
  };
  Results Take(std::size_t frames);

  int frames_in_background() const;  // frames the idle-class workers did (all but the last few, usually)

 private:
  struct Job {
    std::size_t index = 0;
    std::string root_dir;
    DatasetEntry entry;
    GrayImage pixels;  // empty: read the file
  };
  struct Result {
    FrameObservation observation;
    DetectionTruthFrame truth;
    std::exception_ptr error;
  };
  void PopLocked(Job* job);  // the queue's front, mutex_ held
  void Process(const Job& job);
  void IdleWorker();
  void Stop();

  const Scene& scene_;
  const DetectDatasetOptions options_;
  const bool score_against_truth_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> queue_;
  int queued_with_pixels_ = 0;
  std::map<std::size_t, Result> results_;
  bool finishing_ = false;
  int done_in_background_ = 0;
  std::vector<std::thread> idle_workers_;
};

}  // namespace sgcal
