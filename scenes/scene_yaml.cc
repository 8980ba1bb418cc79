#include "scenes/scene_yaml.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/yaml_field.h"

namespace sgcal {
namespace {

constexpr const char* kFormat = "sgcal-scene";
constexpr int kVersion = 1;

// ---- reading -----------------------------------------------------------------

Iso3 ReadRigid(const YamlField& f, const Eigen::Matrix4d& M) {
  if (M.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) f.Fail("a rigid transform with last row [0, 0, 0, 1]", "another last row");
  const Mat3 R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Mat3::Identity()).norm() > 1e-6 || R.determinant() < 0.0)
    f.Fail("a rotation block that is orthonormal to 1e-6 with determinant +1", "a non-rigid matrix");
  // Re-orthonormalise only what people rounded; exact matrices stay bit for bit.
  const bool exact = (R.transpose() * R - Mat3::Identity()).norm() < 1e-14;
  return MakeIso3(exact ? R : NearestRotation(R), M.topRightCorner<3, 1>());
}

// {position_m, rpy_rad | rpy_deg} or {T: 4x4}.
Iso3 ReadPose(const YamlField& f) {
  f.RequireMap({"position_m", "rpy_rad", "rpy_deg", "T"});
  if (f.has("T")) {
    if (f.has("position_m") || f.has("rpy_rad") || f.has("rpy_deg"))
      f.Fail("either T or position_m with rpy_rad/rpy_deg", "both");
    return ReadRigid(f["T"], f["T"].Matrix4());
  }
  const Vec3 p = f["position_m"].Vector3();
  if (f.has("rpy_rad") && f.has("rpy_deg")) f.Fail("one of rpy_rad or rpy_deg", "both");
  Vec3 rpy = Vec3::Zero();
  if (f.has("rpy_rad")) rpy = f["rpy_rad"].Vector3();
  if (f.has("rpy_deg")) rpy = f["rpy_deg"].Vector3() * (M_PI / 180.0);
  return MakeIso3(RotationFromRpy(rpy), p);
}

// Six joint centres: a list of six [x, y, z], or a circle
// {radius_m, angles_deg: [six angles], z_m} (angles about z from the x axis).
PerLeg<Vec3> ReadJoints(const YamlField& f) {
  PerLeg<Vec3> joints{};
  if (f.present() && !f.has("radius_m") && !f.has("angles_deg")) {
    f.RequireList(6);
    for (size_t j = 0; j < 6; ++j) joints[j] = f[j].Vector3();
    return joints;
  }
  f.RequireMap({"radius_m", "angles_deg", "z_m"});
  const double radius = f["radius_m"].PositiveDouble();
  const auto angles = f["angles_deg"].Doubles(6);
  const double z = f["z_m"].DoubleOr(0.0);
  for (size_t j = 0; j < 6; ++j) {
    const double a = angles[j] * M_PI / 180.0;
    joints[j] = Vec3(radius * std::cos(a), radius * std::sin(a), z);
  }
  return joints;
}

