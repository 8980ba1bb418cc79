find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per part, linking only that part (and the parts below it):
# tests/<part>/*_test.cc. tests/pipeline holds what needs several parts
# (render then detect, the experiments, import).
function(sgcal_part_tests part)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${part}_tests ${T_SOURCES})
  sgcal_target_defaults(${part}_tests)
  target_link_libraries(${part}_tests PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${part}_tests PRIVATE SGCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${part}_tests TEST_PREFIX "${part}." DISCOVERY_TIMEOUT 60)
endfunction()

sgcal_part_tests(scenes LIBS sgcal_scenes SOURCES
  scenes/camera_test.cc scenes/geometry_test.cc scenes/identification_test.cc scenes/kinematics_test.cc
  scenes/leg_projection_test.cc scenes/outline_visibility_test.cc scenes/parallel_test.cc scenes/perturbation_test.cc scenes/joint_clearance_test.cc scenes/pose_plan_test.cc
  scenes/random_test.cc scenes/scene_yaml_test.cc scenes/dataset_spec_test.cc)
sgcal_part_tests(io LIBS sgcal_io SOURCES io/dataset_file_test.cc io/image_io_test.cc io/observations_test.cc io/output_dir_test.cc)
sgcal_part_tests(vision LIBS sgcal_vision SOURCES
  vision/cylinder_axis_test.cc vision/edge_region_test.cc vision/leg_detector_test.cc vision/line_fit_test.cc
  vision/step_fit_test.cc
  vision/subpixel_edges_test.cc)
sgcal_part_tests(calib LIBS sgcal_calib SOURCES calib/evaluation_test.cc calib/paper_calibration_test.cc
                 calib/bundle_adjustment_test.cc calib/pose_selection_test.cc
                 calib/consistency_test.cc calib/solution_check_test.cc)
set(PIPELINE_TEST_SOURCES pipeline/baseline_test.cc pipeline/cli_options_test.cc)
if(SGCAL_BUILD_RENDER)
  sgcal_part_tests(render LIBS sgcal_render SOURCES
    render/contrast_check_test.cc render/distortion_test.cc render/edge_band_test.cc render/reflections_test.cc render/render_shortcuts_test.cc render/render_dataset_test.cc render/render_geometry_test.cc render/sensor_model_test.cc)
  list(APPEND PIPELINE_TEST_SOURCES pipeline/background_detection_test.cc pipeline/detect_test.cc pipeline/evaluate_detector_test.cc
       pipeline/import_test.cc pipeline/leg_detector_test.cc pipeline/run_experiment_test.cc)
endif()
sgcal_part_tests(pipeline LIBS sgcal_pipeline SOURCES ${PIPELINE_TEST_SOURCES})

# Fuzz targets: their corpora replay in every build; libFuzzer builds with clang (tests/fuzz/README.md).
add_subdirectory(fuzz)

# The layer rule on #include lines (cmake/SgcalLayers.cmake checks the links).
add_test(NAME layers.includes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh ${PROJECT_SOURCE_DIR})

# Command-line behaviour: exit codes and messages (tests/cli_test.sh).
set(SGCAL_BIN $<TARGET_FILE:sgcal>)
# A value that CLI11's range admits and the detector refuses (DetectorOptions::Validate): `sgcal detect` and
# `sgcal run` exit 2 with a message naming the flag, then the field (pipeline/cli_options.h, kDetectorFlags),
# and write nothing.
function(sgcal_refused_detector_value name flag value message)
  add_test(NAME cli.detect_${name}_bad COMMAND /bin/sh -c "rm -rf \"$4\" && \"$0\" 2 \"$1\" -- \"$2\" detect ${flag} ${value} --dataset \"$3\" --out \"$4\" && test ! -e \"$4\""
           ${CLI_TEST} "${flag}: detector: ${message}" ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat
           ${CMAKE_CURRENT_BINARY_DIR}/cli_${name}_bad.json)
  set_tests_properties(cli.detect_${name}_bad PROPERTIES DEPENDS cli.render_flat)
  add_test(NAME cli.run_${name}_bad COMMAND /bin/sh -c "rm -rf \"$3\" && \"$0\" 2 \"$1\" -- \"$2\" run ${flag} ${value} --out \"$3\" && test ! -e \"$3\""
           ${CLI_TEST} "${flag}: run: detector: ${message}" ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/run_${name}_bad)
