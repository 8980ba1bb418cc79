#include "calib/paper_calibration.h"

#include <chrono>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "scenes/errors.h"

namespace sgcal {

const char* ToString(CalibrationMethod m) { return m == CalibrationMethod::kMaximumLikelihood ? "ml" : "paper"; }

std::optional<CalibrationMethod> ParseCalibrationMethod(const std::string& name) {
  for (CalibrationMethod m : {CalibrationMethod::kPaper, CalibrationMethod::kMaximumLikelihood})
    if (name == ToString(m)) return m;
  return std::nullopt;
}

std::string CalibrationOptions::Validate() const {
  if (std::string e = ml.Validate(); !e.empty()) return e;
  if (min_poses_per_leg < 2) return fmt::format("min_poses_per_leg: expected >= 2, got {}", min_poses_per_leg);
  if (std::string e = joint_centre.Validate(); !e.empty()) return e;
  return solver.Validate();
}

std::string CalibrationSummary::BriefReport() const {
  if (ml) return ml->BriefReport() + fmt::format(", {:.3f} s", seconds);
  int joints = 0, clear = 0;
  for (const PlacementReport& p : placements)
    for (const JointCentreFit& f : p.joints) {
      ++joints;
      if (f.verdict == ClearanceVerdict::kNoClearance || f.verdict == ClearanceVerdict::kNoiseUnknown) ++clear;
    }
  return fmt::format("method {} (axis point M_{}): {} placements, {} joint centres ({} without clearance), base RMS "
                     "{:.2f} um, offsets RMS {:.2f} um, effector RMS {:.2f} um, {:.3f} s",
                     ToString(method), ToString(axis_point), placements.size(), joints, clear, base.rms_m * 1e6,
                     offsets.rms_m * 1e6, effector.rms_m * 1e6, seconds);
}

std::string CalibrationSummary::ClearanceReport() const {
  if (clearance.empty()) return "";
  std::string s = "  joint clearance (eq. 6 distances against the axis noise, chi^2 test):";
  for (const JointClearanceTest& t : clearance)
    s += fmt::format(" A{} p={:.3g}{}", t.leg, t.p_value, t.clearance ? " CLEARANCE" : "");
  return s + "\n";
}

std::string CalibrationSummary::FullReport() const {
  std::string s = BriefReport() + "\n";
  s += ClearanceReport();
  if (ml) {
    s += "  " + ml->solve.FullReport();
    s += fmt::format("  weighting: {} leg observations whitened by their covariance (variance factor {:.3f}), the rest "
                     "isotropic with plane sigma {:.2f} um\n",
                     ml->whitened_observations, ml->variance_factor, ml->sigma_plane_m * 1e6);
    if (ml->uncertainty) s += ml->uncertainty->Report();
    return s;
  }
  s += "Step 1, joint centres in the camera frames (eq. 6) and joint-clearance check:\n";
  for (const PlacementReport& p : placements) {
    s += fmt::format("  placement {} ({}), {} poses, legs", p.placement, p.camera, p.poses);
    for (int l : p.legs) s += fmt::format(" {}", l);
    if (!p.legs_left_out.empty()) {
      s += " (left out, seen too rarely:";
      for (int l : p.legs_left_out) s += fmt::format(" {}", l);
      s += ")";
    }
    s += "\n";
    for (const JointCentreFit& f : p.joints) {
      s += fmt::format("    A{}: {} poses, distance RMS {:.1f} um", f.leg, f.poses_used, f.rms_m * 1e6);
      if (f.expected_rms_m > 0.0)
        s += fmt::format(" (noise predicts {:.1f} um, ratio {:.2f})", f.expected_rms_m * 1e6, f.noise_ratio);
      s += fmt::format(", condition {:.3g}: {}", f.condition, ToString(f.verdict));
      if (!f.outlier_poses.empty()) {
        s += "; outlier poses left out:";
        for (int k : f.outlier_poses) s += fmt::format(" {}", k);
      }
      s += "\n";
    }
  }
  s += "Step 2, base joints (eq. 7-9):\n  " + base.FullReport();
  s += "Step 3, encoder offsets (eq. 10-11):\n  " + offsets.FullReport();
  s += "        effector joints (eq. 6-9):\n  " + effector.FullReport();
  return s;
}

namespace {

// Eq. 6 for every leg of one placement seen at min_poses_per_leg poses or more (the others listed as left out).
PlacementReport FitPlacementJoints(const PlacementMeasurements& pm, const CalibrationOptions& options) {
  PlacementReport rep;
  rep.placement = pm.placement;
  rep.camera = pm.camera;
  rep.poses = static_cast<int>(pm.poses.size());
  for (int j = 1; j <= 6; ++j) {
    std::vector<AxisMeasurement> axes;
    std::vector<int> idx;
    for (const PoseMeasurement& p : pm.poses)
      if (const auto& m = p.legs[static_cast<size_t>(j - 1)]) {
        axes.push_back(*m);
        idx.push_back(p.pose_index);
      }
    if (axes.empty()) continue;
    if (static_cast<int>(axes.size()) < options.min_poses_per_leg) {
      rep.legs_left_out.push_back(j);
      continue;
    }
    rep.joints.push_back(FitJointCentre(j, axes, idx, options.joint_centre));
    rep.legs.push_back(j);
  }
  return rep;
}

std::vector<JointClearanceTest> ClearanceOf(const std::vector<PlacementReport>& placements,
                                            const CalibrationOptions& options) {
  std::vector<JointCentreFit> fits;
  for (const PlacementReport& p : placements) fits.insert(fits.end(), p.joints.begin(), p.joints.end());
  return TestJointClearance(fits, options.joint_centre.clearance_alpha);
}

}  // namespace

CalibrationSummary CalibratePaper(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                                  const CalibrationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string e = options.Validate(); !e.empty()) throw InputError("calibration options: " + e);
  if (measurements.empty()) throw InputError("calibration: no observations");
  CalibrationSummary out;
  out.axis_point = options.axis_point;
  out.initial = ParametersFromPlatform(a_priori);

