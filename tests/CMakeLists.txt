find_package(GTest REQUIRED)
include(GoogleTest)

# Shared helpers: synthetic images with fixed seeds.
add_library(fieldline_test_support STATIC support/synthetic.cpp)
target_include_directories(fieldline_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fieldline_test_support PUBLIC fieldline_core)

function(fieldline_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fieldline_test_support GTest::gtest GTest::gtest_main)
  fieldline_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# A test this build cannot run, listed as skipped with its reason instead of silently missing.
function(fieldline_skipped_test name reason)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo "skipped: ${reason}")
  set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "skipped: ")
endfunction()

fieldline_test(test_image core/test_image.cpp)
fieldline_test(test_detection_lines core/test_detection_lines.cpp)
fieldline_test(test_transitions core/test_transitions.cpp)
fieldline_test(test_selection_grid core/test_selection_grid.cpp)
fieldline_test(test_collinearity core/test_collinearity.cpp)
fieldline_test(test_paper_detector core/test_paper_detector.cpp)
fieldline_test(test_no_allocation core/test_no_allocation.cpp)
fieldline_test(test_pixel_formats core/test_pixel_formats.cpp)  # every format, both detectors
target_link_libraries(test_pixel_formats PRIVATE fieldline_truth)

# ---- The OpenCV adapter (include/fieldline/opencv.hpp, header-only), where OpenCV's core is found:
# by its CMake package, else by header and library (Debian's libopencv-core-dev ships no CMake
# package; scripts/setup.sh installs it), not in a cross build unless OpenCV's package is found.
find_package(OpenCV QUIET COMPONENTS core)
if(OpenCV_FOUND)
  set(FIELDLINE_OPENCV_CORE opencv_core)
  set(FIELDLINE_OPENCV_INCLUDE ${OpenCV_INCLUDE_DIRS})
elseif(NOT CMAKE_CROSSCOMPILING)  # a cross build could find the host's library this way
  find_path(FIELDLINE_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4)
  find_library(FIELDLINE_OPENCV_CORE opencv_core)
endif()
if(FIELDLINE_OPENCV_INCLUDE AND FIELDLINE_OPENCV_CORE)
  fieldline_test(test_opencv_adapter opencv/test_opencv_adapter.cpp)
  target_link_libraries(test_opencv_adapter PRIVATE fieldline_truth ${FIELDLINE_OPENCV_CORE})
  target_include_directories(test_opencv_adapter SYSTEM PRIVATE ${FIELDLINE_OPENCV_INCLUDE})
else()
  fieldline_skipped_test(opencv.adapter "OpenCV not found (apt-get install libopencv-core-dev)")
endif()
# ---- end of the OpenCV adapter

if(TARGET fieldline_io)
fieldline_test(test_image_file io/test_image_file.cpp)
target_link_libraries(test_image_file PRIVATE fieldline_io PNG::PNG PkgConfig::TURBOJPEG PkgConfig::LIBJPEG)
fieldline_test(test_decode_memory io/test_decode_memory.cpp)
target_link_libraries(test_decode_memory PRIVATE fieldline_io PNG::PNG PkgConfig::TURBOJPEG)
fieldline_test(test_field_view io/test_field_view.cpp)
target_link_libraries(test_field_view PRIVATE fieldline_io fieldline_geometry)
endif()

