#include "vision/prediction.h"

#include "scenes/leg_projection.h"
#include "scenes/errors.h"

namespace sgcal {

Prediction PredictLegs(const Platform& model, const Camera& camera, const PerLeg<double>& q,
                       const std::optional<OutlineClassOptions>& clearance) {
  Prediction p;
  ForwardKinematicsOptions fk;
  fk.check_joint_limits = false;  // the model may be off; the readings are what they are
  Iso3 T;
  p.fk = ForwardKinematics(model, q, model.T_base_effector_home(), fk, &T);
  if (!p.fk.ok()) throw RunError("prediction: the a priori model has no pose for these encoder readings: " + p.fk.BriefReport());
  const LegState legs = InverseKinematics(model, T);
  const Iso3 T_camera_base = camera.T_camera_base();
  std::vector<CameraSolid> solids;
  if (clearance) solids = SolidsInCamera(model, T, T_camera_base);
  for (int leg : camera.observed_legs) {
    const Vec3 A = T_camera_base * model.A_in_base(leg - 1);
    const Vec3 u = T_camera_base.linear() * legs.u_in_base[static_cast<size_t>(leg - 1)];
    const auto img = ProjectLeg(camera.intrinsics, A, u, model.leg().radius_m, model.leg().section_start_m,
                                model.leg().section_end_m);
    if (!img) {
      p.not_projected.push_back(leg);
      continue;
    }
    PredictedLeg predicted{leg, img->lines_px, img->segments_px, {}};
    if (clearance) predicted.clearance = ClassifyOutline(solids, camera.intrinsics, leg, *img, *clearance);
    p.legs.push_back(std::move(predicted));
  }
  return p;
}

}  // namespace sgcal
