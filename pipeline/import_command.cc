#include "pipeline/import_command.h"

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "pipeline/cli_options.h"
#include "pipeline/import_dataset.h"
#include "pipeline/log.h"
#include "io/output_dir.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

struct ImportArgs {
  std::string images, encoders, camera, placements, scene, out;
  bool force = false;
};

void RunImport(const ImportArgs& a) {
  ImportOptions o;
  o.images_dir = a.images;
  o.encoders_csv = a.encoders;
  o.camera_file = a.camera;
  std::optional<Scene> scene;
  if (!a.scene.empty()) scene = LoadSceneFile(a.scene);
  o.placements = SplitList(a.placements);
  if (o.placements.empty() && scene)
    for (const Camera& c : scene->cameras) o.placements.push_back(c.name);
  if (o.placements.empty())
    throw InputError("--placements: expected the camera name of each placement (or --scene, whose cameras name them)");
  for (const std::string& p : o.placements)
    if (const std::string bad = PortableNameProblem(p); !bad.empty())
      throw InputError(fmt::format("--placements: expected {}, got {}", kPortableNameRule, bad));
  if (scene)
    for (const std::string& p : o.placements) {
      bool found = false;
      for (const Camera& c : scene->cameras) found = found || c.name == p;
      if (!found) throw InputError(fmt::format("--placements: expected cameras of scene '{}', got '{}'", scene->name, p));
    }
  StagedOutputDir out(a.out, OutputOptions{"--out", "import", a.force, {a.images, a.encoders, a.camera, a.scene}});
  LogInfo("importing {} with {} into {}", a.images, a.encoders, out.final_path().string());
  const ImportSummary s = ImportDataset(o, scene ? &*scene : nullptr, out.path().string());
  out.Commit();
  std::printf("%s: %s\n", out.final_path().string().c_str(), s.BriefReport().c_str());
}

}  // namespace

void AddImportCommand(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "import",
      "Make a dataset from a real camera's images, a CSV of encoder readings (one row per image: image, "
      "camera_placement, pose_index, shot_index, q1_m..q6_m) and the camera's intrinsics as OpenCV writes them "
      "(cv::FileStorage YAML/JSON: camera_matrix, distortion_coefficients), so that `sgcal detect` and `sgcal "
      "calibrate` run on it as on a rendered dataset.");
  cmd->add_option("--images", a->images, "Folder of the images (PNG or TIFF, 8/16 bit, mono or colour)")->required();
  cmd->add_option("--encoders", a->encoders, "CSV of encoder readings, one row per image (metres)")->required();
  cmd->add_option("--camera", a->camera, "Camera intrinsics and distortion (cv::FileStorage YAML or JSON)")->required();
  cmd->add_option("--placements", a->placements,
                  "Camera name of each placement, comma-separated, in camera_placement order (default: the cameras "
                  "of --scene)");
  cmd->add_option("--scene", a->scene, "Scene with the a priori model and placements, saved in the dataset as scene.yaml");
  cmd->add_option("--out", a->out, "Dataset folder to write (replaced when it is an earlier import; refused when it "
                  "is another non-empty folder, unless --force)")->required();
  cmd->add_flag("--force", a->force, "Write into an existing folder that is not an earlier `sgcal import` output");
  cmd->callback([a] { RunImport(*a); });
}

}  // namespace sgcal
