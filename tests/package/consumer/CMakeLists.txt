# A downstream project that uses only the installed package: find_package(fieldline CONFIG), the
# exported targets and the installed headers (tests/package/check_install.sh builds and runs it).
#   FIELDLINE_CONSUMER_COMPONENTS empty: find_package without COMPONENTS (every installed one)
#   and checks of every library; otherwise only the listed components are asked for and checked.
cmake_minimum_required(VERSION 3.16)
project(fieldline_consumer LANGUAGES CXX)

set(FIELDLINE_CONSUMER_COMPONENTS "" CACHE STRING "fieldline components to ask for (empty: no COMPONENTS)")
if(FIELDLINE_CONSUMER_COMPONENTS)
  find_package(fieldline 0.1 CONFIG REQUIRED COMPONENTS ${FIELDLINE_CONSUMER_COMPONENTS})
  set(components ${FIELDLINE_CONSUMER_COMPONENTS})
else()
  find_package(fieldline 0.1 CONFIG REQUIRED)
  set(components core geometry truth localization io)
endif()

add_executable(consumer main.cpp)
set_target_properties(consumer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
# One check per component in main.cpp, compiled in when the component is linked. A new component
# (e.g. config) is one more name here and one more FIELDLINE_CONSUMER_<NAME> block in main.cpp.
foreach(component IN LISTS components)
  target_link_libraries(consumer PRIVATE fieldline::${component})
  string(TOUPPER ${component} upper)
  target_compile_definitions(consumer PRIVATE FIELDLINE_CONSUMER_${upper})
endforeach()
