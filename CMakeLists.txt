cmake_minimum_required(VERSION 3.16)
project(fieldline VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time soccer field line detection and self-localization")

# Settings that only make sense when fieldline is the top-level project (not when
# it is consumed with add_subdirectory): tests, warnings as errors, the CLI.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(FIELDLINE_TOP_LEVEL ON)
else()
  set(FIELDLINE_TOP_LEVEL OFF)
endif()

option(FIELDLINE_BUILD_TESTS "Build the GoogleTest suite" ${FIELDLINE_TOP_LEVEL})
option(FIELDLINE_BUILD_TOOLS "Build the fieldline command-line tool" ${FIELDLINE_TOP_LEVEL})
option(FIELDLINE_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ${FIELDLINE_TOP_LEVEL})
option(FIELDLINE_WERROR "Treat warnings as errors" ${FIELDLINE_TOP_LEVEL})
# Off for builds where libpng/TurboJPEG (io) or yaml-cpp (the command) are missing, e.g. arm64
# cross builds (scripts/test_arm64.sh): the standard-library-only libraries and their tests remain.
option(FIELDLINE_BUILD_IO "Build fieldline::io (needs libpng and TurboJPEG)" ON)
# fieldline::video (video files through FFmpeg's libavformat, libavcodec, libswscale, libavutil):
# AUTO builds it when pkg-config finds them, ON requires them, OFF leaves it out (the command then
# says "built without video support" for a video input).
set(FIELDLINE_WITH_VIDEO AUTO CACHE STRING "Build fieldline::video (FFmpeg's libraries): AUTO, ON or OFF")
set_property(CACHE FIELDLINE_WITH_VIDEO PROPERTY STRINGS AUTO ON OFF)
option(FIELDLINE_BUILD_CLI "Build the command's code when tools or tests are on (needs CLI11, nlohmann_json, yaml-cpp)" ON)
# The Python module (python/, pybind11): native top-level builds only. A cross build cannot load it
# into the host's Python, nor can a sanitizer build (Python itself is not instrumented).
if(FIELDLINE_TOP_LEVEL AND NOT CMAKE_CROSSCOMPILING AND NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  set(FIELDLINE_PYTHON_DEFAULT ON)
else()
  set(FIELDLINE_PYTHON_DEFAULT OFF)
endif()
option(FIELDLINE_BUILD_PYTHON "Build the Python module (needs pybind11-dev, python3-dev, python3-numpy)" ${FIELDLINE_PYTHON_DEFAULT})
option(FIELDLINE_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; see scripts/fuzz.sh)" OFF)
if(FIELDLINE_FUZZ)
  # Everything instrumented for libFuzzer's coverage and checked by ASan and UBSan, including the
  # float-to-int overflow check that -fsanitize=undefined leaves out. Line tables are all the
  # reports' stacks need (and compile much faster than full debug information).
  # UBSan skips Eigen's own headers (fuzz/ubsan_ignorelist.txt says why); ASan still covers them.
  add_compile_options(-gline-tables-only -fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow
                      -fno-sanitize-recover=undefined,float-cast-overflow
                      -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/ubsan_ignorelist.txt)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

function(fieldline_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(FIELDLINE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/fieldline/version.hpp @ONLY)

# ---- fieldline::core: the detector. Standard library only. -------------------------
add_library(fieldline_core
  src/core/image.cpp
  src/core/detection_lines.cpp
  src/core/transitions.cpp
  src/core/selection_grid.cpp
  src/core/collinearity.cpp
  src/core/paper_detector.cpp
  src/core/debug_figures.cpp
  src/robust/scan_lines.cpp
  src/robust/field_boundary.cpp
  src/robust/smoothing.cpp
  src/robust/stripes.cpp
  src/robust/line_grouping.cpp
  src/robust/field_features.cpp
  src/robust/robust_detector.cpp)
add_library(fieldline::core ALIAS fieldline_core)
set_target_properties(fieldline_core PROPERTIES EXPORT_NAME core OUTPUT_NAME fieldline_core
                                                POSITION_INDEPENDENT_CODE ON)
target_compile_features(fieldline_core PUBLIC cxx_std_17)
target_include_directories(fieldline_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
fieldline_warnings(fieldline_core)

# ---- fieldline::geometry: field and camera models. Standard library only. ----------------
add_library(fieldline_geometry
  src/geometry/field_model.cpp
  src/geometry/camera.cpp
  src/geometry/odometry.cpp
  src/geometry/omni_calibration.cpp)
add_library(fieldline::geometry ALIAS fieldline_geometry)
set_target_properties(fieldline_geometry PROPERTIES EXPORT_NAME geometry OUTPUT_NAME fieldline_geometry
                                                    POSITION_INDEPENDENT_CODE ON)
target_link_libraries(fieldline_geometry PUBLIC fieldline_core)
fieldline_warnings(fieldline_geometry)

# ---- fieldline::truth: scene renderer, ground truth and scoring. Standard library only. --
add_library(fieldline_truth
  src/truth/scene.cpp
  src/truth/renderer.cpp
  src/truth/feature_truth.cpp
  src/truth/suite.cpp
  src/truth/variation.cpp
  src/truth/scoring.cpp
  src/truth/feature_scoring.cpp
  src/truth/mask_scoring.cpp
  src/truth/trajectory.cpp
  src/truth/ground_points.cpp
  src/truth/localization_scoring.cpp)
add_library(fieldline::truth ALIAS fieldline_truth)
set_target_properties(fieldline_truth PROPERTIES EXPORT_NAME truth OUTPUT_NAME fieldline_truth
                                                 POSITION_INDEPENDENT_CODE ON)
target_link_libraries(fieldline_truth PUBLIC fieldline_geometry)
fieldline_warnings(fieldline_truth)

# ---- fieldline::localization: the robot's pose from its lines (Eigen, header-only, private). --
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(fieldline_localization
  src/localization/observations.cpp
  src/localization/distance_map.cpp
  src/localization/pose_refinement.cpp
  src/localization/global_search.cpp
  src/localization/tracker.cpp)
add_library(fieldline::localization ALIAS fieldline_localization)
set_target_properties(fieldline_localization PROPERTIES EXPORT_NAME localization OUTPUT_NAME fieldline_localization
                                                        POSITION_INDEPENDENT_CODE ON)
# Eigen stays out of the public headers, so users of the installed package do not need it.
target_link_libraries(fieldline_localization PUBLIC fieldline_geometry PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen>)
fieldline_warnings(fieldline_localization)

# ---- fieldline::io: image files (PNM by hand, PNG via libpng, JPEG via libjpeg-turbo); field views.
if(FIELDLINE_BUILD_IO)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
# libjpeg-turbo's libjpeg API decodes (it reads from a source a buffer at a time), its TurboJPEG
# API encodes.
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
pkg_check_modules(LIBJPEG REQUIRED IMPORTED_TARGET libjpeg)
add_library(fieldline_io
  src/io/byte_source.cpp
  src/io/image_file.cpp
  src/io/pnm.cpp
  src/io/png.cpp
  src/io/jpeg.cpp
  src/io/field_view.cpp)
add_library(fieldline::io ALIAS fieldline_io)
set_target_properties(fieldline_io PROPERTIES EXPORT_NAME io OUTPUT_NAME fieldline_io
                                              POSITION_INDEPENDENT_CODE ON)
target_link_libraries(fieldline_io PUBLIC fieldline_core fieldline_geometry PRIVATE PNG::PNG PkgConfig::TURBOJPEG PkgConfig::LIBJPEG)
fieldline_warnings(fieldline_io)
endif()

# ---- fieldline::video: video files' frames as Images (FFmpeg, private). --------------------
if(NOT FIELDLINE_WITH_VIDEO STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    foreach(module IN ITEMS avformat avcodec swscale avutil)
      string(TOUPPER ${module} prefix)
      pkg_check_modules(${prefix} QUIET IMPORTED_TARGET lib${module})
    endforeach()
  endif()
  if(AVFORMAT_FOUND AND AVCODEC_FOUND AND SWSCALE_FOUND AND AVUTIL_FOUND)
    add_library(fieldline_video src/video/video_reader.cpp)
    add_library(fieldline::video ALIAS fieldline_video)
    set_target_properties(fieldline_video PROPERTIES EXPORT_NAME video OUTPUT_NAME fieldline_video
                                                     POSITION_INDEPENDENT_CODE ON)
    target_link_libraries(fieldline_video PUBLIC fieldline_core
                          PRIVATE PkgConfig::AVFORMAT PkgConfig::AVCODEC PkgConfig::SWSCALE PkgConfig::AVUTIL)
    fieldline_warnings(fieldline_video)
    message(STATUS "fieldline: FFmpeg ${AVFORMAT_VERSION} (libavformat) found, building fieldline::video")
  elseif(FIELDLINE_WITH_VIDEO STREQUAL "ON")
    message(FATAL_ERROR "FIELDLINE_WITH_VIDEO=ON needs libavformat, libavcodec, libswscale and libavutil (pkg-config; "
                        "apt-get install libavformat-dev libavcodec-dev libswscale-dev libavutil-dev)")
  else()
    message(STATUS "fieldline: FFmpeg's libraries not found, building without video support")
  endif()
endif()

# ---- fieldline::config: the files robot code and the command share. -------------------------
# The params YAML of both modes, camera files (fieldline's, OpenCV's calibration YAML, ROS
# camera_info), field and suite files, and the renderer's truth and sequence JSON. yaml-cpp stays
# private; nlohmann_json is in the public headers (its JSON objects are the codecs' values).
if(FIELDLINE_BUILD_CLI)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(yaml-cpp REQUIRED)
  add_library(fieldline_config
    src/config/yaml_reading.cpp
    src/config/json_reading.cpp
    src/config/detector_config.cpp
    src/config/result_json.cpp
    src/config/scene_files.cpp
    src/config/camera_files.cpp
    src/config/truth_json.cpp
    src/config/sequence_files.cpp)
  add_library(fieldline::config ALIAS fieldline_config)
  set_target_properties(fieldline_config PROPERTIES EXPORT_NAME config OUTPUT_NAME fieldline_config
                                                    POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(fieldline_config PUBLIC fieldline_core fieldline_geometry fieldline_truth
                                                nlohmann_json::nlohmann_json
                                         PRIVATE yaml-cpp)
  fieldline_warnings(fieldline_config)
endif()

# ---- The command-line tool. ------------------------------------------------------------
if((FIELDLINE_BUILD_TOOLS OR FIELDLINE_BUILD_TESTS) AND FIELDLINE_BUILD_CLI AND FIELDLINE_BUILD_IO)
  find_package(CLI11 CONFIG REQUIRED)
  find_package(Threads REQUIRED)
  add_library(fieldline_cli_support STATIC
    tools/fieldline/batch.cpp
    tools/fieldline/diagnostic.cpp
    tools/fieldline/table.cpp
    tools/fieldline/render_command.cpp
    tools/fieldline/eval_command.cpp
    tools/fieldline/detect_command.cpp
    tools/fieldline/localize_command.cpp)
  target_include_directories(fieldline_cli_support PUBLIC tools/fieldline)
  # Always static, also with BUILD_SHARED_LIBS; PIC so that a shared object may link it too.
  set_target_properties(fieldline_cli_support PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(fieldline_cli_support PUBLIC fieldline_config fieldline_io fieldline_truth fieldline_localization
                        CLI11::CLI11 Threads::Threads)
  if(TARGET fieldline_video)
    target_link_libraries(fieldline_cli_support PUBLIC fieldline_video)
    target_compile_definitions(fieldline_cli_support PUBLIC FIELDLINE_HAS_VIDEO=1)
  endif()
  fieldline_warnings(fieldline_cli_support)
  add_executable(fieldline tools/fieldline/main.cpp)
  target_link_libraries(fieldline PRIVATE fieldline_cli_support)
  fieldline_warnings(fieldline)
  install(TARGETS fieldline RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# ---- Install and export: find_package(fieldline CONFIG [COMPONENTS ...]), fieldline.pc. ------
# One component per installed library (cmake/FieldlinePackaging.cmake). A component's export set
# is only loaded, and its dependencies only looked up, when it (or a component needing it) is
# requested; no COMPONENTS means every installed component.
include(${PROJECT_SOURCE_DIR}/cmake/FieldlinePackaging.cmake)
fieldline_component(core TARGETS fieldline_core)
fieldline_component(geometry TARGETS fieldline_geometry REQUIRES core)
fieldline_component(truth TARGETS fieldline_truth REQUIRES geometry)
# Eigen is header-only and private (build interface only): no dependency for consumers.
fieldline_component(localization TARGETS fieldline_localization REQUIRES geometry)
if(TARGET fieldline_io)
  # libpng and libjpeg-turbo are private: a consumer needs them only to link the static archives.
  fieldline_component(io TARGETS fieldline_io REQUIRES core geometry
                      FIND_STATIC "find_dependency(PNG)" "fieldline_find_pkg_config(TURBOJPEG libturbojpeg)"
                                  "fieldline_find_pkg_config(LIBJPEG libjpeg)"
                      PKG_CONFIG_PRIVATE libpng libturbojpeg libjpeg)
endif()
if(TARGET fieldline_video)
  # FFmpeg's libraries are private: a consumer needs them only to link the static archive. In
  # fieldline.pc they are plain Libs.private flags, not Requires.private: Debian's FFmpeg .pc files
  # list, for --static, the archives of every codec library (libgme, libopenmpt, ...), which are
  # not installed, so `pkg-config --static --libs fieldline` would fail for every consumer.
  fieldline_component(video TARGETS fieldline_video REQUIRES core
                      FIND_STATIC "fieldline_find_pkg_config(AVFORMAT libavformat)"
                                  "fieldline_find_pkg_config(AVCODEC libavcodec)"
                                  "fieldline_find_pkg_config(SWSCALE libswscale)"
                                  "fieldline_find_pkg_config(AVUTIL libavutil)"
                      LIBS_PRIVATE -lavformat -lavcodec -lswscale -lavutil)
endif()
if(TARGET fieldline_config)
  # nlohmann_json is in the headers; yaml-cpp is private (needed to link the static archive).
  fieldline_component(config TARGETS fieldline_config REQUIRES core geometry truth
                      FIND "find_dependency(nlohmann_json 3)" FIND_STATIC "find_dependency(yaml-cpp)"
                      PKG_CONFIG nlohmann_json PKG_CONFIG_PRIVATE yaml-cpp)
endif()
fieldline_install_package()
install(DIRECTORY include/fieldline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/fieldline/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fieldline)

if(FIELDLINE_BUILD_BENCH AND TARGET fieldline_cli_support)
  add_subdirectory(bench)
endif()

if(FIELDLINE_BUILD_TESTS AND TARGET fieldline_config AND TARGET fieldline_io)
  add_subdirectory(examples)
endif()

if(FIELDLINE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(FIELDLINE_BUILD_PYTHON AND NOT FIELDLINE_FUZZ)
  if(TARGET fieldline_config AND TARGET fieldline_io)
    add_subdirectory(python)
  else()
    message(FATAL_ERROR "FIELDLINE_BUILD_PYTHON needs fieldline::config and fieldline::io (FIELDLINE_BUILD_CLI and FIELDLINE_BUILD_IO on)")
  endif()
endif()

if(FIELDLINE_FUZZ)
  add_subdirectory(fuzz)
endif()