Platform ReadPlatform(const YamlField& f) {
  f.RequireMap({"name", "base_joints_m", "effector_joints_m", "encoder_offsets_m", "stroke_m", "leg", "plates",
                "joint_limits_rad", "home_pose"});
  PlatformSpec s;
  if (f.has("name")) s.name = f["name"].String();
  s.A_in_base = ReadJoints(f["base_joints_m"]);
  s.B_in_effector = ReadJoints(f["effector_joints_m"]);
  const auto q0 = f["encoder_offsets_m"].Doubles(6);
  std::copy(q0.begin(), q0.end(), s.q0_m.begin());
  const auto stroke = f["stroke_m"].Doubles(2);
  s.q_min_m = stroke[0];
  s.q_max_m = stroke[1];
  const YamlField leg = f["leg"];
  leg.RequireMap({"radius_m", "observed_section_m", "rod_radius_m", "joint_radius_m"});
  s.leg.radius_m = leg["radius_m"].Double();
  const auto section = leg["observed_section_m"].Doubles(2);
  s.leg.section_start_m = section[0];
  s.leg.section_end_m = section[1];
  s.leg.rod_radius_m = leg["rod_radius_m"].DoubleOr(0.5 * s.leg.radius_m);
  s.leg.joint_radius_m = leg["joint_radius_m"].DoubleOr(1.2 * s.leg.radius_m);
  if (f.has("plates")) {
    const YamlField p = f["plates"];
    p.RequireMap({"base_radius_m", "base_thickness_m", "effector_radius_m", "effector_thickness_m"});
    s.plates.base_radius_m = p["base_radius_m"].DoubleOr(s.plates.base_radius_m);
    s.plates.base_thickness_m = p["base_thickness_m"].DoubleOr(s.plates.base_thickness_m);
    s.plates.effector_radius_m = p["effector_radius_m"].DoubleOr(s.plates.effector_radius_m);
    s.plates.effector_thickness_m = p["effector_thickness_m"].DoubleOr(s.plates.effector_thickness_m);
  }
  if (f.has("joint_limits_rad")) {
    const YamlField l = f["joint_limits_rad"];
    l.RequireMap({"base", "effector"});
    s.joint_limits = JointLimits{.base_max_rad = l["base"].Double(), .effector_max_rad = l["effector"].Double()};
  }
  s.T_base_effector_home = ReadPose(f["home_pose"]);
  if (const auto error = s.FirstProblem()) {
    f.Find(error->field).Fail(error->expected, error->got);
  }
  return Platform::Create(s);
}

Camera ReadCamera(const YamlField& f) {
  f.RequireMap({"name", "intrinsics", "distortion", "placement", "observed_legs"});
  Camera cam;
  cam.name = f["name"].String();
  if (const std::string bad = PortableNameProblem(cam.name); !bad.empty()) f["name"].Fail(kPortableNameRule, bad);
  const YamlField k = f["intrinsics"];
  k.RequireMap({"width", "height", "focal_length_mm", "pixel_pitch_um", "fx", "fy", "cx", "cy"});
  const int width = k["width"].Int(), height = k["height"].Int();
  if (width < 1 || width > 16384) k["width"].Fail("an image width in 1..16384 px");
  if (height < 1 || height > 16384) k["height"].Fail("an image height in 1..16384 px");
  if (k.has("focal_length_mm")) {
    if (k.has("fx") || k.has("fy")) k.Fail("either focal_length_mm with pixel_pitch_um, or fx and fy", "both");
    cam.intrinsics = PinholeIntrinsics::FromFocalLength(k["focal_length_mm"].PositiveDouble(),
                                                        k["pixel_pitch_um"].PositiveDouble(), width, height);
  } else {
    cam.intrinsics.width = width;
    cam.intrinsics.height = height;
    cam.intrinsics.fx = k["fx"].PositiveDouble();
    cam.intrinsics.fy = k["fy"].PositiveDouble();
    cam.intrinsics.cx = 0.5 * (width - 1);
    cam.intrinsics.cy = 0.5 * (height - 1);
  }
  if (k.has("cx")) cam.intrinsics.cx = k["cx"].Double();
  if (k.has("cy")) cam.intrinsics.cy = k["cy"].Double();
  if (f.has("distortion")) {
    const auto d = f["distortion"].Doubles(5);
    std::copy(d.begin(), d.end(), cam.intrinsics.distortion.begin());
  }
  const YamlField p = f["placement"];
  p.RequireMap({"look_at", "T_base_camera"});
  if (p.has("look_at") == p.has("T_base_camera")) p.Fail("exactly one of look_at or T_base_camera");
  if (p.has("look_at")) {
    const YamlField la = p["look_at"];
    la.RequireMap({"eye_m", "target_m", "up"});
    const Vec3 up = la.has("up") ? la["up"].Vector3() : Vec3::UnitZ();
    const auto T = LookAt(la["eye_m"].Vector3(), la["target_m"].Vector3(), up);
    if (!T) la.Fail("an eye distinct from the target and an up direction not along the view", "a degenerate look-at");
    cam.T_base_camera = *T;
  } else {
    cam.T_base_camera = ReadRigid(p["T_base_camera"], p["T_base_camera"].Matrix4());
  }
  cam.observed_legs = f["observed_legs"].Ints();
  return cam;
}

