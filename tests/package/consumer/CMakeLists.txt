# A downstream project that uses only the installed package: find_package(fieldline CONFIG), the
# exported targets and the installed headers (tests/package/check_install.sh builds and runs it).
#   FIELDLINE_CONSUMER_COMPONENTS empty: find_package without COMPONENTS (every installed one)
#   and checks of every library; otherwise only the listed components are asked for and checked.
cmake_minimum_required(VERSION 3.16)
project(fieldline_consumer LANGUAGES CXX)

set(FIELDLINE_CONSUMER_COMPONENTS "" CACHE STRING "fieldline components to ask for (empty: no COMPONENTS)")
set(FIELDLINE_CONSUMER_OPTIONAL_COMPONENTS "" CACHE STRING "optional components, used when found")
if(FIELDLINE_CONSUMER_COMPONENTS)
  find_package(fieldline 0.1 CONFIG REQUIRED COMPONENTS ${FIELDLINE_CONSUMER_COMPONENTS}
               OPTIONAL_COMPONENTS ${FIELDLINE_CONSUMER_OPTIONAL_COMPONENTS})
  set(components ${FIELDLINE_CONSUMER_COMPONENTS})
  foreach(component IN LISTS FIELDLINE_CONSUMER_OPTIONAL_COMPONENTS)
    if(fieldline_${component}_FOUND)
      list(APPEND components ${component})
    endif()
  endforeach()
else()
  find_package(fieldline 0.1 CONFIG REQUIRED)
  set(components core geometry truth localization io config)
endif()

message(STATUS "fieldline components used: ${components}")
add_executable(consumer main.cpp)
# The repository's data/ (tuned YAML, camera and calibration files) for checks that read files.
set(FIELDLINE_CONSUMER_DATA_DIR "" CACHE PATH "fieldline's data/ folder")
target_compile_definitions(consumer PRIVATE FIELDLINE_CONSUMER_DATA_DIR="${FIELDLINE_CONSUMER_DATA_DIR}")
set_target_properties(consumer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
# One check per component in main.cpp, compiled in when the component is linked. A new component
# (e.g. config) is one more name here and one more FIELDLINE_CONSUMER_<NAME> block in main.cpp.
foreach(component IN LISTS components)
  target_link_libraries(consumer PRIVATE fieldline::${component})
  string(TOUPPER ${component} upper)
  target_compile_definitions(consumer PRIVATE FIELDLINE_CONSUMER_${upper})
endforeach()
