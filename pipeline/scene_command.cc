#include "pipeline/scene_command.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/log.h"
#include "pipeline/scene_report.h"
#include "io/json_file.h"
#include "io/output_dir.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/random_scene.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

struct SceneShowArgs {
  std::string file;
  bool yaml = false;
};

void RunSceneShow(const SceneShowArgs& args) {
  const bool builtin = args.file.empty();
  const Scene scene = builtin ? DefaultScene() : LoadSceneFile(args.file);
  if (args.yaml) {
    std::fputs(SceneToYaml(scene).c_str(), stdout);
    return;
  }
  LogDebug("resolving the pose plan ({})", ToString(scene.pose_plan.kind));
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, scene.seed);
  const std::string source = builtin ? std::string("built-in default scene") : args.file;
  std::fputs(DescribeScene(scene, source, poses).c_str(), stdout);
}

void RunSceneValidate(const std::vector<std::string>& files) {
  for (const std::string& file : files) {
    const Scene scene = LoadSceneFile(file);  // throws InputError on the first problem
    std::printf("%s: ok (scene '%s', %zu cameras, pose plan %s)\n", file.c_str(), scene.name.c_str(),
                scene.cameras.size(), ToString(scene.pose_plan.kind));
  }
}

struct SceneRandomArgs {
  std::uint64_t seed = 1;
  double min_size_m = 0.1, max_size_m = 1.5;
  std::string out;
};

void RunSceneRandom(const SceneRandomArgs& a) {
  RandomSceneOptions o;
  o.min_size_m = a.min_size_m;
  o.max_size_m = a.max_size_m;
  if (std::string e = o.Validate(); !e.empty()) throw InputError("--min-size/--max-size: " + e);
  const std::string yaml = SceneToYaml(RandomScene(a.seed, o));
  if (a.out.empty()) {
    std::fputs(yaml.c_str(), stdout);
    return;
  }
  PrepareOutputFile(a.out, "--out", {});
  WriteTextFileAtomic(a.out, yaml);
  LogInfo("scene random: wrote {}", a.out);
}

}  // namespace

void AddSceneCommand(CLI::App& app) {
  CLI::App* scene = app.add_subcommand("scene", "Inspect and check scene files");
  scene->require_subcommand(1);

  auto show_args = std::make_shared<SceneShowArgs>();
  CLI::App* show = scene->add_subcommand(
      "show", "Print a scene: platform, identification parameters, cameras, lights, materials and the resolved "
              "pose plan. Without FILE, the built-in default scene 'deltalab'.");
  show->add_option("file", show_args->file, "Scene file (YAML); omit for the built-in default scene");
  show->add_flag("--yaml", show_args->yaml, "Print the scene as a YAML scene file instead (reads back identically)");
  show->callback([show_args] { RunSceneShow(*show_args); });

  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* validate = scene->add_subcommand(
      "validate", "Check scene files: exit 0 when all are valid, 2 with a message naming the file and field otherwise");
  validate->add_option("files", *files, "Scene files (YAML)")->required();
  validate->callback([files] { RunSceneValidate(*files); });

  auto random_args = std::make_shared<SceneRandomArgs>();
  CLI::App* random = scene->add_subcommand(
      "random", "Draw a varied scene (platform 0.1-1.5 m, 3-6 cameras, 4-16 mm lenses with or without distortion, "
                "lights, materials, extreme-leg or random-workspace plan; scenes/random_scene.h), deterministic in "
                "--seed, as a YAML scene file");
  random->add_option("--seed", random_args->seed, "Seed of the draw (also the scene's seed)")->capture_default_str();
  random->add_option("--min-size", random_args->min_size_m, "Smallest base joint circle diameter (m)")->capture_default_str();
  random->add_option("--max-size", random_args->max_size_m, "Largest base joint circle diameter (m)")->capture_default_str();
  random->add_option("--out", random_args->out, "Scene file to write (YAML); standard output when omitted");
  random->callback([random_args] { RunSceneRandom(*random_args); });
}

}  // namespace sgcal