Light ReadLight(const YamlField& f) {
  f.RequireMap({"type", "position_m", "direction", "size_m", "color_rgb", "intensity"});
  Light l;
  const std::string type = f["type"].String();
  if (type == "point") l.type = Light::Type::kPoint;
  else if (type == "area") l.type = Light::Type::kArea;
  else if (type == "environment") l.type = Light::Type::kEnvironment;
  else f["type"].Fail("one of point, area, environment");
  if (l.type != Light::Type::kEnvironment) l.position_in_base = f["position_m"].Vector3();
  if (l.type == Light::Type::kArea) {
    l.direction_in_base = f["direction"].Vector3();
    const auto size = f["size_m"].Doubles(2);
    l.width_m = size[0];
    l.height_m = size[1];
  }
  if (f.has("color_rgb")) l.color_rgb = f["color_rgb"].Vector3();
  l.intensity = f["intensity"].Double();
  return l;
}

Material ReadMaterial(const YamlField& f) {
  f.RequireMap({"base_color_rgb", "metallic", "roughness", "texture"});
  Material m;
  m.base_color_rgb = f["base_color_rgb"].Vector3();
  m.metallic = f["metallic"].DoubleOr(m.metallic);
  m.roughness = f["roughness"].DoubleOr(m.roughness);
  if (f.has("texture")) m.texture = f["texture"].String();
  return m;
}

SensorOptions ReadSensor(const YamlField& f) {
  f.RequireMap({"enabled", "exposure_photons", "quantum_efficiency", "full_well_e", "dark_noise_e", "dsnu_e", "prnu",
                "gain_dn_per_e", "black_level_dn", "bits", "gamma", "vignetting", "defocus_sigma_px",
                "exposures_averaged", "noise"});
  SensorOptions s;
  auto boolean = [&](const char* key, bool fallback) {
    if (!f.has(key)) return fallback;
    const std::string v = f[key].String();
    if (v == "true") return true;
    if (v == "false") return false;
    f[key].Fail("true or false");
  };
  s.enabled = boolean("enabled", s.enabled);
  s.noise = boolean("noise", s.noise);
  s.exposure_photons = f["exposure_photons"].DoubleOr(s.exposure_photons);
  s.quantum_efficiency = f["quantum_efficiency"].DoubleOr(s.quantum_efficiency);
  s.full_well_e = f["full_well_e"].DoubleOr(s.full_well_e);
  s.dark_noise_e = f["dark_noise_e"].DoubleOr(s.dark_noise_e);
  s.dsnu_e = f["dsnu_e"].DoubleOr(s.dsnu_e);
  s.prnu = f["prnu"].DoubleOr(s.prnu);
  s.gain_dn_per_e = f["gain_dn_per_e"].DoubleOr(s.gain_dn_per_e);
  s.black_level_dn = f["black_level_dn"].DoubleOr(s.black_level_dn);
  if (f.has("bits")) s.bits = f["bits"].Int();
  s.gamma = f["gamma"].DoubleOr(s.gamma);
  s.vignetting = f["vignetting"].DoubleOr(s.vignetting);
  s.defocus_sigma_px = f["defocus_sigma_px"].DoubleOr(s.defocus_sigma_px);
  if (f.has("exposures_averaged")) s.exposures_averaged = f["exposures_averaged"].Int();
  const std::string invalid = s.Validate();
  if (!invalid.empty()) f.FailWithMessage(invalid);
  return s;
}

