add_library(sgcal_calib calibration_report.cc evaluation.cc measurements.cc outline_plane_covariance.cc joint_centre.cc plate_from_distances.cc encoder_offsets.cc
                        paper_calibration.cc bundle_adjustment.cc consistency.cc solution_check.cc parameter_uncertainty.cc simulation.cc pose_selection.cc)
sgcal_target_defaults(sgcal_calib)
find_package(Ceres REQUIRED)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math: chi^2 quantiles of the joint-clearance test
target_link_libraries(sgcal_calib PUBLIC sgcal_scenes sgcal_io Ceres::ceres nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(sgcal_calib PRIVATE Boost::headers)