if(TARGET fieldline_config)
fieldline_test(test_config config/test_config.cpp)
target_link_libraries(test_config PRIVATE fieldline_config)
target_include_directories(test_config PRIVATE ${PROJECT_SOURCE_DIR}/src/config)  # yaml::one_line's cut
target_compile_definitions(test_config PRIVATE FIELDLINE_CONFIG_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/config/data")
fieldline_test(test_params_table config/test_params_table.cpp)
target_link_libraries(test_params_table PRIVATE fieldline_config)
target_compile_definitions(test_params_table PRIVATE FIELDLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The README's programs (examples/): in the README verbatim, built, and run on a rendered frame.
fieldline_test(test_readme_examples examples/test_readme_examples.cpp)
target_compile_definitions(test_readme_examples PRIVATE FIELDLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET fieldline)
  # The README's first quick-start command (after setup.sh), into a scratch folder: the JSON and
  # both robust figures must be written.
  add_test(NAME examples.readme_quick_start
           COMMAND bash -c "out=$(mktemp -d) && trap 'rm -rf $out' EXIT && cd ${PROJECT_SOURCE_DIR} && \
$<TARGET_FILE:fieldline> detect data/samples/torso21_1.png --json $out/torso21_1.json --debug-dir $out && \
test -s $out/torso21_1.json && test -s $out/torso21_1.robust_segments.png && test -s $out/torso21_1.robust_candidates.png")
endif()
if(TARGET fieldline_example_camera_buffers)
  # On the bundled TORSO-21 sample: both detectors find segments (the output names them).
  add_test(NAME examples.camera_buffers COMMAND fieldline_example_camera_buffers ${PROJECT_SOURCE_DIR}/data/samples/torso21_1.png)
  set_tests_properties(examples.camera_buffers PROPERTIES PASS_REGULAR_EXPRESSION "paper: .*robust: \\(.*robust: trigger")
endif()
if(TARGET fieldline_example_on_your_robot AND TARGET fieldline)
  add_test(NAME examples.on_your_robot
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/run_on_your_robot.sh
                   $<TARGET_FILE:fieldline_example_on_your_robot> $<TARGET_FILE:fieldline> ${PROJECT_SOURCE_DIR})
endif()

if(NOT TARGET fieldline_cli_support)
  fieldline_skipped_test(cli.command "the command is not built here (FIELDLINE_BUILD_CLI or FIELDLINE_BUILD_IO is off)")
else()
fieldline_test(test_cli cli/test_cli.cpp)
target_link_libraries(test_cli PRIVATE fieldline_cli_support)
target_compile_definitions(test_cli PRIVATE
  FIELDLINE_EXE="$<TARGET_FILE:fieldline>"
  FIELDLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_dependencies(test_cli fieldline)
endif()

# The installed package in a downstream project (find_package with and without COMPONENTS,
# pkg-config): this tree's install, and a second build of the libraries alone as shared objects.
# Each builds with 2 jobs, so ctest gives it 2 processors.
if(CMAKE_CROSSCOMPILING)
  foreach(name package.find_package_consumer package.shared_libraries)
    fieldline_skipped_test(${name}
      "check_install.sh builds its consumer project with the host compiler, not the cross toolchain")
  endforeach()
else()
add_test(NAME package.find_package_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT 300 PROCESSORS 2)
add_test(NAME package.shared_libraries
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check_install.sh --shared ${PROJECT_SOURCE_DIR})
set_tests_properties(package.shared_libraries PROPERTIES TIMEOUT 600 PROCESSORS 2)
endif()

fieldline_test(test_field_model geometry/test_field_model.cpp)
target_link_libraries(test_field_model PRIVATE fieldline_geometry)
fieldline_test(test_camera geometry/test_camera.cpp)
target_link_libraries(test_camera PRIVATE fieldline_geometry)
if(TARGET fieldline_io)
fieldline_test(test_omni_calibration geometry/test_omni_calibration.cpp)
target_link_libraries(test_omni_calibration PRIVATE fieldline_geometry fieldline_io)
target_compile_definitions(test_omni_calibration PRIVATE FIELDLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()
fieldline_test(test_localization localization/test_distance_map.cpp localization/test_observations.cpp
               localization/test_pose_refinement.cpp localization/test_global_search.cpp
               localization/test_tracker.cpp)
target_link_libraries(test_localization PRIVATE fieldline_localization fieldline_truth Eigen3::Eigen)
fieldline_test(test_localization_no_allocation localization/test_localization_no_allocation.cpp)
target_link_libraries(test_localization_no_allocation PRIVATE fieldline_localization fieldline_truth)
fieldline_test(test_renderer truth/test_renderer.cpp)
target_link_libraries(test_renderer PRIVATE fieldline_truth)
if(TARGET fieldline_config)  # the suite files' loader (not in the arm64 cross build)
  fieldline_test(test_variation truth/test_variation.cpp)
  target_link_libraries(test_variation PRIVATE fieldline_truth fieldline_config)
  target_compile_definitions(test_variation PRIVATE FIELDLINE_BENCH_DIR="${PROJECT_SOURCE_DIR}/bench")
endif()
fieldline_test(test_scoring truth/test_scoring.cpp)
target_link_libraries(test_scoring PRIVATE fieldline_truth)
fieldline_test(test_feature_truth truth/test_feature_truth.cpp)  # the renderer's features and their scoring
target_link_libraries(test_feature_truth PRIVATE fieldline_truth)
fieldline_test(test_trajectory truth/test_trajectory.cpp)
target_link_libraries(test_trajectory PRIVATE fieldline_truth)
fieldline_test(test_localization_scoring truth/test_localization_scoring.cpp)
target_link_libraries(test_localization_scoring PRIVATE fieldline_truth)

# Instruction-count regression (callgrind): stable on a noisy machine, unlike a timed assertion.
if(TARGET fieldline_instruction_count)
  add_test(NAME perf.callgrind_instructions
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/perf/check_instructions.sh
                   $<TARGET_FILE:fieldline_instruction_count> ${PROJECT_SOURCE_DIR}/bench/data/noisy_320x200.png
                   ${PROJECT_SOURCE_DIR}/bench/instruction_baseline.txt)
  set_tests_properties(perf.callgrind_instructions PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_test(NAME perf.callgrind_instructions_robust
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/perf/check_instructions.sh
                   $<TARGET_FILE:fieldline_instruction_count> ${PROJECT_SOURCE_DIR}/bench/data/noisy_320x200_rgb.png
                   ${PROJECT_SOURCE_DIR}/bench/instruction_baseline_robust.txt fieldline_measured_robust_frames --robust)
  set_tests_properties(perf.callgrind_instructions_robust PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
elseif(CMAKE_CROSSCOMPILING)
  foreach(name perf.callgrind_instructions perf.callgrind_instructions_robust)
    fieldline_skipped_test(${name} "the callgrind baselines count x86-64 instructions; arm64 counts are in docs/BENCHMARKS.md (ARM64)")
  endforeach()
endif()

fieldline_test(test_robust robust/test_robust.cpp)
target_link_libraries(test_robust PRIVATE fieldline_truth)
target_include_directories(test_robust PRIVATE ${PROJECT_SOURCE_DIR}/src/robust)  # the stages' oracle tests
fieldline_test(test_field_features robust/test_field_features.cpp)  # stage 8: ellipses and intersections
target_link_libraries(test_field_features PRIVATE fieldline_truth)
target_include_directories(test_field_features PRIVATE ${PROJECT_SOURCE_DIR}/src/robust)
if(TARGET fieldline_io)
find_package(nlohmann_json 3 REQUIRED)  # header-only; also found by the command's block when it is built
fieldline_test(test_torso21 robust/test_torso21.cpp)
target_link_libraries(test_torso21 PRIVATE fieldline_truth fieldline_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_torso21 PRIVATE FIELDLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()

# Segments as text for scripts/compare_arch.sh, which compares an x86-64 and an arm64 build.
add_executable(fieldline_dump_segments arch/dump_segments.cpp)
target_link_libraries(fieldline_dump_segments PRIVATE fieldline_truth fieldline_localization)
if(TARGET fieldline_io)
  target_link_libraries(fieldline_dump_segments PRIVATE fieldline_io)
  target_compile_definitions(fieldline_dump_segments PRIVATE FIELDLINE_DUMP_WITH_IO)
endif()
fieldline_warnings(fieldline_dump_segments)
if(TARGET fieldline_io)
  add_executable(fieldline_frame_workload arch/frame_workload.cpp)  # scripts/count_arm64_instructions.sh
  target_link_libraries(fieldline_frame_workload PRIVATE fieldline_io)
  fieldline_warnings(fieldline_frame_workload)
endif()

# Hardening (issue 13): the command's refusals, exit codes and time bounds on hostile input.
if(TARGET fieldline_cli_support)
  fieldline_test(test_cli_batch cli/test_cli_batch.cpp)
  target_link_libraries(test_cli_batch PRIVATE fieldline_cli_support)
  target_compile_definitions(test_cli_batch PRIVATE FIELDLINE_EXE="$<TARGET_FILE:fieldline>"
                             FIELDLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  add_dependencies(test_cli_batch fieldline)
  fieldline_test(test_cli_streams cli/test_cli_streams.cpp)
  target_link_libraries(test_cli_streams PRIVATE fieldline_cli_support)
  target_compile_definitions(test_cli_streams PRIVATE FIELDLINE_EXE="$<TARGET_FILE:fieldline>"
                             FIELDLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  add_dependencies(test_cli_streams fieldline)
  fieldline_test(test_cli_hardening cli/test_cli_hardening.cpp)
  target_link_libraries(test_cli_hardening PRIVATE fieldline_cli_support)
  target_compile_definitions(test_cli_hardening PRIVATE FIELDLINE_EXE="$<TARGET_FILE:fieldline>"
                             FIELDLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  add_dependencies(test_cli_hardening fieldline)
  if(TARGET fieldline_video)
    fieldline_test(test_cli_video cli/test_cli_video.cpp)
    target_link_libraries(test_cli_video PRIVATE fieldline_cli_support fieldline_video)
    target_compile_definitions(test_cli_video PRIVATE FIELDLINE_EXE="$<TARGET_FILE:fieldline>"
                               FIELDLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
    add_dependencies(test_cli_video fieldline)
  else()
    fieldline_skipped_test(cli.video "built without video support (FFmpeg's libraries not found or FIELDLINE_WITH_VIDEO=OFF)")
  endif()
endif()

# The code follows .clang-format (scripts/check_format.sh; clang-format-14 from scripts/setup.sh).
find_program(FIELDLINE_CLANG_FORMAT NAMES clang-format-14)
if(FIELDLINE_CLANG_FORMAT)
  add_test(NAME format.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
  set_tests_properties(format.clang_format PROPERTIES ENVIRONMENT "CLANG_FORMAT=${FIELDLINE_CLANG_FORMAT}")
else()
  fieldline_skipped_test(format.clang_format "clang-format-14 not found")
endif()

# fieldline::video: clips the tests encode themselves (libavcodec) from rendered frames.
if(TARGET fieldline_video)
  fieldline_test(test_video_reader video/test_video_reader.cpp)
  target_link_libraries(test_video_reader PRIVATE fieldline_video fieldline_truth)
else()
  fieldline_skipped_test(video.reader "built without video support (FFmpeg's libraries not found or FIELDLINE_WITH_VIDEO=OFF)")
endif()
