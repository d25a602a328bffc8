# Benchmarks. Speed is judged here, never by timed assertions in tests.
find_package(benchmark REQUIRED)

add_library(fieldline_bench_support STATIC bench_support.cpp)
target_include_directories(fieldline_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fieldline_bench_support PUBLIC fieldline_truth fieldline_config)
fieldline_warnings(fieldline_bench_support)

add_executable(fieldline_bench_stages bench_stages.cpp)
target_link_libraries(fieldline_bench_stages PRIVATE fieldline_bench_support benchmark::benchmark)
target_compile_definitions(fieldline_bench_stages PRIVATE FIELDLINE_SUITE="${PROJECT_SOURCE_DIR}/bench/standard_suite.yaml")
fieldline_warnings(fieldline_bench_stages)

# Side by side with OpenCV's line detectors, only when OpenCV with contrib (ximgproc) is found.
find_package(OpenCV 4 QUIET COMPONENTS core imgproc ximgproc)
if(OpenCV_FOUND)
  add_executable(fieldline_compare_peers compare_peers.cpp)
  # fieldline_io: the TORSO-21 samples are read from PNG files.
  target_link_libraries(fieldline_compare_peers PRIVATE fieldline_bench_support fieldline_io ${OpenCV_LIBS})
  target_include_directories(fieldline_compare_peers SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(fieldline_compare_peers PRIVATE
    FIELDLINE_SUITE="${PROJECT_SOURCE_DIR}/bench/standard_suite.yaml"
    FIELDLINE_SAMPLES="${PROJECT_SOURCE_DIR}/data/samples")
  fieldline_warnings(fieldline_compare_peers)
  message(STATUS "fieldline: OpenCV ${OpenCV_VERSION} found, building fieldline_compare_peers")
else()
  message(STATUS "fieldline: OpenCV with ximgproc not found, fieldline_compare_peers is not built")
endif()

add_executable(fieldline_bench_render bench_render.cpp)
target_link_libraries(fieldline_bench_render PRIVATE fieldline_bench_support)
target_compile_definitions(fieldline_bench_render PRIVATE
  FIELDLINE_RANDOMISED_SUITE="${PROJECT_SOURCE_DIR}/bench/randomised_suite.yaml")
fieldline_warnings(fieldline_bench_render)

add_executable(fieldline_instruction_count instruction_count.cpp)
target_link_libraries(fieldline_instruction_count PRIVATE fieldline_io)
fieldline_warnings(fieldline_instruction_count)

add_executable(fieldline_bench_localization bench_localization.cpp)
target_link_libraries(fieldline_bench_localization PRIVATE fieldline_localization fieldline_truth benchmark::benchmark)
fieldline_warnings(fieldline_bench_localization)

# Video input: decoding plus detection of a rendered 640x480 H.264 clip on one core.
if(TARGET fieldline_video)
  add_executable(fieldline_bench_video bench_video.cpp)
  target_link_libraries(fieldline_bench_video PRIVATE fieldline_bench_support fieldline_video)
  target_include_directories(fieldline_bench_video PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/video_clips.hpp
  fieldline_warnings(fieldline_bench_video)
endif()
