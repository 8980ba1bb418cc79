format: sgcal-scene
version: 1
name: deltalab-a-priori
seed: 1
platform:
  name: deltalab
  base_joints_m:
    - [0.19318516525781368, -0.05176380902050415, 0]
    - [0.19531345406804265, 0.0517528294605593, 0.0014368389570221778]
    - [-0.05260335089604651, 0.194024707133356, 0]
    - [-0.1415684819927208, 0.14194851098251396, -0.00137068358811173]
    - [-0.14187334992967346, -0.14151354978367664, 0]
    - [-0.052895318286400234, -0.19149976935096524, 0.0006218805024039288]
  effector_joints_m:
    - [0.08485281374238571, -0.0848528137423857, 0]
    - [0.08466428907890641, 0.08656067737389823, -0.0011282504006417096]
    - [0.03138176277859892, 0.11470386518857136, 0]
    - [-0.11768554208717766, 0.032292529497500166, 0.0003524544631357683]
    - [-0.11653894501045794, -0.03305518570313895, 0]
    - [0.030203225169040275, -0.1142173952105853, -0.00027677749257132636]
  encoder_offsets_m: [0.2695425769689386, 0.2695384113866602, 0.27102828799054834, 0.2682785644026669, 0.27168544779050846, 0.2711518372878084]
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
      - [1, 0, 0, 1.3877787807814457e-17]
      - [0, 1, 0, 1.3877787807814457e-17]
      - [0, 0, 1, 0.3]
      - [0, 0, 0, 1]
cameras:
  - name: cam1
    intrinsics: {width: 1024, height: 768, fx: 1290.3225806451612, fy: 1290.3225806451612, cx: 511.5, cy: 383.5}
    placement:
      T_base_camera:
        - [0, 0.06651901052377396, -0.997785157856609, 0.75]
        - [1, -0, 0, 0]
        - [-0, -0.997785157856609, -0.06651901052377396, 0.2]
        - [0, 0, 0, 1]
    observed_legs: [1, 2, 3, 6]
  - name: cam2
    intrinsics: {width: 1024, height: 768, fx: 1290.3225806451612, fy: 1290.3225806451612, cx: 511.5, cy: 383.5}
    placement:
      T_base_camera:
        - [-0.8660254037844387, -0.033259505261886965, 0.4988925789283043, -0.37499999999999983]
        - [-0.4999999999999998, 0.05760715294819267, -0.8641072942228898, 0.649519052838329]
        - [0, -0.9977851578566089, -0.06651901052377396, 0.2]
        - [0, 0, 0, 1]
    observed_legs: [2, 3, 4, 5]
  - name: cam3
    intrinsics: {width: 1024, height: 768, fx: 1290.3225806451612, fy: 1290.3225806451612, cx: 511.5, cy: 383.5}
    placement:
      T_base_camera:
        - [0.8660254037844384, -0.03325950526188701, 0.49889257892830496, -0.37500000000000033]
        - [-0.5000000000000004, -0.05760715294819265, 0.8641072942228895, -0.6495190528383288]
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
  count: 15
  band_fraction: 0.1
  stroke_margin_m: 0.001
  min_rcond: 0.001
  max_attempts_per_pose: 2000
