#include "pipeline/training_dataset.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/checksum.h"
#include "io/coco_rle.h"
#include "io/image_io.h"
#include "io/json_file.h"
#include "pipeline/log.h"
#include "render/frame_output.h"
#include "render/ground_truth.h"
#include "render/renderer.h"
#include "scenes/errors.h"
#include "scenes/kinematics.h"
#include "scenes/outline_visibility.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr const char* kRunMarker = ".sgcal-dataset-run.json";
constexpr std::int64_t kMaxFrames = 100'000'000;
const char* const kFrameFolders[] = {"images", "masks", "depth", "truth"};

// What makes two runs the same dataset (shard included).
struct RunIdentity {
  std::uint64_t seed = 0;
  std::int64_t count = 0;
  int shard_index = 0, shard_count = 1;
  std::string scene_sha256, spec_sha256;
  json ToJson() const {
    return {{"format", "sgcal-dataset-run"}, {"version", 1},           {"seed", seed},
            {"count", count},                {"shard", {shard_index, shard_count}},
            {"scene_sha256", scene_sha256},  {"spec_sha256", spec_sha256}};
  }
};

std::string FrameId(std::int64_t index, std::int64_t count) {
  const int width = std::max(6, static_cast<int>(fmt::format("{}", std::max<std::int64_t>(count - 1, 0)).size()));
  return fmt::format("{:0{}d}", index, width);
}

struct FramePaths {
  std::string id, image, mask, depth, truth;  // relative to the dataset folder
};

FramePaths PathsOf(std::int64_t index, std::int64_t count) {
  const std::string id = FrameId(index, count);
  return {id, "images/" + id + ".png", "masks/" + id + ".png", "depth/" + id + ".exr", "truth/" + id + ".json"};
}

bool FolderIsEmpty(const fs::path& dir) {
  std::error_code ec;
  return fs::directory_iterator(dir, ec) == fs::directory_iterator();
}

// The first differing field of two identities, for the message.
std::string IdentityDifference(const json& found, const json& wanted) {
  for (const auto& [key, value] : wanted.items())
    if (!found.contains(key) || found[key] != value)
      return fmt::format("field '{}': this run has {}, the folder's has {}", key, value.dump(),
                         found.contains(key) ? found[key].dump() : "none");
  return "";
}

enum class FolderState { kFresh, kResume, kComplete };

// An exclusive flock(2) on the run marker for as long as this process writes
// the folder: a second sgcal on the same folder is refused instead of racing
// (the kernel releases the lock when the process dies, kill -9 included).
class FolderLock {
 public:
  FolderLock() = default;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock() {
    if (fd_ >= 0) close(fd_);
  }
  void Acquire(const fs::path& marker, const std::string& option, const fs::path& dir) {
    fd_ = open(marker.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw RunError(fmt::format("{}: cannot open the run marker to lock it", marker.string()));
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0)
      throw InputError(fmt::format("{} {}: another sgcal is writing this folder now; wait for it or stop it", option,
                                   dir.string()));
  }

 private:
  int fd_ = -1;
};

