#include "render/ground_truth.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "io/dataset_file.h"
#include "io/json_file.h"
#include "scenes/kinematics.h"
#include "scenes/outline_visibility.h"

namespace sgcal {

FrameTruth ComputeFrameTruth(const Scene& scene, int camera_placement, int pose_index, int shot_index,
                             const Iso3& T_base_effector, const PerLeg<double>& encoder_readings_m,
                             const VisibilityOptions& o) {
  const Platform& p = scene.platform;
  FrameTruth truth;
  truth.camera_placement = camera_placement;
  truth.pose_index = pose_index;
  truth.shot_index = shot_index;
  truth.camera = scene.cameras[static_cast<size_t>(camera_placement)];
  truth.id = fmt::format("{}_p{:03d}_s{}", truth.camera.name, pose_index, shot_index);
  truth.T_camera_base = truth.camera.T_camera_base();
  truth.T_base_effector = T_base_effector;
  truth.encoder_readings_m = encoder_readings_m;
  const LegState legs = InverseKinematics(p, T_base_effector);
  truth.leg_lengths_m = legs.length_m;
  const std::vector<CameraSolid> solids = SolidsInCamera(p, T_base_effector, truth.T_camera_base, scene.distractors);
  const PinholeIntrinsics& k = truth.camera.intrinsics;
  const double R = p.leg().radius_m, s0 = p.leg().section_start_m, s1 = p.leg().section_end_m;
  for (int j = 0; j < 6; ++j) {
    LegTruth& leg = truth.legs[static_cast<size_t>(j)];
    leg.index = j + 1;
    leg.radius_m = R;
    leg.A_camera = truth.T_camera_base * p.A_in_base(j);
    leg.B_camera = truth.T_camera_base * (T_base_effector * p.B_in_effector(j));
    leg.u_camera = truth.T_camera_base.linear() * legs.u_in_base[static_cast<size_t>(j)];
    const auto image = ProjectLeg(k, leg.A_camera, leg.u_camera, R, s0, s1);
    if (!image) {
      leg.status = "behind_camera";
      continue;
    }
    leg.projected = true;
    leg.image = *image;
    bool any_occluded = false, any_outside = false;
    const double eps[2] = {+1.0, -1.0};
    for (size_t i = 0; i < 2; ++i) {
      int visible = 0;
      const int n = o.samples_per_line;
      const auto outline_point = [&](double fraction) {
        return Vec3(leg.A_camera + (s0 + (s1 - s0) * fraction) * leg.u_camera - eps[i] * R * leg.image.h_camera[i]);
      };
      int run_start = -1;
      const auto close_run = [&](int end) {  // samples [run_start, end) were visible
        if (run_start < 0) return;
        leg.visible_segments_px[i].push_back({k.Project(outline_point(static_cast<double>(run_start) / n)),
                                              k.Project(outline_point(static_cast<double>(end) / n))});
        leg.visible_runs[i].push_back({static_cast<double>(run_start) / n, static_cast<double>(end) / n});
        run_start = -1;
      };
      for (int s = 0; s < n; ++s) {
        const Vec3 P = outline_point((s + 0.5) / n);
        bool seen = false;
        if (!(P.z() > 0.0)) {
          any_outside = true;
        } else {
          const Vec2 px = k.Project(P);
          const double m = o.image_margin_px;
          if (!(px.x() >= m - 0.5 && px.x() <= k.width - 0.5 - m && px.y() >= m - 0.5 && px.y() <= k.height - 0.5 - m)) {
            any_outside = true;
          } else if (HiddenByOtherPart(solids, P, leg.index)) {
            any_occluded = true;
          } else {
            seen = true;
            ++visible;
          }
        }
        if (seen && run_start < 0) run_start = s;
        if (!seen) close_run(s);
      }
      close_run(n);
      leg.visible_fraction[i] = static_cast<double>(visible) / n;
      leg.visible_length_px[i] = leg.visible_fraction[i] * (leg.image.segments_px[i][1] - leg.image.segments_px[i][0]).norm();
    }
    leg.in_view = true;
    for (size_t i = 0; i < 2; ++i)
      leg.in_view = leg.in_view && leg.visible_length_px[i] >= o.min_visible_px && leg.visible_fraction[i] >= o.min_visible_fraction;
    leg.status = leg.in_view                         ? "ok"
                 : any_occluded && !any_outside      ? "occluded"
                 : any_outside                       ? "out_of_view"
                                                     : "too_short";  // all visible, but shorter than min_visible_px
  }
  return truth;
}

nlohmann::json TruthToJson(const FrameTruth& t) {
  nlohmann::json legs = nlohmann::json::array();
  for (const LegTruth& l : t.legs) {
    nlohmann::json leg = {{"index", l.index},
                          {"radius", l.radius_m},
                          {"A_camera", {l.A_camera.x(), l.A_camera.y(), l.A_camera.z()}},
                          {"B_camera", {l.B_camera.x(), l.B_camera.y(), l.B_camera.z()}},
                          {"u_camera", {l.u_camera.x(), l.u_camera.y(), l.u_camera.z()}},
                          {"in_view", l.in_view},
                          {"status", l.status}};
    if (l.projected) {
      nlohmann::json lines = nlohmann::json::array(), h = nlohmann::json::array(), segments = nlohmann::json::array();
      for (size_t i = 0; i < 2; ++i) {
        const auto& li = l.image.lines_px[i];
        lines.push_back({li.x(), li.y(), li.z()});
        const auto& hi = l.image.h_camera[i];
        h.push_back({hi.x(), hi.y(), hi.z()});
        const auto& s = l.image.segments_px[i];
        segments.push_back({{s[0].x(), s[0].y()}, {s[1].x(), s[1].y()}});
      }
      leg["lines_px"] = lines;
      leg["h_camera"] = h;
      leg["segments_px"] = segments;
      leg["visible_fraction"] = {l.visible_fraction[0], l.visible_fraction[1]};
      leg["visible_length_px"] = {l.visible_length_px[0], l.visible_length_px[1]};
      nlohmann::json parts = nlohmann::json::array();
      for (size_t i = 0; i < 2; ++i) {
        nlohmann::json runs = nlohmann::json::array();
        for (const auto& r : l.visible_segments_px[i]) runs.push_back({{r[0].x(), r[0].y()}, {r[1].x(), r[1].y()}});
        parts.push_back(runs);
      }
      leg["visible_segments_px"] = parts;
      leg["visible_runs"] = {l.visible_runs[0], l.visible_runs[1]};
    } else {
      leg["lines_px"] = nullptr;
      leg["h_camera"] = nullptr;
      leg["segments_px"] = nullptr;
    }
    legs.push_back(leg);
  }
  FrameInfo info;
  info.id = t.id;
  info.camera_name = t.camera.name;
  info.intrinsics = t.camera.intrinsics;
  info.camera_placement = t.camera_placement;
  info.pose_index = t.pose_index;
  info.shot_index = t.shot_index;
  info.encoder_readings_m = t.encoder_readings_m;
  nlohmann::json j = FrameInfoJson(info, "sgcal-truth");
  j["T_camera_base"] = ToJson(Eigen::Matrix4d(t.T_camera_base.matrix()));
  j["T_base_effector"] = ToJson(Eigen::Matrix4d(t.T_base_effector.matrix()));
  j["leg_lengths"] = std::vector<double>(t.leg_lengths_m.begin(), t.leg_lengths_m.end());
  j["legs"] = legs;
  return j;
}

}  // namespace sgcal
