add_library(sgcal_render
  contrast_check.cc
  dataset.cc
  distortion.cc
  frame_output.cc
  gl_api.cc
  gl_context.cc
  ground_truth.cc
  renderer.cc
  scene_mesh.cc
  sensor_model.cc
  shaders.cc)
sgcal_target_defaults(sgcal_render)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)
find_package(Threads REQUIRED)
target_link_libraries(sgcal_render PUBLIC sgcal_scenes sgcal_io nlohmann_json::nlohmann_json opencv_core
                      PRIVATE ${CMAKE_DL_LIBS} opencv_core opencv_imgproc opencv_calib3d Threads::Threads)
