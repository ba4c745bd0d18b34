cmake_minimum_required(VERSION 3.16)
project(soilcomp_ros)

# One ament_cmake package: the interfaces in msg/ are generated into the Python package
# soilcomp_ros.msg, and the hand-written Python package is installed beside them (not with
# ament_python_install_package, which clashes with the generated package of the same name on
# Jazzy).
find_package(ament_cmake REQUIRED)
find_package(ament_cmake_python REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

file(GLOB msg_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS msg/*.msg)
rosidl_generate_interfaces(${PROJECT_NAME} ${msg_files} DEPENDENCIES std_msgs builtin_interfaces)

ament_get_python_install_dir(python_install_dir)
install(DIRECTORY soilcomp_ros/ DESTINATION ${python_install_dir}/${PROJECT_NAME}
  PATTERN "__pycache__" EXCLUDE)

# Executables for `ros2 run soilcomp_ros <name>`: one line "<name> <module>" each in
# scripts/executables.txt; each becomes a launcher in lib/soilcomp_ros calling <module>.main().
file(STRINGS scripts/executables.txt executable_lines REGEX "^[a-z]")
# a new line there reconfigures (file(STRINGS) alone does not make CMake watch the file)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS scripts/executables.txt)
foreach(line ${executable_lines})
  string(REGEX REPLACE "^([a-z_-]+) +([a-z_.]+)$" "\\1" exe_name "${line}")
  string(REGEX REPLACE "^([a-z_-]+) +([a-z_.]+)$" "\\2" exe_module "${line}")
  configure_file(scripts/launcher.py.in ${CMAKE_CURRENT_BINARY_DIR}/launchers/${exe_name} @ONLY)
  install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/launchers/${exe_name}
    DESTINATION lib/${PROJECT_NAME})
endforeach()

install(DIRECTORY config launch bags DESTINATION share/${PROJECT_NAME})

if(BUILD_TESTING)
  # `colcon test` runs the suite (pytest arguments: colcon test --pytest-args -m "not slow")
  find_package(ament_cmake_pytest REQUIRED)
  ament_add_pytest_test(soilcomp_ros_suite test TIMEOUT 3600
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