PosePlan ReadPosePlan(const YamlField& f) {
  f.RequireMap({"plan", "count", "band_fraction", "translation_half_range_m", "rotation_half_range_rad",
                "stroke_margin_m", "min_rcond", "max_attempts_per_pose", "list"});
  PosePlan plan;
  const std::string kind = f["plan"].String();
  if (kind == "extreme_leg_lengths") plan.kind = PosePlan::Kind::kExtremeLegLengths;
  else if (kind == "random_workspace") plan.kind = PosePlan::Kind::kRandomWorkspace;
  else if (kind == "explicit") plan.kind = PosePlan::Kind::kExplicit;
  else f["plan"].Fail("one of extreme_leg_lengths, random_workspace, explicit");
  if (plan.kind != PosePlan::Kind::kExplicit) {
    plan.count = f["count"].Int();
    if (plan.count < 1 || plan.count > 100000) f["count"].Fail("a pose count in 1..100000");
  }
  plan.band_fraction = f["band_fraction"].DoubleOr(plan.band_fraction);
  if (f.has("translation_half_range_m")) plan.translation_half_range_m = f["translation_half_range_m"].Vector3();
  if (f.has("rotation_half_range_rad")) plan.rotation_half_range_rad = f["rotation_half_range_rad"].Vector3();
  plan.workspace.stroke_margin_m = f["stroke_margin_m"].DoubleOr(plan.workspace.stroke_margin_m);
  plan.workspace.min_rcond = f["min_rcond"].DoubleOr(plan.workspace.min_rcond);
  if (f.has("max_attempts_per_pose")) plan.max_attempts_per_pose = f["max_attempts_per_pose"].Int();
  if (plan.kind == PosePlan::Kind::kExplicit) {
    const YamlField list = f["list"];
    const size_t n = list.ListSize();
    if (n == 0) list.Fail("at least one pose");
    for (size_t i = 0; i < n; ++i) {
      ExplicitPose pose;
      if (list[i].has("encoder_m")) {
        list[i].RequireMap({"encoder_m"});
        const auto q = list[i]["encoder_m"].Doubles(6);
        PerLeg<double> qq{};
        std::copy(q.begin(), q.end(), qq.begin());
        pose.encoder_m = qq;
      } else {
        pose.T_base_effector = ReadPose(list[i]);
      }
      plan.poses.push_back(pose);
    }
  } else if (f.has("list")) {
    f["list"].Fail("no list (only the explicit plan takes one)", "a list");
  }
  const std::string invalid = plan.Validate();
  if (!invalid.empty()) f.FailWithMessage(invalid);
  return plan;
}

// ---- writing -----------------------------------------------------------------

std::string Num(double v) { return fmt::format("{}", v); }

void EmitVec(YAML::Emitter& out, const double* v, size_t n) {
  out << YAML::Flow << YAML::BeginSeq;
  for (size_t i = 0; i < n; ++i) out << Num(v[i]);
  out << YAML::EndSeq;
}
void EmitVec(YAML::Emitter& out, const Vec3& v) { EmitVec(out, v.data(), 3); }

void EmitMatrix(YAML::Emitter& out, const Iso3& T) {
  out << YAML::BeginSeq;
  for (int r = 0; r < 4; ++r) {
    const Eigen::RowVector4d row = T.matrix().row(r);
    EmitVec(out, row.data(), 4);
  }
  out << YAML::EndSeq;
}

// Refuses nesting deeper than sgcal's scenes ever need before yaml-cpp's
// recursive parser sees it: flow brackets outside quotes and comments, and
// block indentation.
void CheckSceneNesting(const std::string& text, const std::string& source_name) {
  int depth = 0, line = 1, column = 0;
  char quote = 0;
  bool comment = false, indent = true;
  for (const char c : text) {
    if (c == '\n') {
      ++line, column = 0, comment = false, indent = true;
      quote = 0;  // quoted scalars do not run over lines in sgcal scenes
      continue;
    }
    ++column;
    if (indent && c != ' ') indent = false;
    if (indent && column > kMaxSceneIndent)
      throw InputError(fmt::format("{}: line {}: expected indentation of at most {} columns (docs/limits.md), got more",
                                   source_name, line, kMaxSceneIndent));
    if (comment) continue;
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '#') comment = true;
    else if (c == '"' || c == '\'') quote = c;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxSceneNesting)
        throw InputError(fmt::format("{}: line {}: expected nesting of at most {} levels (docs/limits.md), got deeper",
                                     source_name, line, kMaxSceneNesting));
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

namespace {

Scene ParseCheckedSceneYaml(const std::string& text, const std::string& source_name);

}  // namespace

