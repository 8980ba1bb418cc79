#include "scenes/dataset_spec.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <functional>
#include <variant>

#include <fmt/format.h>

#include "scenes/errors.h"
#include "scenes/perturbation.h"
#include "scenes/pose_plan.h"
#include "scenes/random.h"
#include "scenes/yaml_field.h"

namespace sgcal {
namespace {

constexpr std::uint64_t kDatasetStream = 0x4441544153455400ULL;  // "DATASET"
constexpr std::uint64_t kSplitStream = 0x53504c4954000000ULL;    // "SPLIT"
constexpr int kPoseAttempts = 2000;

// One key of the spec: where it lives, what it means, what it may hold.
struct MinMax {
  double* min;
  double* max;
};
struct IntMinMax {
  int* min;
  int* max;
};
using Ref = std::variant<DrawRange*, MinMax, IntMinMax, double*, int*, std::string*, std::vector<std::string>*, Vec3*,
                         std::vector<int>*>;
struct Key {
  const char* section;
  const char* name;
  const char* doc;
  double lo, hi;                   // bounds of every number
  std::vector<std::string> choices;  // strings: the allowed values
  Ref ref;
};

const std::vector<std::string> kTextures{"none", "brushed", "checker", "noise"};

// The schema, bound to `s`'s members: parsing, writing and the documented
// default spec all read this one table.
std::vector<Key> Keys(DatasetSpec& s) {
  RandomSceneOptions& o = s.scene;
  return {
      {"platform", "source", "random: a platform drawn per frame from the keys below; scene: the --scene file's (or "
       "the built-in) platform, cameras, lights and materials as they are", 0, 0, {"random", "scene"},
       &s.platform_source},
      {"platform", "size_m", "base joint circle diameter D (log-uniform): 0.1 m micro hexapod to 1.5 m simulator",
       1e-3, 100.0, {}, MinMax{&o.min_size_m, &o.max_size_m}},
      {"platform", "joint_half_gap_deg", "half the angle between the two joints of a pair", 0.5, 29.0, {},
       &o.joint_half_gap_deg},
      {"platform", "effector_radius_fraction", "effector joint circle radius, of r = D / 2", 0.1, 1.5, {},
       &o.effector_radius_fraction},
      {"platform", "non_planar_probability", "probability that the joints leave their plate's plane", 0, 1, {},
       &o.non_planar_probability},
      {"platform", "non_planar_z_fraction", "then each joint's height is uniform in +- this times r", 0, 0.5, {},
       &o.non_planar_z_fraction},
      {"platform", "home_height_fraction", "home height of the effector, of r", 0.3, 5.0, {}, &o.home_height_fraction},
      {"platform", "leg_radius_fraction", "leg cylinder radius, of r (the rod is half of it)", 0.005, 0.2, {},
       &o.leg_radius_fraction},
      {"platform", "rod_radius_ratio", "piston rod radius over the leg radius", 0.1, 0.95, {}, &o.rod_radius_ratio},
      {"platform", "parameter_perturbation_fraction",
       "uniform noise on the 30 kinematic parameters, times r (0: the drawn geometry as is)", 0, 0.05, {},
       &s.parameter_perturbation_fraction},
      {"poses", "translation_half_range_fraction", "effector translation around home, per axis, of r", 0, 2.0, {},
       &s.translation_half_range_fraction},
      {"poses", "rotation_half_range_rad", "roll, pitch, yaw around home (rad)", 0, 1.5, {}, &s.rotation_half_range_rad},
      {"poses", "stroke_margin_fraction", "kept from each end of the stroke, of the stroke", 0, 0.45, {},
       &s.stroke_margin_fraction},
      {"cameras", "count", "cameras on the ring around a random platform; each frame looks through one", 1, 12, {},
       IntMinMax{&o.min_cameras, &o.max_cameras}},
      {"cameras", "focal_length_mm", "lens focal length (mm)", 0.5, 500.0, {}, &o.focal_length_mm},
      {"cameras", "pixel_pitch_um", "sensor pixel pitch (um)", 0.5, 50.0, {}, &o.pixel_pitch_um},
      {"cameras", "width", "image width (px)", 16, 8192, {}, &o.width},
      {"cameras", "height", "image height (px)", 16, 8192, {}, &o.height},
      {"cameras", "height_fraction", "camera height above the base, of the home height", -2.0, 5.0, {},
       &o.camera_height_fraction},
      {"cameras", "distortion_probability", "probability of OpenCV lens distortion", 0, 1, {},
       &o.distortion_probability},
      {"cameras", "k1", "radial distortion k1 when distorted", -1.0, 1.0, {}, &o.k1},
      {"cameras", "k2", "radial distortion k2 when distorted", -1.0, 1.0, {}, &o.k2},
      {"cameras", "tangential_max", "|p1|, |p2| when distorted", 0, 0.05, {}, &o.tangential_max},
      {"lighting", "intensity_scale", "every light's intensity times this", 0, 100.0, {}, &o.light_intensity_scale},
      {"lighting", "position_jitter_fraction", "light positions moved by up to this times r per axis (half in z)", 0,
       10.0, {}, &o.light_position_jitter_fraction},
      {"lighting", "drop_probability", "each point or area light removed with this probability (one always stays)", 0,
       1, {}, &s.light_drop_probability},
      {"lighting", "colour_jitter", "each light's RGB times U[1 - c, 1] per channel", 0, 1, {},
       &s.light_colour_jitter},
      {"materials", "leg_grey", "leg body base colour (grey)", 0, 1, {}, &o.leg_grey},
      {"materials", "leg_metallic", "leg body metallic", 0, 1, {}, &o.leg_metallic},
      {"materials", "leg_roughness", "leg body roughness", 0, 1, {}, &o.leg_roughness},
      {"materials", "leg_textures", "leg body textures, one drawn uniformly", 0, 0, kTextures, &o.leg_textures},
      {"materials", "floor_grey", "floor base colour (grey)", 0, 1, {}, &o.floor_grey},
      {"materials", "floor_textures", "floor textures, one drawn uniformly", 0, 0, kTextures, &o.floor_textures},
      {"background", "grey", "backdrop base colour (grey)", 0, 1, {}, &o.background_grey},
      {"background", "textures", "backdrop textures, one drawn uniformly (plain: none)", 0, 0, kTextures,
       &s.background_textures},
      {"distractors", "count", "objects that are not legs around the platform (cylinders, cables, boxes, spheres)", 0, 50,
       {}, IntMinMax{&s.min_distractors, &s.max_distractors}},
      {"distractors", "radius_fraction", "a distractor cylinder's or sphere's radius, of r", 0.001, 1.0, {},
       &s.distractor_radius_fraction},
      {"distractors", "length_fraction", "a distractor cylinder's length, of r", 0.01, 10.0, {},
       &s.distractor_length_fraction},
      {"distractors", "cable_probability", "a cylinder is a cable: its radius times 0.15", 0, 1, {},
       &s.cable_probability},
      {"distractors", "sphere_probability", "a distractor is a sphere", 0, 1, {}, &s.sphere_probability},
      {"distractors", "box_probability", "else a box (its length by 2 radii by 1-4 radii)", 0, 1, {},
       &s.box_probability},
      {"distractors", "materials", "distractor materials, one drawn uniformly (the platform's parts)", 0, 0,
       {"leg_body", "leg_rod", "joints", "base_plate", "effector_plate"}, &s.distractor_materials},
      {"distractors", "occluder_probability",
       "probability of one more cylinder between the camera and the platform (partial occlusion)", 0, 1, {},
       &s.occluder_probability},
      {"sensor", "probability", "probability of the sensor model (else the noiseless radiance, 16 bits)", 0, 1, {},
       &s.sensor_probability},
      {"sensor", "exposure_photons", "photons per pixel per unit luminance", 1.0, 1e7, {}, &s.exposure_photons},
      {"sensor", "dark_noise_e", "temporal dark noise (electrons rms)", 0, 1e4, {}, &s.dark_noise_e},
      {"sensor", "prnu", "photo response non-uniformity (relative rms)", 0, 0.5, {}, &s.prnu},
      {"sensor", "gamma", "response curve exponent (1: linear)", 0.2, 5.0, {}, &s.gamma},
      {"sensor", "vignetting", "relative loss at the image corner", 0, 0.95, {}, &s.vignetting},
      {"sensor", "defocus_sigma_px", "Gaussian blur of the radiance (px)", 0, 20.0, {}, &s.defocus_sigma_px},
      {"sensor", "bits", "bit depths, one drawn uniformly (8, 10, 12, 16)", 8, 16, {}, &s.bits},
      {"render", "shading", "photoreal or flat (constant values, no sensor)", 0, 0, {"photoreal", "flat"},
       &s.shading},
      {"render", "samples_per_pixel", "samples per pixel (1: one pass, exact coverage of the legs' silhouettes; N > 1: N supersampling passes)", 1, 4096, {}, &s.samples_per_pixel},
      {"split", "train", "fraction of frames in the training split", 0, 1, {}, &s.train_fraction},
      {"split", "val", "fraction in the validation split", 0, 1, {}, &s.val_fraction},
      {"split", "test", "fraction in the test split (train + val + test = 1)", 0, 1, {}, &s.test_fraction},
  };
}

std::vector<std::string> Sections(const std::vector<Key>& keys) {
  std::vector<std::string> out;
  for (const Key& k : keys)
    if (out.empty() || out.back() != k.section) out.push_back(k.section);
  return out;
}

std::string Number(double v) { return fmt::format("{}", v); }

std::string ValueYaml(const Ref& ref) {
  struct Writer {
    std::string operator()(DrawRange* r) const { return "[" + Number(r->min) + ", " + Number(r->max) + "]"; }
    std::string operator()(MinMax m) const { return "[" + Number(*m.min) + ", " + Number(*m.max) + "]"; }
    std::string operator()(IntMinMax m) const { return fmt::format("[{}, {}]", *m.min, *m.max); }
    std::string operator()(double* v) const { return Number(*v); }
    std::string operator()(int* v) const { return fmt::format("{}", *v); }
    std::string operator()(std::string* v) const { return *v; }
    std::string operator()(std::vector<std::string>* v) const { return "[" + fmt::format("{}", fmt::join(*v, ", ")) + "]"; }
    std::string operator()(Vec3* v) const { return "[" + Number(v->x()) + ", " + Number(v->y()) + ", " + Number(v->z()) + "]"; }
    std::string operator()(std::vector<int>* v) const { return "[" + fmt::format("{}", fmt::join(*v, ", ")) + "]"; }
  };
  return std::visit(Writer{}, ref);
}

void CheckBounds(const YamlField& f, double v, const Key& k) {
  if (v < k.lo || v > k.hi) f.Fail(fmt::format("a number in [{}, {}]", Number(k.lo), Number(k.hi)), Number(v));
}

void ReadRange(const YamlField& f, const Key& k, double* min, double* max) {
  const std::vector<double> v = f.Doubles(2);
  CheckBounds(f[0], v[0], k);
  CheckBounds(f[1], v[1], k);
  if (v[0] > v[1]) f.Fail("[min, max] with min <= max", fmt::format("[{}, {}]", Number(v[0]), Number(v[1])));
  *min = v[0];
  *max = v[1];
}

void ReadKey(const YamlField& f, const Key& k) {
  struct Reader {
    const YamlField& f;
    const Key& k;
    void operator()(DrawRange* r) const { ReadRange(f, k, &r->min, &r->max); }
    void operator()(MinMax m) const { ReadRange(f, k, m.min, m.max); }
    void operator()(IntMinMax m) const {
      f.RequireList(2);
      const int a = f[0].Int(), b = f[1].Int();
      CheckBounds(f[0], a, k);
      CheckBounds(f[1], b, k);
      if (a > b) f.Fail("[min, max] with min <= max", fmt::format("[{}, {}]", a, b));
      *m.min = a;
      *m.max = b;
    }
    void operator()(double* v) const {
      *v = f.Double();
      CheckBounds(f, *v, k);
    }
    void operator()(int* v) const {
      *v = f.Int();
      CheckBounds(f, *v, k);
    }
    void operator()(std::string* v) const {
      *v = f.String();
      CheckChoice(f, *v);
    }
    void operator()(std::vector<std::string>* v) const {
      const size_t n = f.ListSize();
      if (n == 0) f.Fail(fmt::format("a list of at least one of {}", fmt::join(k.choices, ", ")), "an empty list");
      v->clear();
      for (size_t i = 0; i < n; ++i) {
        v->push_back(f[i].String());
        CheckChoice(f[i], v->back());
      }
    }
    void operator()(Vec3* v) const {
      *v = f.Vector3();
      for (int i = 0; i < 3; ++i) CheckBounds(f[static_cast<size_t>(i)], (*v)[i], k);
    }
    void operator()(std::vector<int>* v) const {
      *v = f.Ints();
      if (v->empty()) f.Fail("a list of at least one of 8, 10, 12, 16", "an empty list");
      for (size_t i = 0; i < v->size(); ++i) {
        const int b = (*v)[i];
        if (b != 8 && b != 10 && b != 12 && b != 16) f[i].Fail("8, 10, 12 or 16", fmt::format("{}", b));
      }
    }
    void CheckChoice(const YamlField& at, const std::string& value) const {
      for (const std::string& c : k.choices)
        if (c == value) return;
      at.Fail(fmt::format("one of {}", fmt::join(k.choices, ", ")), "'" + value + "'");
    }
  };
  std::visit(Reader{f, k}, k.ref);
}

std::string SpecYaml(DatasetSpec& spec, bool with_comments) {
  const std::vector<Key> keys = Keys(spec);
  std::string out;
  if (with_comments)
    out += "# sgcal dataset randomisation spec: every key with its default (docs/commands/dataset.md).\n"
           "# [min, max] is drawn uniformly per frame (size_m log-uniform); a list of words or bit depths is\n"
           "# drawn from uniformly. Omitted keys keep these values; unknown keys are refused.\n";
  std::string section;
  for (const Key& k : keys) {
    if (section != k.section) {
      section = k.section;
      out += (with_comments ? "\n" : "") + section + ":\n";
    }
    if (with_comments) out += fmt::format("  # {}\n", k.doc);
    out += fmt::format("  {}: {}\n", k.name, ValueYaml(k.ref));
  }
  return out;
}

// Distance from p to the solid's surface (negative inside).
double DistanceToSolid(const Vec3& p, const Solid& s) {
  if (s.kind == Solid::Kind::kSphere) return (p - s.from_base).norm() - s.radius_m;
  const Vec3 d = s.to_base - s.from_base;
  const double t = std::clamp((p - s.from_base).dot(d) / d.squaredNorm(), 0.0, 1.0);
  // A box within its circumscribed cylinder: the distance to that is a lower bound.
  const double r = s.kind == Solid::Kind::kBox ? std::hypot(s.radius_m, s.half_depth_m) : s.radius_m;
  return (p - (s.from_base + t * d)).norm() - r;
}

double BaseRadius(const Platform& platform) {
  double r = 0.0;
  for (int j = 0; j < 6; ++j) r += platform.A_in_base(j).head<2>().norm() / 6.0;
  return r;
}

}  // namespace

std::string DatasetSpec::Validate() const {
  if (platform_source != "random" && platform_source != "scene")
    return fmt::format("platform.source: expected random or scene, got '{}'", platform_source);
  if (std::string e = scene.Validate(); !e.empty()) return e;
  if (shading != "photoreal" && shading != "flat")
    return fmt::format("render.shading: expected photoreal or flat, got '{}'", shading);
  if (samples_per_pixel < 1 || samples_per_pixel > 4096)
    return fmt::format("render.samples_per_pixel: expected 1..4096, got {}", samples_per_pixel);
  const double sum = train_fraction + val_fraction + test_fraction;
  if (!(train_fraction >= 0 && val_fraction >= 0 && test_fraction >= 0) || std::abs(sum - 1.0) > 1e-9)
    return fmt::format("split: expected fractions >= 0 with train + val + test = 1, got {} + {} + {} = {}",
                       train_fraction, val_fraction, test_fraction, sum);
  if (bits.empty()) return "sensor.bits: expected at least one bit depth";
  if (background_textures.empty()) return "background.textures: expected at least one texture";
  return "";
}

DatasetSpec ParseDatasetSpec(const std::string& yaml_text, const std::string& file) {
  DatasetSpec spec;
  const YamlField root = YamlField::Parse(yaml_text, file);
  if (!root.present()) return spec;  // an empty file: every default
  const std::vector<Key> keys = Keys(spec);
  const std::vector<std::string> sections = Sections(keys);
  root.RequireMap(sections);
  for (const std::string& section : sections) {
    const YamlField s = root[section];
    if (!s.present()) continue;
    std::vector<std::string> names;
    for (const Key& k : keys)
      if (k.section == section) names.push_back(k.name);
    s.RequireMap(names);
    for (const Key& k : keys)
      if (k.section == section && s.has(k.name)) ReadKey(s[k.name], k);
  }
  if (std::string e = spec.Validate(); !e.empty()) throw InputError(file + ": " + e);
  return spec;
}

DatasetSpec LoadDatasetSpecFile(const std::string& path) {
  constexpr std::uintmax_t kMaxSpecBytes = 1u << 20;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": not a readable file (expected a YAML randomisation spec, --randomize)");
  if (std::filesystem::file_size(path, ec) > kMaxSpecBytes)
    throw InputError(fmt::format("{}: more than the {} bytes of a randomisation spec", path, kMaxSpecBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the randomisation spec");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseDatasetSpec(text.str(), path);
}

std::string DatasetSpecToYaml(const DatasetSpec& spec) {
  DatasetSpec copy = spec;
  return "# sgcal dataset randomisation spec (resolved)\n" + SpecYaml(copy, false);
}

std::string DefaultDatasetSpecYaml() {
  DatasetSpec defaults;
  return SpecYaml(defaults, true);
}

std::string DatasetSplit(const DatasetSpec& spec, std::uint64_t seed, std::int64_t index) {
  const double u = static_cast<double>(CounterHash(seed, kSplitStream, static_cast<std::uint64_t>(index)) >> 11) *
                   0x1.0p-53;
  if (u < spec.train_fraction) return "train";
  if (u < spec.train_fraction + spec.val_fraction) return "val";
  return "test";
}

DatasetFrame DrawDatasetFrame(const DatasetSpec& spec, const Scene& base, std::uint64_t seed, std::int64_t index) {
  const std::uint64_t frame_seed = CounterHash(seed, kDatasetStream, static_cast<std::uint64_t>(index));
  Rng rng(frame_seed, kDatasetStream);
  DatasetFrame f{.scene = spec.platform_source == "random" ? RandomScene(frame_seed, spec.scene) : base,
                 .camera_placement = 0, .T_base_effector = Iso3::Identity(), .split = ""};
  f.scene.seed = frame_seed;
  const double r = BaseRadius(f.scene.platform);
  if (spec.parameter_perturbation_fraction > 0.0) {
    PerturbationOptions p;
    p.size_m = spec.parameter_perturbation_fraction * r;
    bool ok = false;
    for (std::uint64_t attempt = 0; attempt < 20 && !ok; ++attempt) {
      try {
        f.scene.platform = PerturbPlatform(f.scene.platform, Mix64(frame_seed ^ (attempt + 1)), p);
        ok = true;
      } catch (const InputError&) {
      }
    }
    if (!ok)
      throw RunError(fmt::format("dataset frame {}: no valid platform within parameter_perturbation_fraction {} "
                                 "in 20 draws (lower it)", index, spec.parameter_perturbation_fraction));
  }
  f.camera_placement = static_cast<int>(rng.UniformInt(f.scene.cameras.size()));

  PosePlan plan;
  plan.kind = PosePlan::Kind::kRandomWorkspace;
  plan.translation_half_range_m = Vec3::Constant(spec.translation_half_range_fraction * r);
  plan.rotation_half_range_rad = spec.rotation_half_range_rad;
  plan.workspace.stroke_margin_m =
      spec.stroke_margin_fraction * (f.scene.platform.q_max_m() - f.scene.platform.q_min_m());
  std::optional<Iso3> pose;
  for (int attempt = 0; attempt < kPoseAttempts && !pose; ++attempt)
    pose = SampleWorkspacePose(f.scene.platform, plan, frame_seed, static_cast<std::uint64_t>(attempt));
  if (!pose)
    throw RunError(fmt::format("dataset frame {}: no pose inside the workspace in {} draws (shrink "
                               "poses.translation_half_range_fraction or poses.rotation_half_range_rad)",
                               index, kPoseAttempts));
  f.T_base_effector = *pose;

  // Lights: dropped and tinted; at least one point or area light stays.
  std::vector<Light> lights;
  for (const Light& l : f.scene.lights) {
    const bool droppable = l.type != Light::Type::kEnvironment;
    if (droppable && rng.Uniform01() < spec.light_drop_probability) continue;
    Light tinted = l;
    for (int c = 0; c < 3; ++c) tinted.color_rgb[c] *= rng.Uniform(1.0 - spec.light_colour_jitter, 1.0);
    lights.push_back(tinted);
  }
  bool any_direct = false;
  for (const Light& l : lights) any_direct = any_direct || l.type != Light::Type::kEnvironment;
  if (!any_direct)
    for (const Light& l : f.scene.lights)
      if (l.type != Light::Type::kEnvironment) {
        lights.push_back(l);
        break;
      }
  f.scene.lights = lights;
  if (auto bg = f.scene.materials.find("background"); bg != f.scene.materials.end())
    bg->second.texture = spec.background_textures[rng.UniformInt(spec.background_textures.size())];

  // Distractors: centres 1.2-2.5 r from the base axis, 0-1.5 home heights up, random directions.
  const double h = f.scene.platform.T_base_effector_home().translation().z();
  auto material = [&] {
    const std::string& m = spec.distractor_materials[rng.UniformInt(spec.distractor_materials.size())];
    for (size_t p = 0; p < MaterialParts().size(); ++p)
      if (MaterialParts()[p] == m) return static_cast<std::int32_t>(p);
    return static_cast<std::int32_t>(kPartLegBody);
  };
  auto direction = [&] {
    const double z = rng.Uniform(-1.0, 1.0), phi = rng.Uniform(0.0, 2.0 * M_PI), rho = std::sqrt(1.0 - z * z);
    return Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
  };
  const int distractors =
      spec.min_distractors +
      static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(spec.max_distractors - spec.min_distractors + 1)));
  const Vec3 eye = f.scene.cameras[static_cast<size_t>(f.camera_placement)].T_base_camera.translation();
  // Kept clear of the camera: nothing nearer than the renderer's near plane (0.02 m) shows in its view.
  const double clearance = std::max(0.05, 0.1 * r);
  for (int d = 0, tries = 0; d < distractors && tries < 20 * distractors; ++tries) {
    const double az = rng.Uniform(0.0, 2.0 * M_PI), rho = r * rng.Uniform(1.2, 2.5);
    const Vec3 centre(rho * std::cos(az), rho * std::sin(az), h * rng.Uniform(0.0, 1.5));
    Solid s;
    s.material = material();
    s.radius_m = r * rng.Uniform(spec.distractor_radius_fraction.min, spec.distractor_radius_fraction.max);
    s.from_base = centre;
    if (rng.Uniform01() < spec.sphere_probability) {
      s.kind = Solid::Kind::kSphere;
    } else if (rng.Uniform01() < spec.box_probability) {
      s.kind = Solid::Kind::kBox;
      const Vec3 axis = direction();
      const double length = r * rng.Uniform(spec.distractor_length_fraction.min, spec.distractor_length_fraction.max);
      s.from_base = centre - 0.5 * length * axis;
      s.to_base = centre + 0.5 * length * axis;
      s.side_base = direction().cross(axis);
      if (s.side_base.norm() < 1e-6) s.side_base = axis.unitOrthogonal();
      s.side_base.normalize();
      s.half_depth_m = s.radius_m * rng.Uniform(0.5, 2.0);
    } else {
      if (rng.Uniform01() < spec.cable_probability) s.radius_m *= 0.15;
      const Vec3 axis = direction();
      const double length = r * rng.Uniform(spec.distractor_length_fraction.min, spec.distractor_length_fraction.max);
      s.from_base = centre - 0.5 * length * axis;
      s.to_base = centre + 0.5 * length * axis;
      s.caps = true;
    }
    if (DistanceToSolid(eye, s) < clearance) continue;  // redrawn
    f.scene.distractors.push_back(s);
    ++d;
  }
  if (rng.Uniform01() < spec.occluder_probability) {
    // Across the line of sight from the camera to the platform's middle, 30-70 % of the way.
    const Vec3 target(0.0, 0.0, 0.5 * h);
    const Vec3 sight = (target - eye).normalized();
    const Vec3 centre = eye + rng.Uniform(0.3, 0.7) * (target - eye);
    Vec3 across = direction().cross(sight);
    if (across.norm() < 1e-6) across = sight.unitOrthogonal();
    across.normalize();
    const double length = r * rng.Uniform(spec.distractor_length_fraction.min, spec.distractor_length_fraction.max);
    Solid s;
    s.material = material();
    s.radius_m = std::min(r * rng.Uniform(spec.distractor_radius_fraction.min, spec.distractor_radius_fraction.max),
                          0.25 * (centre - eye).norm());
    s.from_base = centre - 0.5 * length * across;
    s.to_base = centre + 0.5 * length * across;
    s.caps = true;
    if (DistanceToSolid(eye, s) >= clearance) f.scene.distractors.push_back(s);
  }

  SensorOptions& sensor = f.scene.sensor;
  sensor.enabled = rng.Uniform01() < spec.sensor_probability;
  sensor.exposure_photons = rng.Uniform(spec.exposure_photons.min, spec.exposure_photons.max);
  sensor.dark_noise_e = rng.Uniform(spec.dark_noise_e.min, spec.dark_noise_e.max);
  sensor.prnu = rng.Uniform(spec.prnu.min, spec.prnu.max);
  sensor.gamma = rng.Uniform(spec.gamma.min, spec.gamma.max);
  sensor.vignetting = rng.Uniform(spec.vignetting.min, spec.vignetting.max);
  sensor.defocus_sigma_px = rng.Uniform(spec.defocus_sigma_px.min, spec.defocus_sigma_px.max);
  sensor.bits = spec.bits[rng.UniformInt(spec.bits.size())];
  const double full_scale = std::ldexp(1.0, sensor.bits) - 1.0;
  sensor.gain_dn_per_e = full_scale / sensor.full_well_e;
  sensor.black_level_dn = std::round(4.0 * full_scale / 255.0);
  f.split = DatasetSplit(spec, seed, index);
  return f;
}

}  // namespace sgcal
