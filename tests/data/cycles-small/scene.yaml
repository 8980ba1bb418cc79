format: sgcal-scene
version: 1
name: deltalab-cycles-check
seed: 1
platform:
  name: deltalab
  base_joints_m:
    - [0.19318516525781368, -0.05176380902050415, 0]
    - [0.19318516525781368, 0.05176380902050415, 0]
    - [-0.051763809020504176, 0.19318516525781368, 0]
    - [-0.1414213562373095, 0.14142135623730953, 0]
    - [-0.14142135623730953, -0.1414213562373095, 0]
    - [-0.05176380902050413, -0.19318516525781368, 0]
  effector_joints_m:
    - [0.08485281374238571, -0.0848528137423857, 0]
    - [0.08485281374238571, 0.0848528137423857, 0]
    - [0.03105828541230249, 0.1159110991546882, 0]
    - [-0.11591109915468818, 0.03105828541230252, 0]
    - [-0.11591109915468821, -0.03105828541230244, 0]
    - [0.031058285412302534, -0.11591109915468818, 0]
  encoder_offsets_m: [0.27, 0.27, 0.27, 0.27, 0.27, 0.27]
  stroke_m: [0, 0.1]
  leg:
    radius_m: 0.01
    observed_section_m: [0.03, 0.22]
    rod_radius_m: 0.005
    joint_radius_m: 0.012
  plates:
    base_radius_m: 0.26
    base_thickness_m: 0.012
    effector_radius_m: 0.15
    effector_thickness_m: 0.01
  joint_limits_rad: {base: 0.8, effector: 0.8}
  home_pose:
    T:
      - [1, 0, 0, 0]
      - [0, 1, 0, 0]
      - [0, 0, 1, 0.3]
      - [0, 0, 0, 1]
cameras:
  - name: cam1
    intrinsics: {width: 320, height: 240, fx: 403.2258064516129, fy: 403.2258064516129, cx: 159.5, cy: 119.5}
    placement:
      T_base_camera:
        - [0, 0.06651901052377396, -0.997785157856609, 0.75]
        - [1, -0, 0, 0]
        - [-0, -0.997785157856609, -0.06651901052377396, 0.2]
        - [0, 0, 0, 1]
    observed_legs: [1, 2, 3, 6]
  - name: cam2
    intrinsics: {width: 320, height: 240, fx: 403.2258064516129, fy: 403.2258064516129, cx: 159.5, cy: 119.5}
    placement:
      T_base_camera:
        - [-0.8660254037844386, -0.03325950526188697, 0.4988925789283045, -0.375]
        - [-0.49999999999999994, 0.057607152948192665, -0.8641072942228898, 0.649519052838329]
        - [0, -0.997785157856609, -0.06651901052377396, 0.2]
        - [0, 0, 0, 1]
    observed_legs: [2, 3, 4, 5]
  - name: cam3
    intrinsics: {width: 320, height: 240, fx: 403.2258064516129, fy: 403.2258064516129, cx: 159.5, cy: 119.5}
    placement:
      T_base_camera:
        - [0.8660254037844386, -0.03325950526188697, 0.4988925789283045, -0.375]
        - [-0.49999999999999994, -0.057607152948192665, 0.8641072942228898, -0.649519052838329]
        - [0, -0.997785157856609, -0.06651901052377396, 0.2]
        - [0, 0, 0, 1]
    observed_legs: [1, 4, 5, 6]
lights:
  - {type: point, position_m: [0.6, -0.4, 1.2], color_rgb: [1, 0.97, 0.92], intensity: 4}
  - {type: area, position_m: [-0.5, 0.5, 1.5], direction: [0.3, -0.3, -1], size_m: [0.6, 0.6], color_rgb: [0.9, 0.95, 1], intensity: 6}
  - {type: environment, color_rgb: [1, 1, 1], intensity: 1}
materials:
  background: {base_color_rgb: [0.06, 0.06, 0.065], metallic: 0, roughness: 1, texture: none}
  base_plate: {base_color_rgb: [0.12, 0.12, 0.13], metallic: 0, roughness: 0.6, texture: noise}
  effector_plate: {base_color_rgb: [0.1, 0.22, 0.55], metallic: 0, roughness: 0.45, texture: none}
  floor: {base_color_rgb: [0.45, 0.45, 0.43], metallic: 0, roughness: 0.85, texture: checker}
  joints: {base_color_rgb: [0.55, 0.55, 0.58], metallic: 1, roughness: 0.3, texture: none}
  leg_body: {base_color_rgb: [0.8, 0.8, 0.82], metallic: 0.9, roughness: 0.35, texture: brushed}
  leg_rod: {base_color_rgb: [0.95, 0.95, 0.95], metallic: 1, roughness: 0.12, texture: none}
sensor:
  enabled: true
  exposure_photons: 12000
  quantum_efficiency: 0.6
  full_well_e: 10000
  dark_noise_e: 8
  dsnu_e: 1.5
  prnu: 0.005
  gain_dn_per_e: 0.0255
  black_level_dn: 4
  bits: 8
  gamma: 1
  vignetting: 0.15
  defocus_sigma_px: 0.6
  exposures_averaged: 1
  noise: true
poses:
  plan: extreme_leg_lengths
  count: 2
  band_fraction: 0.1
  stroke_margin_m: 0.001
  min_rcond: 0.001
  max_attempts_per_pose: 2000