// Claims `dir` for the run `id` (see the header): creates it, or resumes the
// same run, or finds it complete; refuses anything else without touching it.
FolderState OpenDatasetFolder(const fs::path& dir, const RunIdentity& id, const std::string& scene_yaml,
                              const std::string& spec_yaml, const std::string& option, FolderLock& lock) {
  std::error_code ec;
  const json wanted = id.ToJson();
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(fmt::format("{} {}: not a folder (expected a new or empty folder for the dataset)", option,
                                 dir.string()));
  FolderState state = FolderState::kFresh;
  if (fs::exists(dir / kRunMarker, ec)) {
    const json found = ReadJsonFile((dir / kRunMarker).string(), "sgcal-dataset-run");
    if (const std::string d = IdentityDifference(found, wanted); !d.empty())
      throw InputError(fmt::format("{} {}: holds an unfinished run of another dataset ({}); finish it with its own "
                                   "command or choose another folder",
                                   option, dir.string(), d));
    state = FolderState::kResume;
  } else if (fs::exists(dir, ec) && !FolderIsEmpty(dir)) {
    const fs::path manifest = dir / "manifest.json";
    if (fs::exists(manifest, ec)) {
      const json m = ReadJsonFile(manifest.string(), "sgcal-dataset");
      const json found = m.contains("run") ? m["run"] : json::object();
      if (const std::string d = IdentityDifference(found, wanted); d.empty()) return FolderState::kComplete;
      else
        throw InputError(fmt::format("{} {}: holds another dataset ({}); nothing was changed: choose a new or empty "
                                     "folder",
                                     option, dir.string(), d));
    }
    std::string first;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      first = e.path().filename().string();
      break;
    }
    throw InputError(fmt::format("{} {}: not empty (it holds '{}', and no dataset run of sgcal); nothing was "
                                 "changed: choose a new or empty folder",
                                 option, dir.string(), first));
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("{} {}: cannot create the folder ({})", option, dir.string(), ec.message()));
  // The marker first: from here on the folder is this run's, and an interruption can be resumed.
  if (state == FolderState::kFresh) WriteTextFileAtomic((dir / kRunMarker).string(), wanted.dump(2) + "\n");
  lock.Acquire(dir / kRunMarker, option, dir);
  for (const char* sub : kFrameFolders) fs::create_directories(dir / sub);
  WriteTextFileAtomic((dir / "scene.yaml").string(), scene_yaml);
  WriteTextFileAtomic((dir / "spec.yaml").string(), spec_yaml);
  // Stale temporary files of an interrupted run (io/atomic_file.h names them ".<stem>.tmp-<pid><ext>").
  for (const fs::path& sub : {dir, dir / "images", dir / "masks", dir / "depth", dir / "truth"})
    for (const auto& e : fs::directory_iterator(sub, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos) fs::remove(e.path(), ec);
    }
  return state;
}

// "{ ...\n}" -> "{ ..." so that more members can be streamed after the dumped ones.
void OpenObject(std::string& dumped) {
  SGCAL_CHECK(!dumped.empty() && dumped.back() == '}', "OpenObject: expected a dumped JSON object");
  dumped.pop_back();
  while (!dumped.empty() && dumped.back() == '\n') dumped.pop_back();
}

json Vec3Json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// A joint centre as a COCO keypoint: 2 visible, 1 in the image but hidden, 0
// behind the camera or outside the image. The centre lies inside its joint
// ball: it is visible when the ray to it meets nothing before it enters the
// ball(s) holding it (solids holding the centre do not count as hiding it).
json Keypoint(const PinholeIntrinsics& k, const std::vector<CameraSolid>& solids, const Vec3& P) {
  if (!(P.z() > 0.0)) return {0.0, 0.0, 0};
  const Vec2 px = k.Project(P);
  if (!(px.x() >= -0.5 && px.x() <= k.width - 0.5 && px.y() >= -0.5 && px.y() <= k.height - 0.5))
    return {px.x(), px.y(), 0};
  const double t_point = P.norm();
  const Vec3 d = P / t_point;
  auto holds = [&](const CameraSolid& s) {
    return s.kind == Solid::Kind::kSphere && (P - s.p).norm() <= s.radius_m * (1.0 + 1e-9);
  };
  double entry = t_point;
  for (const CameraSolid& s : solids)
    if (holds(s)) entry = std::min(entry, RayDistance(s, d));
  bool hidden = false;
  for (const CameraSolid& s : solids)
    if (!holds(s) && RayDistance(s, d) < entry * (1.0 - 1e-9)) hidden = true;
  return {px.x(), px.y(), hidden ? 1 : 2};
}

json PlatformJson(const Platform& p) {
  json A = json::array(), B = json::array(), q0 = json::array();
  for (int j = 0; j < 6; ++j) {
    A.push_back(Vec3Json(p.A_in_base(j)));
    B.push_back(Vec3Json(p.B_in_effector(j)));
    q0.push_back(p.q0_m(j));
  }
  return {{"A_in_base", A},
          {"B_in_effector", B},
          {"q0", q0},
          {"q_min", p.q_min_m()},
          {"q_max", p.q_max_m()},
          {"leg_radius", p.leg().radius_m},
          {"section_start", p.leg().section_start_m},
          {"section_end", p.leg().section_end_m}};
}

struct FrameContext {
  const Scene& base;
  const DatasetSpec& spec;
  std::uint64_t seed;
  std::int64_t count;
  fs::path dir;
  int sensor_threads;  // 2 with one worker (both cores), else 1: the bytes do not depend on it
};

