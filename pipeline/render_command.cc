#include "pipeline/render_command.h"

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "pipeline/log.h"
#include "render/contrast_check.h"
#include "render/dataset.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

struct RenderArgs {
  std::string scene_file;
  std::string out;
  std::optional<std::uint64_t> seed;
  std::string shading = "photoreal";
  std::string backend = "osmesa";
  int shots = 1;
  int samples = 1;
  int edge_samples = 0;
  int msaa = 1;
  std::string format = "png";
  bool exr = false, depth = false, masks = false;
  int threads = 2;
  double encoder_noise_um = 0.0, joint_clearance_um = 0.0;
  bool force = false;
  bool reflections = false;
};

void RunRender(const RenderArgs& a) {
  Scene scene = a.scene_file.empty() ? DefaultScene() : LoadSceneFile(a.scene_file);
  if (a.seed) scene.seed = *a.seed;
  DatasetOptions o;
  o.render.shading = ParseShading(a.shading);
  o.render.backend = ParseGlBackend(a.backend);
  o.render.samples_per_pixel = a.samples;
  o.render.msaa_samples = a.msaa;
  o.render.edge_samples = a.edge_samples;
  o.render.depth = a.depth;
  o.render.masks = a.masks;
  o.render.reflections = a.reflections;
  o.shots = a.shots;
  o.image_format = a.format;
  o.exr = a.exr;
  o.threads = a.threads;
  o.encoder_noise_m = a.encoder_noise_um * 1e-6;
  o.joint_clearance_m = a.joint_clearance_um * 1e-6;
  o.output = OutputOptions{"--out", "render", a.force, {a.scene_file}};
  LogInfo("rendering scene '{}' ({} cameras, pose plan {}, seed {}) into {}", scene.name, scene.cameras.size(),
          ToString(scene.pose_plan.kind), scene.seed, a.out);
  if (std::string e = o.Validate(); !e.empty()) throw InputError("render options: " + e);
  if (o.render.shading == Shading::kPhotoreal) {  // fail fast: no leg out of the noise on some camera
    ContrastCheckOptions check;
    check.backend = o.render.backend;
    check.reflections = o.render.reflections;
    check.scene_file = a.scene_file;
    for (const std::string& w : CheckOutlineContrast(scene, check).warnings) LogInfo("warning: {}", w);
  }
  const DatasetSummary s = WriteDataset(scene, o, a.out, FrameProgress("rendered"));
  std::printf("%s: %s\n", a.out.c_str(), s.BriefReport().c_str());
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render the scene's pose plan for each camera placement: images, exact truth JSON per frame, manifest.json and "
      "the resolved scene.yaml in --out. The same scene and seed give the same bytes.");
  cmd->add_option("--scene", a->scene_file, "Scene file (YAML); default: the built-in scene 'deltalab'");
  cmd->add_option("--out", a->out,
                  "Output folder (created; an earlier `sgcal render` output there is replaced, another non-empty "
                  "folder is refused unless --force)")
      ->required();
  cmd->add_flag("--force", a->force,
                "Write into an existing folder that is not an earlier `sgcal render` output (beside its files, "
                "replacing only same-named ones)");
  cmd->add_option("--seed", a->seed, "Seed for the pose plan and all noise (default: the scene's)");
  cmd->add_option("--shading", a->shading, "photoreal (default) or flat (constant values, no lighting, no noise)")
      ->check(CLI::IsMember({"photoreal", "flat"}));
  cmd->add_flag("--reflections", a->reflections,
                "Photoreal: the environment as a path tracer sees it (metal mirrors the floor, the plates and the sky "
                "through its rough lobe with Fresnel; Burley diffuse), closer to Blender Cycles at the outlines "
                "(docs/render.md); off by default: the detector is less accurate on such images (issue 15)");
  cmd->add_option("--backend", a->backend, "OpenGL backend: osmesa (default) or egl (surfaceless)")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  cmd->add_option("--shots", a->shots, "Images per pose and placement, each with its own noise (default 1)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--samples", a->samples, "Samples per pixel (default 1: one pass with exact coverage of the legs' silhouettes; N > 1: N point-sampled supersampling passes)")->check(CLI::Range(1, 4096));
  cmd->add_option("--edge-samples", a->edge_samples, "With --samples 1: this many point-sampled passes more, shaded only within 6 px of the legs' outlines, whose mean replaces the one pass there (default 0; sgcal run renders with 12; docs/render.md)")->check(CLI::Range(0, 4096));
  cmd->add_option("--msaa", a->msaa,
                  "MSAA samples per pass with --samples N > 1: 1 (default, stratified point samples) or 4 (faster, coarser edges)")
      ->check(CLI::IsMember({1, 4}));
  cmd->add_option("--format", a->format, "Image format: png (default) or tiff")->check(CLI::IsMember({"png", "tiff"}));
  cmd->add_flag("--exr", a->exr, "Also write the linear luminance as 32-bit float EXR (K and pose in its header)");
  cmd->add_flag("--depth", a->depth, "Also write depth (metres along the camera z axis) as EXR");
  cmd->add_flag("--masks", a->masks, "Also write per-leg instance masks (PNG, value = leg index 1..6, 0 elsewhere)");
  cmd->add_option("--threads", a->threads, "Worker threads for the sensor model and encoding (default 2)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--encoder-noise-um", a->encoder_noise_um,
                  "Uniform noise on the encoder readings, half-width in micrometres (default 0)")
      ->check(CLI::Range(0.0, 9999.0));
  cmd->add_option("--joint-clearance-um", a->joint_clearance_um,
                  "Joint clearance: every joint centre moves within a ball of this radius (um) from pose to pose; "
                  "images, truth and encoder readings follow it (default 0)")
      ->check(CLI::Range(0.0, 9999.0));
  cmd->callback([a] { RunRender(*a); });
}

}  // namespace sgcal
