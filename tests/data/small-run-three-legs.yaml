# small-run.yaml with three legs per camera: 9 distinct joint pairs, fewer than the 12 that
# the paper method needs (eq. 8), while method ml still identifies the 30 parameters.
# A smaller deltalab for the CTest run of the whole pipeline (tests/CMakeLists.txt, cli.run_small_expect):
# 640x480 images with the same field of view, 8 poses with extreme leg lengths.
# The built-in default scene `deltalab`, written out as a scene file.
# `sgcal scene show` and `sgcal scene show examples/deltalab.yaml` describe the
# same scene (a test checks they agree to 1e-12). Units are SI: metres,
# radians; keys name their unit (_m, _rad, _deg, _mm, _um).
format: sgcal-scene
version: 1
name: deltalab-small
seed: 1                      # drives the pose plan (and later, noise)

platform:
  name: deltalab
  # A_j in the base CAD frame (z up): six points on a circle.
  base_joints_m: {radius_m: 0.200, angles_deg: [-15, 15, 105, 135, 225, 255], z_m: 0}
  # B_j in the effector CAD frame.
  effector_joints_m: {radius_m: 0.120, angles_deg: [-45, 45, 75, 165, 195, 285], z_m: 0}
  encoder_offsets_m: [0.27, 0.27, 0.27, 0.27, 0.27, 0.27]   # q0_j: length = q_j + q0_j
  stroke_m: [0.0, 0.100]                                   # [q_min, q_max] of the encoder reading q_j
  leg:
    radius_m: 0.010                 # the observed cylinder (actuator body)
    observed_section_m: [0.030, 0.220]   # along the leg, measured from A_j
    rod_radius_m: 0.005             # drawn only
    joint_radius_m: 0.012           # drawn only
  plates: {base_radius_m: 0.26, base_thickness_m: 0.012, effector_radius_m: 0.15, effector_thickness_m: 0.010}
  joint_limits_rad: {base: 0.8, effector: 0.8}   # angle between leg and plate normal
  home_pose: {position_m: [0, 0, 0.300], rpy_rad: [0, 0, 0]}

# The paper's L = 3 placements around the platform, each measuring four legs.
cameras:
  - name: cam1
    intrinsics: {width: 640, height: 480, focal_length_mm: 6.0, pixel_pitch_um: 7.44}
    placement: {look_at: {eye_m: [0.75, 0.0, 0.20], target_m: [0, 0, 0.15], up: [0, 0, 1]}}
    observed_legs: [1, 2, 3]
  - name: cam2
    intrinsics: {width: 640, height: 480, focal_length_mm: 6.0, pixel_pitch_um: 7.44}
    placement: {look_at: {eye_m: [-0.375, 0.649519052838329, 0.20], target_m: [0, 0, 0.15], up: [0, 0, 1]}}
    observed_legs: [3, 4, 5]
  - name: cam3
    intrinsics: {width: 640, height: 480, focal_length_mm: 6.0, pixel_pitch_um: 7.44}
    placement: {look_at: {eye_m: [-0.375, -0.649519052838329, 0.20], target_m: [0, 0, 0.15], up: [0, 0, 1]}}
    observed_legs: [5, 6, 1]

lights:
  - {type: point, position_m: [0.6, -0.4, 1.2], color_rgb: [1.0, 0.97, 0.92], intensity: 4}
  - {type: area, position_m: [-0.5, 0.5, 1.5], direction: [0.3, -0.3, -1.0], size_m: [0.6, 0.6], color_rgb: [0.9, 0.95, 1.0], intensity: 6}
  - {type: environment, color_rgb: [1, 1, 1], intensity: 1.0}

materials:   # metallic-roughness PBR, linear RGB
  leg_body:       {base_color_rgb: [0.80, 0.80, 0.82], metallic: 0.9, roughness: 0.35, texture: brushed}
  leg_rod:        {base_color_rgb: [0.95, 0.95, 0.95], metallic: 1.0, roughness: 0.12, texture: none}
  joints:         {base_color_rgb: [0.55, 0.55, 0.58], metallic: 1.0, roughness: 0.30, texture: none}
  base_plate:     {base_color_rgb: [0.12, 0.12, 0.13], metallic: 0.0, roughness: 0.60, texture: noise}
  effector_plate: {base_color_rgb: [0.10, 0.22, 0.55], metallic: 0.0, roughness: 0.45, texture: none}
  floor:          {base_color_rgb: [0.45, 0.45, 0.43], metallic: 0.0, roughness: 0.85, texture: checker}
  background:     {base_color_rgb: [0.06, 0.06, 0.065], metallic: 0.0, roughness: 1.0, texture: none}   # black velvet backdrop

# The paper's pose plan (section 4.3.2): 15 poses with extreme leg lengths.
poses:
  plan: extreme_leg_lengths
  count: 8
  band_fraction: 0.1        # each reading within the outer 10 % of the stroke
  stroke_margin_m: 0.001    # ... and at least 1 mm from its ends
  min_rcond: 0.001          # ... away from singularities
