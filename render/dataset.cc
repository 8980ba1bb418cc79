#include "render/dataset.h"


#include <chrono>
#include <filesystem>
#include <future>
#include <deque>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "render/frame_output.h"
#include "render/ground_truth.h"
#include "io/dataset_file.h"
#include "io/image_io.h"
#include "io/json_file.h"
#include "io/output_dir.h"
#include "render/sensor_model.h"
#include "scenes/errors.h"
#include "scenes/joint_clearance.h"
#include "scenes/kinematics.h"
#include "scenes/random.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
constexpr std::uint64_t kEncoderStream = 0x454e434f44455200ULL;  // "ENCODER"

}  // namespace

std::string DatasetOptions::Validate() const {
  const std::string r = render.Validate();
  if (!r.empty()) return r;
  if (shots < 1 || shots > 1000) return fmt::format("shots: expected 1..1000, got {}", shots);
  if (image_format != "png" && image_format != "tiff")
    return fmt::format("image_format: expected png or tiff, got '{}'", image_format);
  if (threads < 1 || threads > 64) return fmt::format("threads: expected 1..64, got {}", threads);
  if (!(encoder_noise_m >= 0.0 && encoder_noise_m < 0.01))
    return fmt::format("encoder_noise_m: expected in [0, 0.01), got {}", encoder_noise_m);
  if (!(joint_clearance_m >= 0.0 && joint_clearance_m < 0.01))
    return fmt::format("joint_clearance_m: expected in [0, 0.01), got {}", joint_clearance_m);
  return "";
}

std::string DatasetSummary::BriefReport() const {
  return fmt::format("{} frames in {:.1f} s ({:.0f} ms per frame), {}/{} legs in view; renderer {}", frames, seconds,
                     frames ? 1e3 * seconds / frames : 0.0, legs_in_view, legs_total, renderer);
}

