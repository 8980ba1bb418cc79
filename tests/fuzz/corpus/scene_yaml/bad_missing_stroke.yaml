# expect: field 'platform.stroke_m': expected a list of 2 numbers, got nothing (the field is missing)
format: sgcal-scene
version: 1
name: explicit-demo
platform:
  base_joints_m: {radius_m: 0.200, angles_deg: [-15, 15, 105, 135, 225, 255]}
  effector_joints_m: {radius_m: 0.120, angles_deg: [-45, 45, 75, 165, 195, 285]}
  encoder_offsets_m: [0.27, 0.27, 0.27, 0.27, 0.27, 0.27]
  leg: {radius_m: 0.010, observed_section_m: [0.030, 0.220]}
  home_pose: {position_m: [0, 0, 0.300], rpy_rad: [0, 0, 0]}
cameras:
  - name: front
    intrinsics: {width: 1024, height: 768, fx: 1290.3, fy: 1290.3}
    placement: {look_at: {eye_m: [0.75, 0.0, 0.20], target_m: [0, 0, 0.15]}}
    observed_legs: [1, 2, 3, 6]
poses:
  plan: explicit
  list:
    - {position_m: [0, 0, 0.31], rpy_deg: [0, 0, 5]}
    - {position_m: [0.01, -0.02, 0.29], rpy_rad: [0.05, -0.03, 0.0]}
    - {T: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.28], [0, 0, 0, 1]]}
    - {encoder_m: [0.06, 0.05, 0.06, 0.05, 0.06, 0.05]}
