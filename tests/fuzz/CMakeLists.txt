# Fuzz targets (tests/fuzz/README.md). Each <name>_fuzz.cc defines
# LLVMFuzzerTestOneInput for one reader:
#   scene_yaml    ParseSceneYaml                        (sgcal_scenes)
#   observations  LoadObservations                      (sgcal_io)
#   dataset       ReadDatasetManifest and ReadFrameInfo (sgcal_io)
#   image         ReadGrayImage                         (sgcal_io)
# In every build, <name>_fuzz_replay (the target with replay_main.cc, any
# compiler) replays corpus/<name> and crashes/<name> as the test
# fuzz.replay.<name>. With SGCAL_BUILD_FUZZERS=ON and clang, <name>_fuzzer is
# the libFuzzer program, built with -fsanitize=fuzzer,address,undefined.
option(SGCAL_BUILD_FUZZERS "Build the libFuzzer programs tests/fuzz/*_fuzzer (clang; use with SGCAL_SANITIZE=ON)" OFF)

set(SGCAL_FUZZ_TARGETS scene_yaml observations dataset image)
set(SGCAL_FUZZ_LIBS_scene_yaml sgcal_scenes)
set(SGCAL_FUZZ_LIBS_observations sgcal_io)
set(SGCAL_FUZZ_LIBS_dataset sgcal_io)
# The image target sets an OpenImageIO attribute itself (image_fuzz.cc); like
# io/, through pkg-config (Debian 12's CMake package for it is broken).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SGCAL_FUZZ_OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
set(SGCAL_FUZZ_LIBS_image sgcal_io PkgConfig::SGCAL_FUZZ_OIIO)
# Leaks inside third-party libraries that sgcal cannot fix (README.md); used by
# run_fuzzer.sh and by the replay tests (which LeakSanitizer checks in a
# SGCAL_SANITIZE build).
set(SGCAL_FUZZ_LSAN_SUPP ${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp)

set(SGCAL_FUZZ_ENABLED OFF)
if(SGCAL_BUILD_FUZZERS)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(SGCAL_FUZZ_ENABLED ON)
  else()
    message(WARNING "SGCAL_BUILD_FUZZERS needs clang (CXX=clang++); ${CMAKE_CXX_COMPILER_ID} builds only the replay programs")
  endif()
endif()

if(SGCAL_FUZZ_ENABLED)
  # The libraries under test get libFuzzer's coverage instrumentation (without
  # its main), so that the fuzzer is guided by the readers' code, not only by
  # the few lines of the targets; and the sanitizers when SGCAL_SANITIZE has not
  # already put them on everything.
  set(SGCAL_FUZZ_LIB_FLAGS -fsanitize=fuzzer-no-link)
  if(NOT SGCAL_SANITIZE)
    message(WARNING "SGCAL_BUILD_FUZZERS without SGCAL_SANITIZE: adding ASan+UBSan to sgcal_scenes and sgcal_io only")
    list(APPEND SGCAL_FUZZ_LIB_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  endif()
  foreach(lib sgcal_scenes sgcal_io)
    target_compile_options(${lib} PRIVATE ${SGCAL_FUZZ_LIB_FLAGS})
  endforeach()
endif()

set(SGCAL_REPLAY_FLAGS "")
if(SGCAL_SANITIZE)
  set(SGCAL_REPLAY_FLAGS -timeout=60)  # sanitized builds run each input several times slower
endif()
foreach(name IN LISTS SGCAL_FUZZ_TARGETS)
  add_executable(${name}_fuzz_replay ${name}_fuzz.cc replay_main.cc)
  sgcal_target_defaults(${name}_fuzz_replay)
  target_link_libraries(${name}_fuzz_replay PRIVATE ${SGCAL_FUZZ_LIBS_${name}})
  add_test(NAME fuzz.replay.${name}
           COMMAND ${name}_fuzz_replay ${SGCAL_REPLAY_FLAGS} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name})
  set_tests_properties(fuzz.replay.${name} PROPERTIES TIMEOUT 120 LABELS fuzz
                       ENVIRONMENT "LSAN_OPTIONS=suppressions=${SGCAL_FUZZ_LSAN_SUPP}")

  if(SGCAL_FUZZ_ENABLED)
    add_executable(${name}_fuzzer ${name}_fuzz.cc)
    sgcal_target_defaults(${name}_fuzzer)
    target_compile_options(${name}_fuzzer PRIVATE
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_compile_definitions(${name}_fuzzer PRIVATE SGCAL_LIBFUZZER=1)
    target_link_libraries(${name}_fuzzer PRIVATE ${SGCAL_FUZZ_LIBS_${name}})
  endif()
endforeach()