DatasetSummary WriteDataset(const Scene& scene, const DatasetOptions& options, const std::string& out_dir,
                            const std::function<void(int, int)>& progress) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw InputError("render options: " + invalid);
  const auto t0 = std::chrono::steady_clock::now();
  StagedOutputDir staged(out_dir, options.output);
  const fs::path root_dir = staged.path();
  fs::create_directories(root_dir / "truth");

  // Resolve everything that can fail on input before the first frame.
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, scene.seed);
  Renderer renderer(options.render);
  const bool flat = options.render.shading == Shading::kFlat;
  const bool sensor = !flat && scene.sensor.enabled;
  const std::string ext = options.image_format == "png" ? ".png" : ".tif";
  for (const Camera& cam : scene.cameras) {
    fs::create_directories(root_dir / "images" / cam.name);
    if (options.render.depth) fs::create_directories(root_dir / "depth" / cam.name);
    if (options.render.masks) fs::create_directories(root_dir / "masks" / cam.name);
    if (options.exr) fs::create_directories(root_dir / "exr" / cam.name);
  }

  DatasetSummary summary;
  summary.renderer = renderer.context().renderer();
  const int total = static_cast<int>(scene.cameras.size() * poses.size()) * options.shots;
  DatasetManifest manifest;
  manifest.seed = scene.seed;
  manifest.scene = "scene.yaml";
  manifest.joint_clearance_m = options.joint_clearance_m;
  std::deque<std::future<void>> pending;  // sensor model + encoding, overlapped with rendering
  auto drain = [&](size_t keep) {
    while (pending.size() > keep) {
      pending.front().get();  // rethrows a worker's error
      pending.pop_front();
    }
  };
  int done = 0;
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const Camera& cam = scene.cameras[c];
    for (size_t k = 0; k < poses.size(); ++k) {
      // The platform as it stands at this pose: with clearance, its joint centres displaced.
      std::optional<Scene> displaced;
      if (options.joint_clearance_m > 0.0) {
        displaced = scene;
        displaced->platform = DisplacedPlatform(
            scene.platform, poses[k], DatasetJointOffsets(scene.seed, static_cast<int>(k), options.joint_clearance_m));
      }
      const Scene& posed = displaced ? *displaced : scene;
      RenderedImage image = RenderCameraImage(renderer, posed, cam, poses[k]);
      const LegState legs = InverseKinematics(posed.platform, poses[k]);
      for (int shot = 0; shot < options.shots; ++shot) {
        PerLeg<double> readings = legs.encoder_m;
        if (options.encoder_noise_m > 0.0) {
          Rng rng(scene.seed, kEncoderStream ^ Mix64(k * 1000 + static_cast<std::uint64_t>(shot)));
          for (double& q : readings) q += rng.Uniform(-options.encoder_noise_m, options.encoder_noise_m);
        }
        const FrameTruth truth = ComputeFrameTruth(posed, static_cast<int>(c), static_cast<int>(k), shot, poses[k], readings);
        for (const LegTruth& l : truth.legs) summary.legs_in_view += l.in_view;
        summary.legs_total += 6;
        const std::string image_rel = fmt::format("images/{}/p{:03d}_s{}{}", cam.name, k, shot, ext);
        const std::string truth_rel = fmt::format("truth/{}.json", truth.id);
        DatasetEntry entry;
        entry.id = truth.id;
        entry.image = image_rel;
        entry.frame = truth_rel;
        entry.camera = cam.name;
        entry.camera_placement = static_cast<int>(c);
        entry.pose_index = static_cast<int>(k);
        entry.shot_index = shot;
        const int bits = flat || !sensor ? 16 : StoredBits(scene.sensor);
        nlohmann::json truth_json = TruthToJson(truth);
        truth_json["image"] = ImageTruthJson(image_rel, bits, options.render);
        truth_json["sensor"] = sensor ? SensorToJson(scene.sensor) : nlohmann::json(nullptr);
        ImageMetadata meta;
        meta.K = cam.intrinsics.K();
        meta.T_camera_base = truth.T_camera_base.matrix();
        meta.description = truth.id;
        const std::string depth_rel = fmt::format("depth/{}/p{:03d}.exr", cam.name, k);
        const std::string mask_rel = fmt::format("masks/{}/p{:03d}.png", cam.name, k);
        const std::string exr_rel = fmt::format("exr/{}/p{:03d}.exr", cam.name, k);
        if (shot == 0) {
          if (options.render.depth) entry.depth = depth_rel;
          if (options.render.masks) entry.mask = mask_rel;
          if (options.exr) entry.exr = exr_rel;
        }
        const size_t index = manifest.frames.size();
        manifest.frames.push_back(entry);
        const std::uint64_t frame_key = (static_cast<std::uint64_t>(c) << 40) ^ (static_cast<std::uint64_t>(k) << 20) ^
                                        static_cast<std::uint64_t>(shot);
        const fs::path root = root_dir;
        auto job = [=, &scene, &options, image = (shot + 1 == options.shots ? std::move(image) : image)]() {
          StoredValues stored = ToStoredValues(image, scene, sensor, frame_key);
          WriteGrayImage((root / image_rel).string(), image.width, image.height, stored.values, stored.bits, meta);
          WriteTextFileAtomic((root / truth_rel).string(), truth_json.dump(2) + "\n");
          if (shot == 0) {
            if (options.render.depth) WriteFloatExr((root / depth_rel).string(), image.width, image.height, image.depth_m, meta);
            if (options.render.masks) {
              std::vector<std::uint16_t> m(image.mask.begin(), image.mask.end());
              WriteGrayImage((root / mask_rel).string(), image.width, image.height, m, 8, meta);
            }
            if (options.exr) WriteFloatExr((root / exr_rel).string(), image.width, image.height, image.value, meta);
          }
          if (options.frame_written) {
            GrayImage written;  // what ReadGrayImage returns for the file just written
            written.width = image.width;
            written.height = image.height;
            written.bits = stored.bits <= 8 ? 8 : 16;
            written.values = std::move(stored.values);  // written: not needed here any more
            options.frame_written(index, root.string(), entry, std::move(written));
          }
        };
        if (options.threads == 1) {
          job();
        } else {
          pending.push_back(std::async(std::launch::async, job));
          drain(static_cast<size_t>(options.threads));
        }
        ++done;
        if (progress) progress(done, total);
      }
    }
  }
  drain(0);
  if (options.before_commit) options.before_commit();
  WriteTextFileAtomic((root_dir / "scene.yaml").string(), SceneToYaml(scene));
  WriteTextFileAtomic((root_dir / "manifest.json").string(), DatasetManifestJson(manifest).dump(2) + "\n");

  staged.Commit();  // the complete dataset, or nothing
  summary.frames = done;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace sgcal
