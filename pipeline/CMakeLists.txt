# pipeline/ composes the parts: the experiment layer (run, detector
# evaluation, simulation study, import, the --expect baseline) and the thin
# `sgcal` command line (one *_command.cc per sub-command: parse, call one
# library function, print).
set(SGCAL_EXPERIMENT_SOURCES baseline.cc detection_truth.cc import_dataset.cc log.cc plot.cc simulation_study.cc)
set(SGCAL_COMMAND_SOURCES calibrate_command.cc cli.cc compare_command.cc detect_command.cc import_command.cc
                          plan_poses_command.cc scene_command.cc scene_report.cc simulate_command.cc)
if(SGCAL_BUILD_RENDER)
  list(APPEND SGCAL_EXPERIMENT_SOURCES background_detection.cc detector_evaluation.cc run_experiment.cc training_dataset.cc)
  list(APPEND SGCAL_COMMAND_SOURCES dataset_command.cc evaluate_detector_command.cc render_command.cc run_command.cc)
endif()

add_library(sgcal_experiments ${SGCAL_EXPERIMENT_SOURCES})
sgcal_target_defaults(sgcal_experiments)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
target_link_libraries(sgcal_experiments PUBLIC sgcal_vision sgcal_calib PRIVATE opencv_core)
if(SGCAL_BUILD_RENDER)
  target_link_libraries(sgcal_experiments PUBLIC sgcal_render)
endif()
target_compile_definitions(sgcal_experiments PRIVATE SGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_library(sgcal_pipeline ${SGCAL_COMMAND_SOURCES})
sgcal_target_defaults(sgcal_pipeline)
target_link_libraries(sgcal_pipeline PUBLIC sgcal_experiments CLI11::CLI11)
target_compile_definitions(sgcal_pipeline PRIVATE SGCAL_VERSION="${PROJECT_VERSION}" SGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SGCAL_HAVE_RENDER=$<BOOL:${SGCAL_BUILD_RENDER}>)

add_executable(sgcal main.cc)
sgcal_target_defaults(sgcal)
target_link_libraries(sgcal PRIVATE sgcal_pipeline)