// Renders frame `index` and writes its files, the truth last. Returns the seconds inside the renderer.
double WriteFrame(Renderer& renderer, const FrameContext& c, std::int64_t index) {
  const DatasetFrame f = DrawDatasetFrame(c.spec, c.base, c.seed, index);
  const FramePaths paths = PathsOf(index, c.count);
  const Camera& cam = f.scene.cameras[static_cast<size_t>(f.camera_placement)];
  const auto t0 = std::chrono::steady_clock::now();
  const RenderedImage image = RenderCameraImage(renderer, f.scene, cam, f.T_base_effector);
  const double render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto since = [](std::chrono::steady_clock::time_point t) {
    return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  auto t1 = std::chrono::steady_clock::now();
  const LegState legs = InverseKinematics(f.scene.platform, f.T_base_effector);
  // Every frame has its own pose: pose_index is the frame index.
  FrameTruth truth = ComputeFrameTruth(f.scene, f.camera_placement, static_cast<int>(index), 0, f.T_base_effector,
                                       legs.encoder_m);
  truth.id = paths.id;
  const bool sensor = renderer.options().shading == Shading::kPhotoreal && f.scene.sensor.enabled;
  const double truth_ms = since(t1);
  t1 = std::chrono::steady_clock::now();
  const StoredValues stored =
      ToStoredValues(image, f.scene, sensor, static_cast<std::uint64_t>(index), c.sensor_threads);
  const double sensor_ms = since(t1);
  t1 = std::chrono::steady_clock::now();

  ImageMetadata meta;
  meta.K = cam.intrinsics.K();
  meta.T_camera_base = truth.T_camera_base.matrix();
  meta.description = paths.id;
  const std::string image_path = (c.dir / paths.image).string(), mask_path = (c.dir / paths.mask).string(),
                    depth_path = (c.dir / paths.depth).string();
  WriteGrayImage(image_path, image.width, image.height, stored.values, stored.bits, meta);
  WriteGrayImage(mask_path, image.width, image.height, std::vector<std::uint16_t>(image.mask.begin(), image.mask.end()),
                 8, meta);
  WriteFloatExr(depth_path, image.width, image.height, image.depth_m, meta);
  const double write_ms = since(t1);
  t1 = std::chrono::steady_clock::now();

  json t = TruthToJson(truth);
  t["image"] = ImageTruthJson(paths.image, stored.bits, renderer.options());
  t["sensor"] = sensor ? SensorToJson(f.scene.sensor) : json(nullptr);
  t["mask"] = {{"path", paths.mask}, {"values", "leg index 1..6 at the pixel centre, 0 elsewhere"}};
  t["depth"] = {{"path", paths.depth}, {"unit", "m along the camera z axis at the pixel centre, 0 for background"}};
  t["dataset"] = {{"index", index}, {"split", f.split}, {"frame_seed", f.scene.seed}};
  t["platform"] = PlatformJson(f.scene.platform);
  const std::vector<CameraSolid> solids =
      SolidsInCamera(f.scene.platform, f.T_base_effector, truth.T_camera_base, f.scene.distractors);
  for (size_t j = 0; j < 6; ++j) {
    const LegTruth& l = truth.legs[j];
    json& leg = t["legs"][j];
    leg["A_px"] = Keypoint(cam.intrinsics, solids, l.A_camera);
    leg["B_px"] = Keypoint(cam.intrinsics, solids, l.B_camera);
    leg["plucker_camera"] = {{"u", Vec3Json(l.u_camera)}, {"m", Vec3Json(l.A_camera.cross(l.u_camera))}};
    const MaskRle rle = EncodeMaskRle(image.mask, image.width, image.height, static_cast<std::uint8_t>(l.index));
    leg["mask_area_px"] = rle.area;
    leg["mask_bbox_px"] = rle.area ? json{rle.x0, rle.y0, rle.x1 - rle.x0 + 1, rle.y1 - rle.y0 + 1} : json(nullptr);
    leg["mask_rle"] = {{"size", {rle.height, rle.width}}, {"counts", rle.counts}};
  }
  t["files"] = {{"image", Sha256File(image_path)}, {"mask", Sha256File(mask_path)}, {"depth", Sha256File(depth_path)}};
  WriteTextFileAtomic((c.dir / paths.truth).string(), t.dump(1) + "\n");
  LogDebug("dataset frame {}: render {:.0f} ms, truth {:.1f} ms, sensor {:.1f} ms, image/mask/depth files {:.1f} ms, "
           "annotations + checksums + truth file {:.1f} ms",
           paths.id, 1e3 * render_s, truth_ms, sensor_ms, write_ms, since(t1));
  return render_s;
}

// Streams manifest.json, coco.json and splits.json from the truth files of
// frames [first, last), then removes the run marker.
void WriteIndex(const fs::path& dir, const RunIdentity& id, const DatasetSpec& spec, std::int64_t first,
                std::int64_t last) {
  const std::string manifest_path = (dir / "manifest.json").string(), coco_path = (dir / "coco.json").string(),
                    splits_path = (dir / "splits.json").string();
  const std::string manifest_tmp = TemporaryPathBeside(manifest_path), coco_tmp = TemporaryPathBeside(coco_path),
                    annotations_tmp = TemporaryPathBeside((dir / "coco-annotations.json").string()),
                    splits_tmp = TemporaryPathBeside(splits_path);
  std::ofstream manifest(manifest_tmp, std::ios::binary), coco(coco_tmp, std::ios::binary),
      annotations(annotations_tmp, std::ios::binary);
  if (!manifest || !coco || !annotations) throw RunError(fmt::format("{}: cannot write the index files", dir.string()));

  json header = {{"format", "sgcal-dataset"}, {"version", 1},       {"kind", "training"},
                 {"seed", id.seed},           {"count", id.count},  {"scene", "scene.yaml"},
                 {"spec", "spec.yaml"},       {"coco", "coco.json"}, {"splits", "splits.json"},
                 {"run", id.ToJson()}};
  if (id.shard_count > 1) header["shard"] = {{"index", id.shard_index}, {"count", id.shard_count}, {"first", first},
                                             {"last", last}};
  std::string h = header.dump(1);
  OpenObject(h);  // the frames follow
  manifest << h << ",\n \"frames\": [";
  coco << "{\"info\": " << json{{"description", "sgcal training dataset"}, {"version", "1"}, {"seed", id.seed}}.dump()
       << ",\n \"licenses\": [],\n \"categories\": "
       << json::array({{{"id", 1},
                        {"name", "leg"},
                        {"supercategory", "stewart_gough_platform"},
                        {"keypoints", {"A", "B"}},
                        {"skeleton", json::array({json::array({1, 2})})}}})
              .dump()
       << ",\n \"images\": [";
  bool first_annotation = true;
  for (std::int64_t i = first; i < last; ++i) {
    const FramePaths p = PathsOf(i, id.count);
    const std::string truth_path = (dir / p.truth).string();
    const json t = ReadJsonFile(truth_path, "sgcal-truth");
    const json& cam = t["camera"];
    const json entry = {{"id", p.id},
                        {"index", i},
                        {"split", t["dataset"]["split"]},
                        {"image", p.image},
                        {"truth", p.truth},
                        {"mask", p.mask},
                        {"depth", p.depth},
                        {"camera", cam["name"]},
                        {"camera_placement", t["camera_placement"]},
                        {"pose_index", t["pose_index"]},
                        {"shot_index", t["shot_index"]},
                        {"sha256",
                         {{"image", t["files"]["image"]},
                          {"mask", t["files"]["mask"]},
                          {"depth", t["files"]["depth"]},
                          {"truth", Sha256File(truth_path)}}}};
    manifest << (i == first ? "\n  " : ",\n  ") << entry.dump();
    const json image = {{"id", i + 1},
                        {"file_name", p.image},
                        {"width", cam["width"]},
                        {"height", cam["height"]},
                        {"sgcal_id", p.id},
                        {"split", t["dataset"]["split"]}};
    coco << (i == first ? "\n  " : ",\n  ") << image.dump();
    for (const json& leg : t["legs"]) {
      if (leg["mask_area_px"].get<std::uint64_t>() == 0) continue;
      json kp = json::array();
      int visible = 0;
      for (const char* joint : {"A_px", "B_px"}) {
        const json& k = leg[joint];
        kp.push_back(k[0]);
        kp.push_back(k[1]);
        kp.push_back(k[2]);
        visible += k[2].get<int>() > 0;
      }
      const json a = {{"id", i * 6 + leg["index"].get<int>()},
                      {"image_id", i + 1},
                      {"category_id", 1},
                      {"iscrowd", 0},
                      {"segmentation", leg["mask_rle"]},
                      {"area", leg["mask_area_px"]},
                      {"bbox", leg["mask_bbox_px"]},
                      {"keypoints", kp},
                      {"num_keypoints", visible},
                      {"sgcal",
                       {{"leg", leg["index"]},
                        {"in_view", leg["in_view"]},
                        {"lines_px", leg["lines_px"]},
                        {"segments_px", leg["segments_px"]},
                        {"visible_segments_px", leg.contains("visible_segments_px") ? leg["visible_segments_px"] : json(nullptr)},
                        {"visible_runs", leg.contains("visible_runs") ? leg["visible_runs"] : json(nullptr)},
                        {"plucker_camera", leg["plucker_camera"]}}}};
      annotations << (first_annotation ? "\n  " : ",\n  ") << a.dump();
      first_annotation = false;
    }
  }
  manifest << "\n ]\n}\n";
  annotations.close();
  coco << "\n ],\n \"annotations\": [";
  {
    std::ifstream in(annotations_tmp, std::ios::binary);
    // (operator<< of an empty buffer sets failbit: a run with no leg in sight has no annotation)
    if (in.peek() != std::ifstream::traits_type::eof()) coco << in.rdbuf();
  }
  coco << "\n ]\n}\n";
  manifest.close();
  coco.close();
  std::error_code ec;
  fs::remove(annotations_tmp, ec);
  if (!manifest || !coco) throw RunError(fmt::format("{}: writing the index files failed", dir.string()));

  std::string splits = json{{"format", "sgcal-dataset-splits"},
                            {"version", 1},
                            {"seed", id.seed},
                            {"fractions", {{"train", spec.train_fraction}, {"val", spec.val_fraction},
                                           {"test", spec.test_fraction}}}}
                           .dump(1);
  OpenObject(splits);
  for (const char* name : {"train", "val", "test"}) {
    splits += fmt::format(",\n \"{}\": [", name);
    bool any = false;
    for (std::int64_t i = first; i < last; ++i)
      if (DatasetSplit(spec, id.seed, i) == name) {
        splits += fmt::format("{}\"{}\"", any ? ", " : "", FrameId(i, id.count));
        any = true;
      }
    splits += "]";
  }
  splits += "\n}\n";
  WriteTextFileAtomic(splits_tmp, splits);
  CommitTemporary(coco_tmp, coco_path);
  CommitTemporary(splits_tmp, splits_path);
  CommitTemporary(manifest_tmp, manifest_path);  // last: the dataset is complete
  fs::remove(dir / kRunMarker, ec);
}

RunIdentity IdentityOf(const TrainingDatasetOptions& o, const std::string& scene_yaml, const std::string& spec_yaml) {
  return {o.seed, o.count, o.shard_index, o.shard_count, Sha256Hex(scene_yaml), Sha256Hex(spec_yaml)};
}

void CopyFileAtomic(const fs::path& from, const fs::path& to) {
  const std::string tmp = TemporaryPathBeside(to.string());
  std::error_code ec;
  fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
  if (ec) throw RunError(fmt::format("{}: cannot copy to {} ({})", from.string(), to.string(), ec.message()));
  CommitTemporary(tmp, to.string());
}

std::string ReadWholeFile(const fs::path& path) {
  return ReadInputFile(path.string(), 16u << 20, "dataset file");
}

}  // namespace

