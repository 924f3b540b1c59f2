# SPDX-License-Identifier: Apache-2.0
# teleop::config: YAML -> validated typed configs for the core (and later the nodes).
add_library(teleop_config src/config.cpp src/devices.cpp src/key_table.cpp src/schemes.cpp
  src/task_space.cpp src/yaml_reader.cpp)
add_library(teleop::config ALIAS teleop_config)
set_target_properties(teleop_config PROPERTIES EXPORT_NAME config)
target_include_directories(teleop_config PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(teleop_config PUBLIC teleop::core PRIVATE yaml-cpp teleop_warnings)
# `dynamics: {model: rigid_body, mjcf: FILE}` needs MuJoCo; without it such a config is refused
# with a one-line error.
if(TARGET teleop::mujoco)
  target_link_libraries(teleop_config PRIVATE teleop::mujoco)
  target_compile_definitions(teleop_config PRIVATE TELEOP_HAVE_MUJOCO=1)
endif()
install(TARGETS teleop_config EXPORT teleopTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
