add_library(sgcal_vision cylinder_axis.cc leg_detector.cc line_fit.cc prediction.cc subpixel_edges.cc)
sgcal_target_defaults(sgcal_vision)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)
target_link_libraries(sgcal_vision PUBLIC sgcal_render opencv_core PRIVATE opencv_imgproc opencv_calib3d)
