#include "pipeline/dataset_command.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "pipeline/log.h"
#include "pipeline/training_dataset.h"
#include "scenes/dataset_spec.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

struct DatasetArgs {
  std::int64_t count = 0;
  std::string out, scene_file, spec_file, shard = "0/1", backend = "osmesa";
  std::optional<std::uint64_t> seed;
  int workers = 2;
  bool print_default_spec = false;
};

// Progress with rate and ETA on stderr, at most twice a second (and at the end).
DatasetProgress RateProgress() {
  const auto start = std::chrono::steady_clock::now();
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(start);
  auto first_done = std::make_shared<std::int64_t>(-1);
  const bool terminal = isatty(fileno(stderr)) != 0;
  return [=](std::int64_t done, std::int64_t total) {
    if (GetLogLevel() < LogLevel::kInfo) return;
    const auto now = std::chrono::steady_clock::now();
    if (*first_done < 0) *first_done = done - 1;
    if (done != total && now - *last < std::chrono::milliseconds(terminal ? 500 : 10000)) return;
    *last = now;
    const double s = std::chrono::duration<double>(now - start).count();
    const double rate = s > 0 ? static_cast<double>(done - *first_done) / s : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    std::fprintf(stderr, "%ssgcal: dataset %lld/%lld frames, %.2f frames/s, ETA %.0f s%s", terminal ? "\r" : "",
                 static_cast<long long>(done), static_cast<long long>(total), rate, eta,
                 terminal && done != total ? "" : "\n");
  };
}

void RunDataset(const DatasetArgs& a) {
  if (a.print_default_spec) {
    std::fputs(DefaultDatasetSpecYaml().c_str(), stdout);
    return;
  }
  if (a.count <= 0) throw InputError("dataset: --count: expected a number of frames >= 1 (or --print-default-spec)");
  if (a.out.empty()) throw InputError("dataset: --out: expected the dataset folder");
  TrainingDatasetOptions o;
  o.count = a.count;
  ParseShard(a.shard, &o.shard_index, &o.shard_count);
  o.workers = a.workers;
  o.backend = a.backend;
  const Scene base = a.scene_file.empty() ? DefaultScene() : LoadSceneFile(a.scene_file);
  o.seed = a.seed.value_or(base.seed);
  const DatasetSpec spec = a.spec_file.empty() ? DatasetSpec{} : LoadDatasetSpecFile(a.spec_file);
  if (std::string e = o.Validate(); !e.empty()) throw InputError("dataset: " + e);
  const auto [first, last] = ShardRange(o.count, o.shard_index, o.shard_count);
  LogInfo("dataset: frames {}..{} of {} (shard {}/{}), seed {}, platform {}, {} worker(s), into {}", first, last - 1,
          o.count, o.shard_index, o.shard_count, o.seed,
          spec.platform_source == "random" ? "random per frame" : "of scene '" + base.name + "'", o.workers, a.out);
  const TrainingDatasetSummary s = GenerateTrainingDataset(base, spec, o, a.out, RateProgress());
  if (s.rendered == 0 && s.seconds == 0.0)
    std::printf("%s: already complete (%lld frames); nothing to do\n", a.out.c_str(), static_cast<long long>(s.frames));
  else
    std::printf("%s: %s\n", a.out.c_str(), s.BriefReport().c_str());
}

}  // namespace

void AddDatasetCommand(CLI::App& app) {
  auto a = std::make_shared<DatasetArgs>();
  CLI::App* cmd = app.add_subcommand(
      "dataset",
      "Render a randomised training dataset: --count frames, frame i drawn from (seed, i) alone (platform, pose, "
      "camera, lens, lights, materials, background, sensor; --print-default-spec lists every key), each with its "
      "image, exact truth JSON, instance mask, depth, joint keypoints, outline lines and leg axes; then manifest.json "
      "(SHA-256 checksums), coco.json and splits.json. Interrupted runs resume with the same command; shards "
      "(--shard I/K) merge into the bytes of one run.");
  cmd->add_option("--count", a->count, "Frames in the whole dataset (all shards)");
  cmd->add_option("--out", a->out, "Dataset folder: new or empty, or an unfinished run of this same command");
  cmd->add_option("--scene", a->scene_file,
                  "Base scene (YAML): its platform, cameras, lights and materials when the spec's platform.source is "
                  "'scene'; its seed is the default --seed (default: the built-in 'deltalab')");
  cmd->add_option("--seed", a->seed, "Seed of every draw (default: the scene's)");
  cmd->add_option("--randomize", a->spec_file, "Randomisation spec (YAML); omitted keys keep their defaults");
  cmd->add_option("--shard", a->shard, "Render only shard I of K (0 <= I < K): frames [I N / K, (I + 1) N / K)");
  cmd->add_option("--workers", a->workers, "Rendering threads, each with its own GL context (default 2)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--backend", a->backend, "OpenGL backend: osmesa (default) or egl")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  cmd->add_flag("--print-default-spec", a->print_default_spec,
                "Print the default randomisation spec, every key documented, and exit");

  auto shards = std::make_shared<std::vector<std::string>>();
  auto merge_out = std::make_shared<std::string>();
  CLI::App* merge = cmd->add_subcommand(
      "merge", "Merge the K finished shards of one dataset into --out: the same bytes as one run of all frames");
  merge->add_option("--out", *merge_out, "The merged dataset's folder (new or empty)")->required();
  merge->add_option("shards", *shards, "The shard folders (all K of them, any order)")->required();
  merge->callback([shards, merge_out] {
    const TrainingDatasetSummary s = MergeTrainingDatasets(*shards, *merge_out);
    std::printf("%s: %lld frames from %zu shards (%lld copied now) in %.1f s\n", merge_out->c_str(),
                static_cast<long long>(s.frames), shards->size(), static_cast<long long>(s.rendered), s.seconds);
  });

  auto verify_dir = std::make_shared<std::string>();
  CLI::App* verify = cmd->add_subcommand(
      "verify", "Check a dataset: every file of the manifest present and matching its SHA-256, no frame missing or "
                "repeated, nothing unlisted, the COCO file and the splits complete. Exit 1 naming each problem.");
  verify->add_option("dir", *verify_dir, "The dataset folder")->required();
  verify->callback([verify_dir] {
    const DatasetVerification v = VerifyTrainingDataset(*verify_dir);
    for (const std::string& p : v.problems) std::fprintf(stderr, "sgcal: %s: %s\n", verify_dir->c_str(), p.c_str());
    if (!v.problems.empty())
      throw RunError(fmt::format("dataset verify {}: {} problem(s) in {} frames", *verify_dir, v.problems.size(),
                                 v.frames));
    std::printf("%s: %lld frames, %lld files, every checksum matches\n", verify_dir->c_str(),
                static_cast<long long>(v.frames), static_cast<long long>(v.files));
  });
  cmd->callback([a, merge, verify] {
    if (merge->parsed() || verify->parsed()) return;
    RunDataset(*a);
  });
}

}  // namespace sgcal
