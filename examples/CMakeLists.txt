# The README's programs, complete: built and run by the tests (tests/examples/), and included in the
# README verbatim (a test compares them).
add_executable(fieldline_example_on_your_robot on_your_robot.cpp)
target_link_libraries(fieldline_example_on_your_robot PRIVATE fieldline_config fieldline_io fieldline_localization)
fieldline_warnings(fieldline_example_on_your_robot)
add_executable(fieldline_example_camera_buffers camera_buffers.cpp)
target_link_libraries(fieldline_example_camera_buffers PRIVATE fieldline_io)
fieldline_warnings(fieldline_example_camera_buffers)