std::string TrainingDatasetOptions::Validate() const {
  if (count < 1 || count > kMaxFrames) return fmt::format("--count: expected 1..{}, got {}", kMaxFrames, count);
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count)
    return fmt::format("--shard: expected I/K with 0 <= I < K, got {}/{}", shard_index, shard_count);
  if (shard_count > count) return fmt::format("--shard: expected at most --count ({}) shards, got {}", count, shard_count);
  if (workers < 1 || workers > 64) return fmt::format("--workers: expected 1..64, got {}", workers);
  if (backend != "osmesa" && backend != "egl") return fmt::format("--backend: expected osmesa or egl, got '{}'", backend);
  return "";
}

void ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  auto number = [&](const std::string& s) -> int {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
      throw InputError(fmt::format("--shard: expected I/K with integers 0 <= I < K, got '{}'", text));
    return std::stoi(s);
  };
  if (slash == std::string::npos) throw InputError(fmt::format("--shard: expected I/K (e.g. 0/4), got '{}'", text));
  *index = number(text.substr(0, slash));
  *count = number(text.substr(slash + 1));
  if (*count < 1 || *index >= *count)
    throw InputError(fmt::format("--shard: expected I/K with 0 <= I < K (shards count from 0), got '{}'", text));
}

std::pair<std::int64_t, std::int64_t> ShardRange(std::int64_t count, int shard_index, int shard_count) {
  return {count * shard_index / shard_count, count * (shard_index + 1) / shard_count};
}

