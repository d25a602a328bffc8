# A downstream project: finds an installed fieldline and links both targets.
cmake_minimum_required(VERSION 3.16)
project(fieldline_consumer LANGUAGES CXX)
find_package(fieldline 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE fieldline::core fieldline::io)
