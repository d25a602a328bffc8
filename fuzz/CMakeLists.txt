# libFuzzer targets (issue 13), built only with -DFIELDLINE_FUZZ=ON and clang (scripts/fuzz.sh
# configures build-fuzz with clang-14). The whole project is then compiled with
# -fsanitize=fuzzer-no-link,address,undefined plus float-cast-overflow (see the top CMakeLists).
foreach(target fuzz_decode_detect fuzz_image_view fuzz_params_yaml fuzz_camera_field_yaml fuzz_truth_scoring
       fuzz_localization)
  add_executable(${target} ${target}.cpp)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# libpng and TurboJPEG read each decoded file again, as references for the pixels.
target_link_libraries(fuzz_decode_detect PRIVATE fieldline_io PNG::PNG PkgConfig::TURBOJPEG)
target_link_libraries(fuzz_image_view PRIVATE fieldline_core)
target_link_libraries(fuzz_params_yaml PRIVATE fieldline_config)
target_link_libraries(fuzz_camera_field_yaml PRIVATE fieldline_config)
# The readers behind the public loaders, from a parsed document (src/config/yaml_loaders.hpp).
target_include_directories(fuzz_camera_field_yaml PRIVATE ${PROJECT_SOURCE_DIR}/src/config)
target_link_libraries(fuzz_truth_scoring PRIVATE fieldline_config)
target_link_libraries(fuzz_localization PRIVATE fieldline_localization)
