// Where the a priori model says each observed leg's outlines are: forward
// kinematics of the model from the encoder readings gives the pose, the
// nominal camera placement and K give the lines (render/leg_projection.h).
#pragma once

#include <string>
#include <vector>

#include "scenes/kinematics.h"
#include "scenes/camera.h"
#include "vision/leg_detector.h"

namespace sgcal {

struct Prediction {
  std::vector<PredictedLeg> legs;  // observed legs whose section projects in front of the camera
  std::vector<int> not_projected;  // observed legs that do not (behind the camera)
  ForwardKinematicsSummary fk;     // of the model from the readings
};

// Throws RunError when the readings have no forward kinematics solution.
Prediction PredictLegs(const Platform& model, const Camera& camera, const PerLeg<double>& encoder_readings_m);

}  // namespace sgcal
