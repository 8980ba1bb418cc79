// Where the a priori model says each observed leg's outlines are: forward
// kinematics of the model from the encoder readings gives the pose, the
// nominal camera placement and K give the lines (scenes/leg_projection.h),
// and the model's solids at that pose say which parts of them another leg, a
// joint or a plate hides or crowds.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scenes/kinematics.h"
#include "scenes/camera.h"
#include "scenes/outline_visibility.h"
#include "vision/leg_detector.h"

namespace sgcal {

struct Prediction {
  std::vector<PredictedLeg> legs;  // observed legs whose section projects in front of the camera
  std::vector<int> not_projected;  // observed legs that do not (behind the camera)
  ForwardKinematicsSummary fk;     // of the model from the readings
};

// Throws RunError when the readings have no forward kinematics solution.
// With `clearance` each predicted leg also says, along each outline, where
// another part of the model hides or crowds it (scenes/outline_visibility.h);
// with nothing, every outline is taken as clear.
Prediction PredictLegs(const Platform& model, const Camera& camera, const PerLeg<double>& encoder_readings_m,
                       const std::optional<OutlineClassOptions>& clearance = std::nullopt);

}  // namespace sgcal