  // Step 1: A_j in each camera frame (eq. 6).
  std::vector<OffsetPlacementData> offset_data;
  std::vector<PairDistance> base_distances;
  for (const PlacementMeasurements& pm : measurements) {
    PlacementReport rep = FitPlacementJoints(pm, options);
    OffsetPlacementData od;
    od.placement = pm.placement;
    od.poses = pm.poses;
    // Legs seen too rarely, and each joint's outlier poses, are left out of eq. 10-11 too.
    for (int j : rep.legs_left_out)
      for (PoseMeasurement& p : od.poses) p.legs[static_cast<size_t>(j - 1)].reset();
    for (const JointCentreFit& fit : rep.joints) {
      for (int k : fit.outlier_poses)
        for (PoseMeasurement& p : od.poses)
          if (p.pose_index == k) p.legs[static_cast<size_t>(fit.leg - 1)].reset();
      od.A_camera[static_cast<size_t>(fit.leg - 1)] = fit.centre;
    }
    for (size_t a = 0; a < rep.joints.size(); ++a)
      for (size_t b = a + 1; b < rep.joints.size(); ++b)
        base_distances.push_back({rep.joints[a].leg, rep.joints[b].leg, pm.placement,
                                  (rep.joints[a].centre - rep.joints[b].centre).norm()});
    out.placements.push_back(std::move(rep));
    offset_data.push_back(std::move(od));
  }
  out.clearance = ClearanceOf(out.placements, options);

