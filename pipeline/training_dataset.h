// Training datasets (`sgcal dataset`; docs/commands/dataset.md, layout in
// docs/file-formats.md): N frames, frame i drawn from (seed, i) alone
// (scenes/dataset_spec.h), each with its image, exact truth, instance mask,
// depth, keypoints and axes; then a manifest with SHA-256 checksums, a COCO
// file and the train/val/test split.
//
// One folder, one dataset, written so that any interruption can be resumed:
//  - a run marker (.sgcal-dataset-run.json: seed, count, shard, checksums of
//    the scene and the spec) is written first; a folder holding another run,
//    another dataset or other files is refused (InputError, nothing touched);
//  - every file is written atomically and a frame's truth JSON last, holding
//    the checksums of its other files: a frame is done when its truth is there;
//  - the same command again skips done frames, removes only its own stale
//    temporary files, and the result is byte-identical to an uninterrupted run;
//  - when every frame is done, coco.json, splits.json and manifest.json are
//    streamed from the truth files (memory does not grow with N) and the
//    marker is removed.
// A shard I/K holds frames [I N / K, (I + 1) N / K); merging K shards gives
// the bytes of one run. Workers render in parallel, each with its own GL
// context; the bytes do not depend on how many.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scenes/dataset_spec.h"
#include "scenes/scene.h"

namespace sgcal {

struct TrainingDatasetOptions {
  std::int64_t count = 0;      // frames of the whole dataset (all shards)
  std::uint64_t seed = 1;
  int shard_index = 0;         // I in [0, K)
  int shard_count = 1;         // K
  int workers = 2;             // rendering threads, each with its own GL context
  std::string backend = "osmesa";
  std::string Validate() const;  // empty when usable
};

// "I/K" with 0 <= I < K (both integers): InputError naming --shard otherwise.
void ParseShard(const std::string& text, int* index, int* count);

// Frames [first, last) of shard I of K over N frames.
std::pair<std::int64_t, std::int64_t> ShardRange(std::int64_t count, int shard_index, int shard_count);

struct TrainingDatasetSummary {
  std::int64_t frames = 0;     // in this folder
  std::int64_t rendered = 0;   // this run (the rest were done before)
  double seconds = 0.0;
  double render_seconds = 0.0;  // summed over workers: inside Renderer::Render
  std::string renderer;
  std::string BriefReport() const;
};

// Progress: frames done (of this folder), total, called from any worker.
using DatasetProgress = std::function<void(std::int64_t done, std::int64_t total)>;

TrainingDatasetSummary GenerateTrainingDataset(const Scene& base, const DatasetSpec& spec,
                                               const TrainingDatasetOptions& options, const std::string& out_dir,
                                               const DatasetProgress& progress = {});

// Copies the frames of the shards (each a finished shard folder, checksums
// checked) into out_dir and writes the index of the whole dataset. The shards
// must share seed, count, scene and spec and be exactly 0..K-1 of one K.
TrainingDatasetSummary MergeTrainingDatasets(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

struct DatasetVerification {
  std::int64_t frames = 0, files = 0;
  std::vector<std::string> problems;  // empty when the dataset is whole
};

// Every file of the manifest present with its checksum, frame ids the
// shard's range exactly once, the COCO file and the splits consistent.
DatasetVerification VerifyTrainingDataset(const std::string& dir);

}  // namespace sgcal