std::string TrainingDatasetSummary::BriefReport() const {
  return fmt::format("{} frames ({} rendered now) in {:.1f} s: {:.2f} frames/s; rendering {:.0f} ms per frame "
                     "(renderer {})",
                     frames, rendered, seconds, seconds > 0 ? static_cast<double>(rendered) / seconds : 0.0,
                     rendered ? 1e3 * render_seconds / static_cast<double>(rendered) : 0.0, renderer);
}

TrainingDatasetSummary GenerateTrainingDataset(const Scene& base, const DatasetSpec& spec,
                                               const TrainingDatasetOptions& o, const std::string& out_dir,
                                               const DatasetProgress& progress) {
  if (std::string e = o.Validate(); !e.empty()) throw InputError("dataset: " + e);
  if (std::string e = spec.Validate(); !e.empty()) throw InputError("dataset spec: " + e);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string scene_yaml = SceneToYaml(base), spec_yaml = DatasetSpecToYaml(spec);
  const RunIdentity id = IdentityOf(o, scene_yaml, spec_yaml);
  const std::int64_t first = ShardRange(o.count, o.shard_index, o.shard_count).first;
  const std::int64_t last = ShardRange(o.count, o.shard_index, o.shard_count).second;
  // Frame 0 drawn up front: a spec that cannot give a frame fails before the folder is touched.
  (void)DrawDatasetFrame(spec, base, o.seed, first);

  const fs::path dir(out_dir);
  TrainingDatasetSummary summary;
  summary.frames = last - first;
  FolderLock folder_lock;
  const FolderState state = OpenDatasetFolder(dir, id, scene_yaml, spec_yaml, "--out", folder_lock);
  if (state == FolderState::kComplete) return summary;

  std::vector<std::int64_t> pending;
  std::error_code ec;
  for (std::int64_t i = first; i < last; ++i)
    if (!fs::exists(dir / PathsOf(i, o.count).truth, ec)) pending.push_back(i);
  const std::int64_t already = (last - first) - static_cast<std::int64_t>(pending.size());

  RenderOptions render;
  render.shading = ParseShading(spec.shading);
  render.samples_per_pixel = spec.samples_per_pixel;
  render.backend = ParseGlBackend(o.backend);
  render.depth = true;
  render.masks = true;
  const FrameContext context{base, spec, o.seed, o.count, dir, o.workers == 1 ? 2 : 1};
  std::atomic<size_t> next{0};
  std::atomic<std::int64_t> done{already};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::exception_ptr error;
  double render_seconds = 0.0;
  const int workers = static_cast<int>(std::min<size_t>(static_cast<size_t>(o.workers), std::max<size_t>(pending.size(), 1)));
  auto work = [&] {
    try {
      Renderer renderer(render);  // its own GL context, current on this thread
      {
        std::lock_guard<std::mutex> lock(mutex);
        summary.renderer = renderer.context().renderer();
      }
      double mine = 0.0;
      for (size_t k = next++; k < pending.size() && !failed; k = next++) {
        mine += WriteFrame(renderer, context, pending[k]);
        const std::int64_t d = ++done;
        if (progress) {
          std::lock_guard<std::mutex> lock(mutex);
          progress(d, last - first);
        }
      }
      std::lock_guard<std::mutex> lock(mutex);
      render_seconds += mine;
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  if (!pending.empty()) {
    std::vector<std::thread> threads;
    for (int w = 1; w < workers; ++w) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
  }
  if (error) std::rethrow_exception(error);
  WriteIndex(dir, id, spec, first, last);
  summary.rendered = static_cast<std::int64_t>(pending.size());
  summary.render_seconds = render_seconds;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

TrainingDatasetSummary MergeTrainingDatasets(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  if (shard_dirs.empty()) throw InputError("dataset merge: expected at least one shard folder");
  struct Shard {
    fs::path dir;
    json manifest;
    int index = 0;
  };
  std::vector<Shard> shards;
  json reference_run;
  std::string reference_file;
  int count_k = 0;
  std::set<int> seen;
  std::error_code ec;
  for (const std::string& d : shard_dirs) {
    const fs::path dir(d);
    const std::string mpath = (dir / "manifest.json").string();
    if (fs::exists(dir / kRunMarker, ec))
      throw InputError(fmt::format("{}: an unfinished shard (run its `sgcal dataset --shard` command again first)", d));
    const json m = ReadJsonFile(mpath, "sgcal-dataset");
    if (!m.contains("run") || !m["run"].is_object() || !m.contains("shard"))
      throw InputError(mpath, "shard", "a shard of `sgcal dataset --shard I/K` (K > 1)", "a dataset with no shard");
    const json& run = m["run"];
    const int k = m["shard"]["count"].get<int>(), i = m["shard"]["index"].get<int>();
    if (shards.empty()) {
      reference_run = run;
      reference_file = mpath;
      count_k = k;
    } else {
      for (const char* key : {"seed", "count", "scene_sha256", "spec_sha256"})
        if (run[key] != reference_run[key])
          throw InputError(mpath, std::string("run.") + key,
                           fmt::format("{} as in {} (shards of one dataset)", reference_run[key].dump(), reference_file),
                           run[key].dump());
      if (k != count_k)
        throw InputError(mpath, "shard.count", fmt::format("{} as in {}", count_k, reference_file), std::to_string(k));
    }
    if (!seen.insert(i).second) throw InputError(mpath, "shard.index", "each shard once", fmt::format("shard {} again", i));
    shards.push_back({dir, m, i});
  }
  if (static_cast<int>(shards.size()) != count_k) {
    std::string missing;
    for (int i = 0; i < count_k; ++i)
      if (!seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    throw InputError(fmt::format("dataset merge: expected all {} shards, missing shard {}", count_k, missing));
  }
  std::sort(shards.begin(), shards.end(), [](const Shard& a, const Shard& b) { return a.index < b.index; });
  const fs::path first_dir = shards.front().dir;
  const std::string scene_yaml = ReadWholeFile(first_dir / "scene.yaml"), spec_yaml = ReadWholeFile(first_dir / "spec.yaml");
  if (Sha256Hex(scene_yaml) != reference_run["scene_sha256"] || Sha256Hex(spec_yaml) != reference_run["spec_sha256"])
    throw InputError((first_dir / "scene.yaml").string() + ": scene.yaml or spec.yaml does not match the checksums in its manifest");
  const DatasetSpec spec = ParseDatasetSpec(spec_yaml, (first_dir / "spec.yaml").string());
  RunIdentity id;
  id.seed = reference_run["seed"].get<std::uint64_t>();
  id.count = reference_run["count"].get<std::int64_t>();
  id.scene_sha256 = reference_run["scene_sha256"].get<std::string>();
  id.spec_sha256 = reference_run["spec_sha256"].get<std::string>();
  const fs::path out(out_dir);
  for (const Shard& s : shards)
    if (fs::exists(out, ec) && fs::exists(s.dir, ec) && fs::equivalent(out, s.dir, ec))
      throw InputError(fmt::format("--out {}: is one of the shards (expected a new folder)", out_dir));
  TrainingDatasetSummary summary;
  summary.frames = id.count;
  FolderLock folder_lock;
  if (OpenDatasetFolder(out, id, scene_yaml, spec_yaml, "--out", folder_lock) == FolderState::kComplete) return summary;
  for (const Shard& s : shards) {
    const std::string mpath = (s.dir / "manifest.json").string();
    const json& frames = s.manifest["frames"];
    for (size_t f = 0; f < frames.size(); ++f) {
      const json& e = frames[f];
      const std::string truth_rel = e["truth"].get<std::string>();
      if (fs::exists(out / truth_rel, ec)) continue;  // copied before an interruption
      for (const char* role : {"image", "mask", "depth", "truth"}) {  // the truth last
        const std::string rel = e[role].get<std::string>();
        if (const std::string sha = Sha256File((s.dir / rel).string()); sha != e["sha256"][role])
          throw InputError(mpath, fmt::format("frames[{}].sha256.{}", f, role), e["sha256"][role].dump(),
                           fmt::format("\"{}\" for {} (a damaged shard)", sha, rel));
        CopyFileAtomic(s.dir / rel, out / rel);
      }
      ++summary.rendered;
    }
  }
  WriteIndex(out, id, spec, 0, id.count);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

DatasetVerification VerifyTrainingDataset(const std::string& dir_text) {
  const fs::path dir(dir_text);
  DatasetVerification v;
  std::error_code ec;
  if (fs::exists(dir / kRunMarker, ec))
    v.problems.push_back(fmt::format("{}: an unfinished run (run its command again to finish it)", kRunMarker));
  const std::string mpath = (dir / "manifest.json").string();
  const json m = ReadJsonFile(mpath, "sgcal-dataset");
  if (!m.contains("run") || !m.contains("frames") || !m["frames"].is_array())
    throw InputError(mpath, "run", "a training dataset of `sgcal dataset`", "a manifest without 'run' or 'frames'");
  const json& run = m["run"];
  const std::int64_t count = run["count"].get<std::int64_t>();
  const int k = run["shard"][1].get<int>(), i = run["shard"][0].get<int>();
  const auto [first, last] = ShardRange(count, i, k);
  std::set<std::string> listed;
  const json& frames = m["frames"];
  if (static_cast<std::int64_t>(frames.size()) != last - first)
    v.problems.push_back(fmt::format("manifest.json: {} frames, expected {} (frames {}..{})", frames.size(),
                                     last - first, first, last - 1));
  for (size_t f = 0; f < frames.size(); ++f) {
    const json& e = frames[f];
    const std::int64_t index = first + static_cast<std::int64_t>(f);
    const FramePaths p = PathsOf(index, count);
    if (e["id"] != p.id) v.problems.push_back(fmt::format("frames[{}]: id {}, expected \"{}\"", f, e["id"].dump(), p.id));
    for (const char* role : {"image", "mask", "depth", "truth"}) {
      const std::string rel = e[role].get<std::string>();
      if (!listed.insert(rel).second) v.problems.push_back(fmt::format("frames[{}].{}: {} listed twice", f, role, rel));
      if (!fs::is_regular_file(dir / rel, ec)) {
        v.problems.push_back(fmt::format("frames[{}].{}: {} is missing", f, role, rel));
        continue;
      }
      ++v.files;
      if (Sha256File((dir / rel).string()) != e["sha256"][role])
        v.problems.push_back(fmt::format("frames[{}].{}: {} does not match its checksum", f, role, rel));
    }
    ++v.frames;
  }
  for (const char* sub : kFrameFolders)
    for (const auto& entry : fs::directory_iterator(dir / sub, ec)) {
      const std::string rel = std::string(sub) + "/" + entry.path().filename().string();
      if (!listed.count(rel)) v.problems.push_back(fmt::format("{}: not in the manifest", rel));
    }
  for (const char* file : {"scene.yaml", "spec.yaml"}) {
    const std::string key = std::string(file) == "scene.yaml" ? "scene_sha256" : "spec_sha256";
    if (!fs::is_regular_file(dir / file, ec)) v.problems.push_back(fmt::format("{} is missing", file));
    else if (Sha256File((dir / file).string()) != run[key]) v.problems.push_back(fmt::format("{} does not match run.{}", file, key));
  }
  const json coco = ReadJsonFile((dir / "coco.json").string());
  if (!coco.contains("images") || static_cast<std::int64_t>(coco["images"].size()) != v.frames)
    v.problems.push_back(fmt::format("coco.json: expected {} images", v.frames));
  const json splits = ReadJsonFile((dir / "splits.json").string(), "sgcal-dataset-splits");
  std::size_t in_splits = 0;
  for (const char* name : {"train", "val", "test"}) in_splits += splits.contains(name) ? splits[name].size() : 0;
  if (static_cast<std::int64_t>(in_splits) != v.frames)
    v.problems.push_back(fmt::format("splits.json: {} ids, expected {}", in_splits, v.frames));
  return v;
}

}  // namespace sgcal