Scene ParseSceneYaml(const std::string& text, const std::string& source_name) {
  CheckSceneNesting(text, source_name);
  try {
    return ParseCheckedSceneYaml(text, source_name);
  } catch (const YAML::Exception& e) {  // a conversion yaml-cpp refuses where a field reader did not expect one
    throw InputError(fmt::format("{}: line {}: not a valid scene: {}", source_name, e.mark.line + 1, e.msg));
  }
}

namespace {

Scene ParseCheckedSceneYaml(const std::string& text, const std::string& source_name) {
  const YamlField root = YamlField::Parse(text, source_name);
  root.RequireMap({"format", "version", "name", "seed", "platform", "cameras", "lights", "materials", "poses", "sensor"});
  if (root["format"].String() != kFormat) root["format"].Fail(std::string("'") + kFormat + "'");
  if (root["version"].Int() != kVersion) root["version"].Fail(std::to_string(kVersion));
  const std::string name = root.has("name") ? root["name"].String() : "scene";
  const std::uint64_t seed = root.has("seed") ? root["seed"].UInt64() : 1;
  Platform platform = ReadPlatform(root["platform"]);
  std::vector<Camera> cameras;
  const size_t n_cameras = root["cameras"].ListSize();
  for (size_t i = 0; i < n_cameras; ++i) cameras.push_back(ReadCamera(root["cameras"][i]));
  std::vector<Light> lights;
  if (!root.has("lights")) lights = DefaultLights(LightScale(platform));
  else
    for (size_t i = 0, n = root["lights"].ListSize(); i < n; ++i) lights.push_back(ReadLight(root["lights"][i]));
  std::map<std::string, Material> materials;
  if (root.has("materials")) {
    const YamlField m = root["materials"];
    m.RequireMap({"leg_body", "leg_rod", "joints", "base_plate", "effector_plate", "floor", "background"});
    for (const std::string& part : MaterialParts())
      if (m.has(part)) materials[part] = ReadMaterial(m[part]);
  }
  PosePlan plan = ReadPosePlan(root["poses"]);
  const SensorOptions sensor = root.has("sensor") ? ReadSensor(root["sensor"]) : SensorOptions{};
  Scene scene{.name = name, .seed = seed, .platform = platform, .cameras = cameras, .lights = lights,
              .materials = materials, .pose_plan = plan, .sensor = sensor, .distractors = {}};
  if (const auto error = FirstSceneProblem(scene)) root.Find(error->field).Fail(error->expected, error->got);
  try {
    ResolvePosePlan(scene.platform, scene.pose_plan, scene.seed);
  } catch (const InputError& e) {
    throw InputError(source_name + ": " + e.what());
  }
  return scene;
}

}  // namespace

