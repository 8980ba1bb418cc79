#include "pipeline/scene_report.h"

#include <cmath>

#include <fmt/format.h>

#include "scenes/identification.h"
#include "scenes/kinematics.h"

namespace sgcal {
namespace {
constexpr double kMm = 1e3;
constexpr double kDeg = 180.0 / M_PI;
std::string Mm3(const Vec3& v) { return fmt::format("[{:9.3f}, {:9.3f}, {:9.3f}]", v.x() * kMm, v.y() * kMm, v.z() * kMm); }
std::string Deg3(const Vec3& v) { return fmt::format("[{:7.3f}, {:7.3f}, {:7.3f}]", v.x() * kDeg, v.y() * kDeg, v.z() * kDeg); }
}  // namespace

std::string DescribeScene(const Scene& scene, const std::string& source, const std::vector<Iso3>& poses) {
  const Platform& p = scene.platform;
  std::string out;
  auto line = [&out](const std::string& s) { out += s + "\n"; };
  line(fmt::format("Scene '{}' ({}), seed {}", scene.name, source, scene.seed));
  line("");
  line(fmt::format("Platform '{}'", p.name()));
  line("  leg  A_in_base (mm)                       B_in_effector (mm)                   q0 (mm)");
  for (int j = 0; j < 6; ++j)
    line(fmt::format("  {}    {}  {}  {:8.3f}", j + 1, Mm3(p.A_in_base(j)), Mm3(p.B_in_effector(j)), p.q0_m(j) * kMm));
  line(fmt::format("  encoder stroke [{:.3f}, {:.3f}] mm", p.q_min_m() * kMm, p.q_max_m() * kMm));
  line(fmt::format("  observed leg section: radius {:.3f} mm, from {:.3f} to {:.3f} mm along the leg from A_j",
                   p.leg().radius_m * kMm, p.leg().section_start_m * kMm, p.leg().section_end_m * kMm));
  if (p.joint_limits())
    line(fmt::format("  joint limits: {:.2f} deg (base), {:.2f} deg (effector) from the plate normal",
                     p.joint_limits()->base_max_rad * kDeg, p.joint_limits()->effector_max_rad * kDeg));
  else
    line("  joint limits: none");
  const Iso3& home = p.T_base_effector_home();
  const LegState legs = InverseKinematics(p, home);
  line(fmt::format("  home pose: position {} mm, roll-pitch-yaw {} deg", Mm3(home.translation()),
                   Deg3(RpyFromRotation(home.linear()))));
  std::string lengths, readings;
  for (size_t j = 0; j < 6; ++j) {
    lengths += fmt::format(" {:.3f}", legs.length_m[j] * kMm);
    readings += fmt::format(" {:.3f}", legs.encoder_m[j] * kMm);
  }
  line("  home leg lengths (mm):" + lengths);
  line("  home encoder readings (mm):" + readings);
  line(fmt::format("  home Jacobian rcond (scaled by {:.3f} mm): {:.4f}", p.effector_scale_m() * kMm,
                   JacobianRcond(p, home)));
  line("");
  line("Identification parameters (paper Table 2; frames from joints 1, 3, 5; mm)");
  const IdentificationParameters params = ParametersFromPlatform(p);
  const auto& names = ParameterNames();
  for (int row = 0; row < 5; ++row) {
    std::string s = " ";
    for (int col = 0; col < 6; ++col) {
      const int i = row * 6 + col;
      s += fmt::format(" {:>5} {:9.3f}", names[static_cast<size_t>(i)], params[i] * kMm);
    }
    line(s);
  }
  line("");
  line(fmt::format("Cameras ({})", scene.cameras.size()));
  for (const Camera& c : scene.cameras) {
    const auto& k = c.intrinsics;
    std::string legs_list;
    for (int l : c.observed_legs) legs_list += fmt::format(" {}", l);
    line(fmt::format("  {}: {}x{} px, fx {:.2f} fy {:.2f} cx {:.2f} cy {:.2f} px{}", c.name, k.width, k.height, k.fx,
                     k.fy, k.cx, k.cy, k.has_distortion() ? ", with distortion" : ""));
    line(fmt::format("    centre {} mm, viewing direction [{:.3f}, {:.3f}, {:.3f}], observed legs{}",
                     Mm3(c.T_base_camera.translation()), c.T_base_camera.linear()(0, 2), c.T_base_camera.linear()(1, 2),
                     c.T_base_camera.linear()(2, 2), legs_list));
  }
  line("");
  line(fmt::format("Lights ({})", scene.lights.size()));
  for (const Light& l : scene.lights)
    line(fmt::format("  {}: intensity {:.3g}, colour [{:.2f}, {:.2f}, {:.2f}]{}", ToString(l.type), l.intensity,
                     l.color_rgb.x(), l.color_rgb.y(), l.color_rgb.z(),
                     l.type == Light::Type::kEnvironment ? "" : ", at " + Mm3(l.position_in_base) + " mm"));
  line(fmt::format("Materials ({})", scene.materials.size()));
  for (const auto& [part, m] : scene.materials)
    line(fmt::format("  {:<15} colour [{:.2f}, {:.2f}, {:.2f}], metallic {:.2f}, roughness {:.2f}, texture {}", part,
                     m.base_color_rgb.x(), m.base_color_rgb.y(), m.base_color_rgb.z(), m.metallic, m.roughness,
                     m.texture));
  line("");
  line(fmt::format("Pose plan: {}, {} poses", ToString(scene.pose_plan.kind), poses.size()));
  line("  k   position (mm)                        roll-pitch-yaw (deg)         encoder readings (mm)");
  for (size_t k = 0; k < poses.size(); ++k) {
    const LegState s = InverseKinematics(p, poses[k]);
    std::string q;
    for (double v : s.encoder_m) q += fmt::format(" {:7.3f}", v * kMm);
    line(fmt::format("  {:<3} {}  {}  {}", k + 1, Mm3(poses[k].translation()), Deg3(RpyFromRotation(poses[k].linear())), q));
  }
  return out;
}

}  // namespace sgcal