  // Step 2: base joints (eq. 7-9); the camera-frame centres settle the handedness.
  std::vector<JointView> base_views;
  for (const PlacementReport& p : out.placements) {
    JointView view;
    for (const JointCentreFit& f : p.joints) view.push_back({f.leg, f.centre});
    base_views.push_back(std::move(view));
  }
  const PerLeg<Vec3> A = PlateFromDistances(base_distances, out.initial.A_in_base_id(), options.solver,
                                            "base joints", &out.base, base_views);
  // Step 3: offsets (eq. 10-11), then the effector joints.
  const OffsetsResult off = SolveEncoderOffsets(offset_data, out.initial.q0_m(), options.solver);
  out.offsets = off.summary;
  const PerLeg<Vec3> B = PlateFromDistances(off.effector_distances, out.initial.B_in_effector_id(), options.solver,
                                            "effector joints", &out.effector, off.effector_views);
  const PlateParameters pa = PlateParametersFromJoints(A), pb = PlateParametersFromJoints(B);
  for (int i = 0; i < 12; ++i) {
    out.identified[i] = pa[static_cast<size_t>(i)];
    out.identified[12 + i] = pb[static_cast<size_t>(i)];
  }
  for (int j = 0; j < 6; ++j) out.identified[24 + j] = off.q0_m[static_cast<size_t>(j)];
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

CalibrationSummary Calibrate(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                             const CalibrationOptions& options) {
  if (const std::string e = options.Validate(); !e.empty()) throw InputError("calibration options: " + e);
  if (options.method == CalibrationMethod::kPaper) return CalibratePaper(measurements, a_priori, options);
  const auto t0 = std::chrono::steady_clock::now();
  if (measurements.empty()) throw InputError("calibration: no observations");
  CalibrationSummary out;
  out.method = CalibrationMethod::kMaximumLikelihood;
  out.axis_point = options.axis_point;
  out.initial = ParametersFromPlatform(a_priori);
  out.ml = CalibrateBundleAdjustment(measurements, a_priori, options.ml);
  out.identified = out.ml->identified;
  // The joint-clearance test is one of the data, whatever the method: eq. 6's fits, for it alone.
  try {
    for (const PlacementMeasurements& pm : measurements) out.placements.push_back(FitPlacementJoints(pm, options));
    out.clearance = ClearanceOf(out.placements, options);
  } catch (const RunError&) {  // parallel axes: no test
    out.placements.clear();
    out.clearance.clear();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace {
nlohmann::json StepJson(const StepSummary& s) {
  return {{"name", s.name},
          {"parameters", s.parameters},
          {"residuals", s.residuals},
          {"initial_cost", s.initial_cost},
          {"final_cost", s.final_cost},
          {"iterations", s.iterations},
          {"converged", s.converged},
          {"termination", s.termination},
          {"rms_m", s.rms_m},
          {"rank", s.rank},
          {"condition", s.condition},
          {"std_m", s.std_m},
          {"outliers", s.outliers},
          {"notes", s.notes}};
}
}  // namespace

nlohmann::json CalibrationResultJson(const CalibrationSummary& s) {
  using nlohmann::json;
  json params = json::object(), initial = json::object();
  for (int i = 0; i < kNumParameters; ++i) {
    params[ParameterNames()[static_cast<size_t>(i)]] = s.identified[i];
    initial[ParameterNames()[static_cast<size_t>(i)]] = s.initial[i];
  }
  json placements = json::array();
  for (const PlacementReport& p : s.placements) {
    json joints = json::array();
    for (const JointCentreFit& f : p.joints)
      joints.push_back({{"leg", f.leg},
                        {"A_camera", {f.centre.x(), f.centre.y(), f.centre.z()}},
                        {"poses_used", f.poses_used},
                        {"outlier_poses", f.outlier_poses},
                        {"rms_m", f.rms_m},
                        {"expected_rms_m", f.expected_rms_m},
                        {"noise_ratio", f.noise_ratio},
                        {"condition", f.condition},
                        {"verdict", ToString(f.verdict)},
                        {"chi2", f.chi2},
                        {"dof", f.dof}});
    placements.push_back({{"placement", p.placement},
                          {"camera", p.camera},
                          {"poses", p.poses},
                          {"legs", p.legs},
                          {"legs_left_out", p.legs_left_out},
                          {"joint_centres", joints}});
  }
  const json root = {{"format", "sgcal-calibration"},
                     {"version", 1},
                     {"method", ToString(s.method)},
                     {"axis_point", ToString(s.axis_point)},
                     {"parameters", params},
                     {"initial_parameters", initial},
                     {"steps", s.ml ? json{{"ml", StepJson(s.ml->solve)}}
                                    : json{{"base", StepJson(s.base)}, {"offsets", StepJson(s.offsets)}, {"effector", StepJson(s.effector)}}},
                     {"placements", placements}};
  json clearance = json::array();
  for (const JointClearanceTest& t : s.clearance)
    clearance.push_back({{"leg", t.leg}, {"placements", t.placements}, {"chi2", t.chi2}, {"dof", t.dof},
                         {"p_value", t.p_value}, {"clearance", t.clearance}});
  json out = root;
  out["joint_clearance"] = clearance;
  if (s.ml) {
    json stds = json::object();
    for (int i = 0; i < kNumParameters; ++i) stds[ParameterNames()[static_cast<size_t>(i)]] = s.ml->std_m[static_cast<size_t>(i)];
    out["predicted_std_m"] = stds;
    out["plane_rms_m"] = s.ml->plane_rms_m;
    out["length_rms_m"] = s.ml->length_rms_m;
    out["outline_bias_rad"] = s.ml->outline_bias_rad;
    out["radius_correction_m"] = s.ml->radius_correction_m;
    out["whitened_observations"] = s.ml->whitened_observations;
    json left_out = json::array();
    for (const PlacementLeftOut& p : s.ml->placements_left_out)
      left_out.push_back({{"placement", p.placement}, {"camera", p.camera}, {"legs", p.legs}});
    out["placements_left_out"] = left_out;
    out["variance_factor"] = s.ml->variance_factor;
    if (s.ml->uncertainty) out["uncertainty"] = s.ml->uncertainty->Json();
  }
  return out;
}

CalibrationSummary Calibrate(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                             const CalibrationOptions& options, const std::string& source_name) {
  try {
    return Calibrate(measurements, a_priori, options);
  } catch (const InputError& e) {
    throw InputError(source_name + ": " + e.what());  // too little data for the identifiability conditions
  }
}

}  // namespace sgcal
