add_library(sgcal_pipeline compare_command.cc run_command.cc calibrate_command.cc calibration_report.cc output_dir.cc simulate_command.cc cli.cc detect.cc detect_command.cc evaluate_detector.cc evaluate_detector_command.cc log.cc render_command.cc scene_command.cc scene_report.cc)
sgcal_target_defaults(sgcal_pipeline)
target_link_libraries(sgcal_pipeline PUBLIC sgcal_calib CLI11::CLI11)
target_compile_definitions(sgcal_pipeline PRIVATE SGCAL_VERSION="${PROJECT_VERSION}" SGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sgcal main.cc)
sgcal_target_defaults(sgcal)
target_link_libraries(sgcal PRIVATE sgcal_pipeline)
