# The Python module `fieldline` (pybind11). Built into ${CMAKE_CURRENT_BINARY_DIR}/fieldline/, a
# package directory the tests import from the build tree (PYTHONPATH=build/python); installed
# into site-packages by `cmake --install build --component python` (see the README's "Python").
#
# Debian 12's Python (/usr/bin/python3, 3.11) and its packages only: pybind11-dev, python3-dev,
# python3-numpy, python3-pytest (scripts/setup.sh).
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(fieldline_python MODULE
  src/module.cpp
  src/image_input.cpp
  src/config_bridge.cpp
  src/detectors.cpp
  src/truth.cpp
  src/localization.cpp
  src/bench.cpp)
set_target_properties(fieldline_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fieldline)
target_include_directories(fieldline_python PRIVATE src)
# The only user of fieldline::config (params YAML, camera files) is src/config_bridge.cpp.
target_link_libraries(fieldline_python PRIVATE fieldline_core fieldline_truth fieldline_localization fieldline_io
                      fieldline_config)
fieldline_warnings(fieldline_python)

# The pure-Python layer, copied next to the extension so that the build tree is an importable package.
set(FIELDLINE_PYTHON_SOURCES fieldline/__init__.py)
foreach(file ${FIELDLINE_PYTHON_SOURCES})
  configure_file(${file} ${CMAKE_CURRENT_BINARY_DIR}/${file} COPYONLY)
endforeach()

set(FIELDLINE_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the fieldline package, relative to the prefix (Debian's /usr/local site-packages)")
install(TARGETS fieldline_python LIBRARY DESTINATION ${FIELDLINE_PYTHON_INSTALL_DIR}/fieldline COMPONENT python
        EXCLUDE_FROM_ALL)
install(FILES ${FIELDLINE_PYTHON_SOURCES} DESTINATION ${FIELDLINE_PYTHON_INSTALL_DIR}/fieldline COMPONENT python
        EXCLUDE_FROM_ALL)

if(FIELDLINE_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};FIELDLINE_EXE=$<TARGET_FILE:fieldline>;FIELDLINE_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 300)
  # The offline install the README gives: into a scratch prefix, then imported from there alone.
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/install-test)
  add_test(NAME python.install
           COMMAND bash -c "rm -rf '${scratch}' && '${CMAKE_COMMAND}' --install '${PROJECT_BINARY_DIR}' --component python --prefix '${scratch}' >/dev/null && cd / && PYTHONPATH='${scratch}/${FIELDLINE_PYTHON_INSTALL_DIR}' '${Python3_EXECUTABLE}' -c 'import fieldline, numpy; assert fieldline.__file__.startswith(\"${scratch}/\"), fieldline.__file__; print(len(fieldline.detect(numpy.zeros((48, 64, 3), numpy.uint8)).segments), \"segments from\", fieldline.__file__)'")
  set_tests_properties(python.install PROPERTIES PASS_REGULAR_EXPRESSION "0 segments from" TIMEOUT 120)
endif()