endfunction()
set(CLI_TEST ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)
add_test(NAME cli.scene_show_default COMMAND ${CLI_TEST} 0 "Pose plan: extreme_leg_lengths, 15 poses" -- ${SGCAL_BIN} scene show)
add_test(NAME cli.scene_show_yaml_roundtrip COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_yaml_roundtrip.sh ${SGCAL_BIN})
add_test(NAME cli.scene_validate_example COMMAND ${CLI_TEST} 0 "ok" -- ${SGCAL_BIN} scene validate ${PROJECT_SOURCE_DIR}/examples/deltalab.yaml ${PROJECT_SOURCE_DIR}/examples/explicit-poses.yaml)
add_test(NAME cli.help COMMAND ${CLI_TEST} 0 "Exit codes" -- ${SGCAL_BIN} --help)
add_test(NAME cli.scene_show_help COMMAND ${CLI_TEST} 0 "built-in default scene" -- ${SGCAL_BIN} scene show --help)
add_test(NAME cli.no_subcommand COMMAND ${CLI_TEST} 2 "subcommand" -- ${SGCAL_BIN})
add_test(NAME cli.unknown_option COMMAND ${CLI_TEST} 2 "--frobnicate" -- ${SGCAL_BIN} scene show --frobnicate)
add_test(NAME cli.validate_missing_file COMMAND ${CLI_TEST} 2 "no-such-file.yaml: cannot open" -- ${SGCAL_BIN} scene validate no-such-file.yaml)
add_test(NAME cli.validate_directory COMMAND ${CLI_TEST} 2 "not a regular file" -- ${SGCAL_BIN} scene validate ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME cli.detect_missing_dataset COMMAND ${CLI_TEST} 2 "manifest.json: cannot open" -- ${SGCAL_BIN} detect --dataset ${CMAKE_CURRENT_BINARY_DIR}/no-such-dataset --out ${CMAKE_CURRENT_BINARY_DIR}/obs.json)
file(GLOB BAD_SCENES ${CMAKE_CURRENT_SOURCE_DIR}/data/bad/*.yaml)
foreach(bad ${BAD_SCENES})
  get_filename_component(name ${bad} NAME_WE)
  # The first line of each bad scene says, after "# expect: ", what the message must contain.
  file(STRINGS ${bad} first LIMIT_COUNT 1)
  string(REGEX REPLACE "^# expect: " "" expect "${first}")
  add_test(NAME cli.bad_scene.${name} COMMAND ${CLI_TEST} 2 "${expect}" -- ${SGCAL_BIN} scene validate ${bad})
endforeach()

# Calibration: bad observation files give exit 2 and name the file and field.
foreach(case
    "empty_frames|field 'frames': expected at least one frame"
    "truncated|not valid JSON"
    "wrong_format|field 'format': expected \"sgcal-observations\""
    "unknown_leg|field 'frames[0].legs[0].index': expected a leg 1..6, got 7"
    "wrong_camera|field 'frames[0].camera': expected 'cam1'"
    "infinite_value|not valid JSON"
    "not_unit|expected a unit vector"
    "missing_encoders|field 'frames[0].encoder_readings'"
    "too_few|expected at least 12 distance equations")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 expect)
  add_test(NAME cli.bad_observations.${name} COMMAND ${CLI_TEST} 2 "${expect}" --
           ${SGCAL_BIN} calibrate --observations ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_observations/${name}.json
           --out ${CMAKE_CURRENT_BINARY_DIR}/bad_calibration.json)
endforeach()
add_test(NAME cli.bad_observations.ml_too_few COMMAND ${CLI_TEST} 2 "at least 3 are needed" --
         ${SGCAL_BIN} calibrate --method ml --observations ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_observations/too_few.json
         --out ${CMAKE_CURRENT_BINARY_DIR}/bad_calibration.json)
add_test(NAME cli.calibrate_missing_file COMMAND ${CLI_TEST} 2 "no-such.json: cannot open" --
         ${SGCAL_BIN} calibrate --observations no-such.json --out ${CMAKE_CURRENT_BINARY_DIR}/bad_calibration.json)
add_test(NAME cli.simulate_bad_readings COMMAND ${CLI_TEST} 2 "--readings: expected deg or rad, got 'grad'" --
         ${SGCAL_BIN} simulate --readings grad --out ${CMAKE_CURRENT_BINARY_DIR}/sim_bad)

add_test(NAME cli.plan_poses_bad_count COMMAND ${CLI_TEST} 2 "plan-poses: count: expected 1..20 (the candidates), got 50" --
         ${SGCAL_BIN} plan-poses --count 50 --candidates 20 --out ${CMAKE_CURRENT_BINARY_DIR}/plan_bad.yaml)
# Planned poses: a scene with the explicit plan, deterministic, usable by simulate (tests/plan_poses_roundtrip.sh).
add_test(NAME cli.plan_poses_roundtrip COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plan_poses_roundtrip.sh ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/plan_roundtrip)
# The paper's simulation, saved observations re-identified by `sgcal calibrate` (tests/simulate_roundtrip.sh).
add_test(NAME cli.simulate_roundtrip COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/simulate_roundtrip.sh ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/sim_roundtrip)

add_test(NAME cli.compare_bad_result COMMAND ${CLI_TEST} 2 "field 'format': expected \"sgcal-calibration\"" --
         ${SGCAL_BIN} compare --result ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_observations/wrong_format.json
         --truth ${PROJECT_SOURCE_DIR}/examples/deltalab.yaml)

# Commands that render (not built with SGCAL_BUILD_RENDER=OFF).
if(SGCAL_BUILD_RENDER)
  add_test(NAME cli.render_flat COMMAND ${CLI_TEST} 0 "45 frames" -- ${SGCAL_BIN} -q render --shading flat --samples 1 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat)
  add_test(NAME cli.render_bad_backend COMMAND ${CLI_TEST} 2 "--backend" -- ${SGCAL_BIN} render --backend vulkan --out ${CMAKE_CURRENT_BINARY_DIR}/cli_render_bad)
  add_test(NAME cli.render_out_not_a_folder COMMAND ${CLI_TEST} 2 "exists and is not a folder" -- ${SGCAL_BIN} render --shading flat --out ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh)
  add_test(NAME cli.render_out_not_writable COMMAND ${CLI_TEST} 2 "cannot write in /proc" -- ${SGCAL_BIN} render --shading flat --out /proc/sgcal-render-test)
  add_test(NAME cli.render_edge_samples_need_one_pass COMMAND ${CLI_TEST} 2 "edge_samples: expected samples_per_pixel = 1" -- ${SGCAL_BIN} render --samples 4 --edge-samples 2 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_render_bad)
  add_test(NAME cli.render_bad_scene COMMAND ${CLI_TEST} 2 "expected [q_min, q_max] with q_min < q_max" -- ${SGCAL_BIN} render --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/bad/stroke_reversed.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_render_bad)
  add_test(NAME cli.detect_flat COMMAND ${CLI_TEST} 0 "180/180 legs measured" -- ${SGCAL_BIN} -q detect --dataset ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat --out ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat_obs.json)
  set_tests_properties(cli.detect_flat PROPERTIES DEPENDS cli.render_flat)
  add_test(NAME cli.evaluate_detector_bad_noise COMMAND ${CLI_TEST} 2 "--noise: expected a comma-separated list" -- ${SGCAL_BIN} evaluate-detector --noise 1,x --out ${CMAKE_CURRENT_BINARY_DIR}/ev_bad)
  # --reflections reaches the renderer and is recorded (a few images: the figures are docs/commands/evaluate-detector.md's).
  add_test(NAME cli.evaluate_detector_reflections COMMAND /bin/sh -c "\"$0\" -q evaluate-detector --reflections --noise 1 --shots 2 --samples 1 --detectors model --out \"$1\" >/dev/null && grep -q '\"reflections\": true' \"$1/detector_evaluation.json\""
           ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/ev_reflections)
  # --inside-reach-px reaches the detectors and is recorded; a value the detector refuses fails before any output.
  add_test(NAME cli.evaluate_detector_inside_reach COMMAND /bin/sh -c "\"$0\" -q evaluate-detector --inside-reach-px 3 --noise 1 --shots 2 --samples 1 --detectors model --out \"$1\" >/dev/null && grep -q '\"inside_reach_px\": 3.0' \"$1/detector_evaluation.json\""
           ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/ev_inside_reach)
  add_test(NAME cli.evaluate_detector_bad_inside_reach COMMAND /bin/sh -c "rm -rf \"$1\"; \"$0\" evaluate-detector --inside-reach-px 0.5 --out \"$1\" 2>\"$1.err\"; rc=$?; test $rc -eq 2 && grep -q -- '--inside-reach-px: evaluate-detector: detector: step.inside_half_width_px: expected 0 or in \\[1, 4\\]' \"$1.err\" && test ! -e \"$1\""
           ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/ev_bad_inside_reach)
  add_test(NAME cli.evaluate_detector_bad_detector COMMAND ${CLI_TEST} 2 "expected baseline, devernay or model" -- ${SGCAL_BIN} evaluate-detector --detectors canny --out ${CMAKE_CURRENT_BINARY_DIR}/ev_bad)
  add_test(NAME cli.run_bad_baseline COMMAND ${CLI_TEST} 2 "field 'format': expected \"sgcal-report\"" --
           ${SGCAL_BIN} run --expect ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_observations/wrong_format.json
           --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)
  add_test(NAME cli.run_bad_methods COMMAND ${CLI_TEST} 2 "expected paper and/or ml" --
           ${SGCAL_BIN} run --methods paper,best --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)
  add_test(NAME cli.run_edge_samples_need_one_pass COMMAND ${CLI_TEST} 2 "--edge-samples: expected 0 with --samples 12" --
           ${SGCAL_BIN} run --samples 12 --edge-samples 4 --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad)
  # The whole pipeline on a small scene against its committed baseline (sgcal run --expect).
  add_test(NAME cli.run_small_expect COMMAND ${CLI_TEST} 0 "every figure within tolerance of the baseline" --
           ${SGCAL_BIN} -q run --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/small-run.yaml --shots 1 --samples 8
           --expect ${CMAKE_CURRENT_SOURCE_DIR}/data/small-run-baseline.json
           --out ${CMAKE_CURRENT_BINARY_DIR}/run_small)
  # Each method's verdict from its own consistency with the data (no truth), checked against the truth's dX.
  add_test(NAME cli.run_small_self_check COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_self_check.py
           ${CMAKE_CURRENT_BINARY_DIR}/run_small/report.json)
  set_tests_properties(cli.run_small_self_check PROPERTIES DEPENDS cli.run_small_expect)
  # One method failing (the paper's eq. 8 with three legs per camera) does not fail the run: ml's result is reported.
  add_test(NAME cli.run_one_method_fails COMMAND ${CLI_TEST} 0 "paper  FAILED: " --
           ${SGCAL_BIN} -q run --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/small-run-three-legs.yaml --shots 1 --samples 4
           --out ${CMAKE_CURRENT_BINARY_DIR}/run_three_legs)
  # Detection scored against the truth (recall, offset RMS, signed bias), on the flat render.
  add_test(NAME cli.detect_truth_report COMMAND /bin/sh -c "\"$0\" -q detect --dataset \"$1\" --out \"$2\" --truth-report \"$3\" >/dev/null && /usr/bin/python3 \"$4\" \"$3\""
           ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat ${CMAKE_CURRENT_BINARY_DIR}/cli_truth_report_obs.json
           ${CMAKE_CURRENT_BINARY_DIR}/cli_truth_report.json ${CMAKE_CURRENT_SOURCE_DIR}/detect_truth_report_check.py)
  set_tests_properties(cli.detect_truth_report PROPERTIES DEPENDS cli.render_flat)
  # The first fit alone (no other lines of the bands, no second try) on clean images: every leg is found at the
  # first try, so the observations are byte-identical to the default detector's and the flat-render bounds hold
  # (docs/vision.md).
  add_test(NAME cli.detect_first_fit_only COMMAND /bin/sh -c "\"$0\" -q detect --no-width-rescue --edge-candidates 1 --dataset \"$1\" --out \"$2\" --truth-report \"$3\" >/dev/null && /usr/bin/python3 \"$4\" \"$3\" && cmp \"$2\" \"$5\""
           ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat ${CMAKE_CURRENT_BINARY_DIR}/cli_first_fit_only_obs.json
           ${CMAKE_CURRENT_BINARY_DIR}/cli_first_fit_only_truth.json ${CMAKE_CURRENT_SOURCE_DIR}/detect_truth_report_check.py
           ${CMAKE_CURRENT_BINARY_DIR}/cli_truth_report_obs.json)
  set_tests_properties(cli.detect_first_fit_only PROPERTIES DEPENDS cli.detect_truth_report)
  # --profile-consistency (profiles whose own edge is off the others' left out): the flat-render bounds still hold.
  add_test(NAME cli.detect_profile_consistency COMMAND /bin/sh -c "\"$0\" -q detect --profile-consistency 2.5 --dataset \"$1\" --out \"$2\" --truth-report \"$3\" >/dev/null && /usr/bin/python3 \"$4\" \"$3\""
           ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat ${CMAKE_CURRENT_BINARY_DIR}/cli_consistency_obs.json
           ${CMAKE_CURRENT_BINARY_DIR}/cli_consistency_truth.json ${CMAKE_CURRENT_SOURCE_DIR}/detect_truth_report_check.py)
  set_tests_properties(cli.detect_profile_consistency PROPERTIES DEPENDS cli.render_flat)
  add_test(NAME cli.detect_truth_report_is_input COMMAND ${CLI_TEST} 2 "is the input" -- ${SGCAL_BIN} detect
           --dataset ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat --out ${CMAKE_CURRENT_BINARY_DIR}/cli_tr_same.json
           --truth-report ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat/manifest.json)
  set_tests_properties(cli.detect_truth_report_is_input PROPERTIES DEPENDS cli.render_flat)
  # sgcal's shading against committed Cycles frames (tests/data/cycles-small): --reflections is closer.
  add_test(NAME render.profiles_vs_cycles COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/profiles_vs_cycles_test.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_BINARY_DIR}/profiles_vs_cycles)
  # The step fit's reach into the leg on the committed Cycles frames: --inside-reach-px 2 and 3 are closer to the truth.
  add_test(NAME cli.detect_inside_reach_cycles COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/detect_inside_reach_test.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_BINARY_DIR}/detect_inside_reach)
  sgcal_refused_detector_value(inside_reach --inside-reach-px 0.5 "step.inside_half_width_px: expected 0 or in [1, 4]")
  # The width check's retry from paired edge points on the committed Cycles frames: more legs, as accurate.
  add_test(NAME cli.detect_pair_width_cycles COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/detect_pair_width_test.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_BINARY_DIR}/detect_pair_width)
  sgcal_refused_detector_value(pair_width --pair-width-px 0.01 "pair_width_px: expected 0 or in [0.05, 2], got 0.01")
  # The reported outline sigma on the committed Cycles frames, with and without the reach error: within 1.5x.
  add_test(NAME cli.detect_reach_error_cycles COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/detect_reach_error_test.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_BINARY_DIR}/detect_reach_error)
  add_test(NAME cli.detect_reach_error_bad COMMAND ${CLI_TEST} 2 "--reach-error-scale" -- ${SGCAL_BIN} detect
           --reach-error-scale -1 --dataset ${PROJECT_SOURCE_DIR}/tests/data/cycles-small
           --out ${CMAKE_CURRENT_BINARY_DIR}/cli_reach_error_bad.json)
  # The second renderer (scripts/blender): skipped where Blender is not installed (it is optional).
  add_test(NAME blender.cycles_geometry COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender_geometry_test.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat ${CMAKE_CURRENT_BINARY_DIR}/blender_geometry)
  set_tests_properties(blender.cycles_geometry PROPERTIES DEPENDS cli.render_flat SKIP_RETURN_CODE 77 TIMEOUT 900)
  add_test(NAME cli.detect_model_free COMMAND ${CLI_TEST} 0 "45 frames" -- ${SGCAL_BIN} -q detect --model-free --dataset ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat --out ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat_model_free.json)
  set_tests_properties(cli.detect_model_free PROPERTIES DEPENDS cli.render_flat)
  # Model-free cylinders against the truth: >= 80 % of the legs in view (measured 88 %), all oriented, median < 0.05 px.
  add_test(NAME cli.detect_model_free_accuracy COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/model_free_check.py
           ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat ${CMAKE_CURRENT_BINARY_DIR}/cli_render_flat_model_free.json 0.8)
  set_tests_properties(cli.detect_model_free_accuracy PROPERTIES DEPENDS cli.detect_model_free)
  # Fail fast, fail useful: no light and an a priori model without FK at a planned pose refused before
  # rendering; a run that fails after rendering keeps what it made (dataset/, failure.txt with the log).
  add_test(NAME cli.run_fail_fast COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fail_fast.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_SOURCE_DIR}/data/small-run.yaml ${CMAKE_CURRENT_BINARY_DIR}/run_fail_fast)
  add_test(NAME cli.run_determinism COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_determinism.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_SOURCE_DIR}/data/small-run.yaml ${CMAKE_CURRENT_BINARY_DIR}/run_determinism)
endif()

# kill -9 at seeded moments during render, detect, simulate and run, then the same command again: the same bytes
# as an uninterrupted run and nothing stray (about 2 min; not under the sanitizers, where it would take 10).
if(SGCAL_BUILD_RENDER AND NOT SGCAL_SANITIZE)
  add_test(NAME cli.kill_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_SOURCE_DIR}/data/small-run.yaml ${CMAKE_CURRENT_BINARY_DIR}/kill_resume 7)
endif()

# The catalogue of bad inputs (tests/bad_inputs/catalogue.tsv, 219 cases): exit code, message, inputs unchanged,
# nothing written outside each case's folder (about 2.5 min; not under the sanitizers).
if(SGCAL_BUILD_RENDER AND NOT SGCAL_SANITIZE)
  add_test(NAME cli.bad_input_catalogue COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/run_catalogue.py
           ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/bad_input_catalogue)
endif()

# The check itself fails on a tree that breaks the rule (vision/ including render/).
add_test(NAME layers.includes_catches_a_violation COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh ${CMAKE_CURRENT_SOURCE_DIR}/data/layers_bad)
set_tests_properties(layers.includes_catches_a_violation PROPERTIES WILL_FAIL TRUE)

# `sgcal dataset`: workers, shards and merge give one run's bytes, kill -9 then resume, verify, bad input
# (about 1 min; not under the sanitizers).
if(SGCAL_BUILD_RENDER AND NOT SGCAL_SANITIZE)
  add_test(NAME cli.dataset_roundtrip COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dataset_roundtrip.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_BINARY_DIR}/dataset_roundtrip 5)
  # The annotations against the images, by an independent reader: RLE, outlines on mask boundaries, keypoints.
  add_test(NAME cli.dataset_annotations COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dataset_annotations_test.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_BINARY_DIR}/dataset_annotations)
  # python/sgcal_data and its torch Dataset through a DataLoader with 2 workers, against the truth files.
  add_test(NAME cli.dataset_python COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dataset_python_test.py
           ${SGCAL_BIN} ${CMAKE_CURRENT_BINARY_DIR}/dataset_python)
  # The SLURM path for real: munged, slurmctld and slurmd on this machine, an array job of 4 shards, the merge job;
  # the merged bytes against one run. Exit 77 (skipped) only where the daemons cannot run, after the same
  # scripts' commands were run directly and compared.
  add_test(NAME cli.dataset_slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dataset_slurm_test.sh ${SGCAL_BIN}
           ${CMAKE_CURRENT_BINARY_DIR}/dataset_slurm)
  set_tests_properties(cli.dataset_slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
endif()