Scene LoadSceneFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": not a regular file (expected a YAML scene file)");
  if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > kMaxSceneBytes)
    throw InputError(fmt::format("{}: {} bytes, more than the {} bytes of a scene file (docs/limits.md)", path,
                                 std::filesystem::file_size(path, ec), kMaxSceneBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the scene file (expected a readable YAML file)");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": error while reading the scene file");
  return ParseSceneYaml(ss.str(), path);
}

namespace {

// SceneToYaml, one section each (the keys of docs/scene-format.md).
void EmitPlatform(YAML::Emitter& out, const PlatformSpec& s) {
  out << YAML::Key << "platform" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  out << YAML::Key << "base_joints_m" << YAML::Value << YAML::BeginSeq;
  for (const Vec3& a : s.A_in_base) EmitVec(out, a);
  out << YAML::EndSeq;
  out << YAML::Key << "effector_joints_m" << YAML::Value << YAML::BeginSeq;
  for (const Vec3& b : s.B_in_effector) EmitVec(out, b);
  out << YAML::EndSeq;
  out << YAML::Key << "encoder_offsets_m" << YAML::Value;
  EmitVec(out, s.q0_m.data(), 6);
  const double stroke[2] = {s.q_min_m, s.q_max_m};
  out << YAML::Key << "stroke_m" << YAML::Value;
  EmitVec(out, stroke, 2);
  out << YAML::Key << "leg" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "radius_m" << YAML::Value << Num(s.leg.radius_m);
  const double section[2] = {s.leg.section_start_m, s.leg.section_end_m};
  out << YAML::Key << "observed_section_m" << YAML::Value;
  EmitVec(out, section, 2);
  out << YAML::Key << "rod_radius_m" << YAML::Value << Num(s.leg.rod_radius_m);
  out << YAML::Key << "joint_radius_m" << YAML::Value << Num(s.leg.joint_radius_m);
  out << YAML::EndMap;
  out << YAML::Key << "plates" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "base_radius_m" << YAML::Value << Num(s.plates.base_radius_m);
  out << YAML::Key << "base_thickness_m" << YAML::Value << Num(s.plates.base_thickness_m);
  out << YAML::Key << "effector_radius_m" << YAML::Value << Num(s.plates.effector_radius_m);
  out << YAML::Key << "effector_thickness_m" << YAML::Value << Num(s.plates.effector_thickness_m);
  out << YAML::EndMap;
  if (s.joint_limits) {
    out << YAML::Key << "joint_limits_rad" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "base" << YAML::Value << Num(s.joint_limits->base_max_rad);
    out << YAML::Key << "effector" << YAML::Value << Num(s.joint_limits->effector_max_rad);
    out << YAML::EndMap;
  }
  out << YAML::Key << "home_pose" << YAML::Value << YAML::BeginMap << YAML::Key << "T" << YAML::Value;
  EmitMatrix(out, s.T_base_effector_home);
  out << YAML::EndMap;
  out << YAML::EndMap;
}

void EmitCameras(YAML::Emitter& out, const std::vector<Camera>& cameras) {
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const Camera& c : cameras) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << c.name;
    out << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "width" << YAML::Value << c.intrinsics.width;
    out << YAML::Key << "height" << YAML::Value << c.intrinsics.height;
    out << YAML::Key << "fx" << YAML::Value << Num(c.intrinsics.fx);
    out << YAML::Key << "fy" << YAML::Value << Num(c.intrinsics.fy);
    out << YAML::Key << "cx" << YAML::Value << Num(c.intrinsics.cx);
    out << YAML::Key << "cy" << YAML::Value << Num(c.intrinsics.cy);
    out << YAML::EndMap;
    if (c.intrinsics.has_distortion()) {
      out << YAML::Key << "distortion" << YAML::Value;
      EmitVec(out, c.intrinsics.distortion.data(), 5);
    }
    out << YAML::Key << "placement" << YAML::Value << YAML::BeginMap << YAML::Key << "T_base_camera"
        << YAML::Value;
    EmitMatrix(out, c.T_base_camera);
    out << YAML::EndMap;
    out << YAML::Key << "observed_legs" << YAML::Value << YAML::Flow << c.observed_legs;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void EmitLights(YAML::Emitter& out, const std::vector<Light>& lights) {
  out << YAML::Key << "lights" << YAML::Value << YAML::BeginSeq;
  for (const Light& l : lights) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "type" << YAML::Value << ToString(l.type);
    if (l.type != Light::Type::kEnvironment) {
      out << YAML::Key << "position_m" << YAML::Value;
      EmitVec(out, l.position_in_base);
    }
    if (l.type == Light::Type::kArea) {
      out << YAML::Key << "direction" << YAML::Value;
      EmitVec(out, l.direction_in_base);
      const double size[2] = {l.width_m, l.height_m};
      out << YAML::Key << "size_m" << YAML::Value;
      EmitVec(out, size, 2);
    }
    out << YAML::Key << "color_rgb" << YAML::Value;
    EmitVec(out, l.color_rgb);
    out << YAML::Key << "intensity" << YAML::Value << Num(l.intensity);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void EmitMaterials(YAML::Emitter& out, const std::map<std::string, Material>& materials) {
  out << YAML::Key << "materials" << YAML::Value << YAML::BeginMap;
  for (const auto& [part, m] : materials) {
    out << YAML::Key << part << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "base_color_rgb" << YAML::Value;
    EmitVec(out, m.base_color_rgb);
    out << YAML::Key << "metallic" << YAML::Value << Num(m.metallic);
    out << YAML::Key << "roughness" << YAML::Value << Num(m.roughness);
    out << YAML::Key << "texture" << YAML::Value << m.texture;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

void EmitSensor(YAML::Emitter& out, const SensorOptions& so) {
  out << YAML::Key << "sensor" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "enabled" << YAML::Value << (so.enabled ? "true" : "false");
  out << YAML::Key << "exposure_photons" << YAML::Value << Num(so.exposure_photons);
  out << YAML::Key << "quantum_efficiency" << YAML::Value << Num(so.quantum_efficiency);
  out << YAML::Key << "full_well_e" << YAML::Value << Num(so.full_well_e);
  out << YAML::Key << "dark_noise_e" << YAML::Value << Num(so.dark_noise_e);
  out << YAML::Key << "dsnu_e" << YAML::Value << Num(so.dsnu_e);
  out << YAML::Key << "prnu" << YAML::Value << Num(so.prnu);
  out << YAML::Key << "gain_dn_per_e" << YAML::Value << Num(so.gain_dn_per_e);
  out << YAML::Key << "black_level_dn" << YAML::Value << Num(so.black_level_dn);
  out << YAML::Key << "bits" << YAML::Value << so.bits;
  out << YAML::Key << "gamma" << YAML::Value << Num(so.gamma);
  out << YAML::Key << "vignetting" << YAML::Value << Num(so.vignetting);
  out << YAML::Key << "defocus_sigma_px" << YAML::Value << Num(so.defocus_sigma_px);
  out << YAML::Key << "exposures_averaged" << YAML::Value << so.exposures_averaged;
  out << YAML::Key << "noise" << YAML::Value << (so.noise ? "true" : "false");
  out << YAML::EndMap;
}

void EmitPosePlan(YAML::Emitter& out, const PosePlan& p) {
  out << YAML::Key << "poses" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "plan" << YAML::Value << ToString(p.kind);
  if (p.kind != PosePlan::Kind::kExplicit) out << YAML::Key << "count" << YAML::Value << p.count;
  if (p.kind == PosePlan::Kind::kExtremeLegLengths)
    out << YAML::Key << "band_fraction" << YAML::Value << Num(p.band_fraction);
  if (p.kind == PosePlan::Kind::kRandomWorkspace) {
    out << YAML::Key << "translation_half_range_m" << YAML::Value;
    EmitVec(out, p.translation_half_range_m);
    out << YAML::Key << "rotation_half_range_rad" << YAML::Value;
    EmitVec(out, p.rotation_half_range_rad);
  }
  out << YAML::Key << "stroke_margin_m" << YAML::Value << Num(p.workspace.stroke_margin_m);
  out << YAML::Key << "min_rcond" << YAML::Value << Num(p.workspace.min_rcond);
  out << YAML::Key << "max_attempts_per_pose" << YAML::Value << p.max_attempts_per_pose;
  if (p.kind == PosePlan::Kind::kExplicit) {
    out << YAML::Key << "list" << YAML::Value << YAML::BeginSeq;
    for (const ExplicitPose& e : p.poses) {
      out << YAML::BeginMap;
      if (e.T_base_effector) {
        out << YAML::Key << "T" << YAML::Value;
        EmitMatrix(out, *e.T_base_effector);
      } else {
        out << YAML::Key << "encoder_m" << YAML::Value;
        EmitVec(out, e.encoder_m->data(), 6);
      }
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

}  // namespace

std::string SceneToYaml(const Scene& scene) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kFormat;
  out << YAML::Key << "version" << YAML::Value << kVersion;
  out << YAML::Key << "name" << YAML::Value << scene.name;
  out << YAML::Key << "seed" << YAML::Value << scene.seed;
  EmitPlatform(out, scene.platform.spec());
  EmitCameras(out, scene.cameras);
  EmitLights(out, scene.lights);
  EmitMaterials(out, scene.materials);
  EmitSensor(out, scene.sensor);
  EmitPosePlan(out, scene.pose_plan);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace sgcal
