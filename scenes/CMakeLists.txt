add_library(sgcal_scenes
  camera.cc
  dataset_spec.cc
  default_scene.cc
  errors.cc
  geometry.cc
  identification.cc
  joint_clearance.cc
  kinematics.cc
  leg_projection.cc
  parallel.cc
  perturbation.cc
  outline_visibility.cc
  platform.cc
  platform_solids.cc
  pose_plan.cc
  random.cc
  random_scene.cc
  scene.cc
  sensor.cc
  scene_yaml.cc
  yaml_field.cc)
sgcal_target_defaults(sgcal_scenes)
find_package(Threads REQUIRED)
target_link_libraries(sgcal_scenes PUBLIC Eigen3::Eigen fmt::fmt yaml-cpp PRIVATE Threads::Threads)
