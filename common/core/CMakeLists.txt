# SPDX-License-Identifier: Apache-2.0
# teleop::core: the math. No DDS, YAML, threads, clocks or I/O; depends on Eigen only.
add_library(teleop_core
  src/clock_sync.cpp
  src/dynamics.cpp
  src/impedance.cpp
  src/impedance_controller.cpp
  src/joint_controllers.cpp
  src/joint_observer.cpp
  src/kinematics.cpp
  src/link_model.cpp
  src/low_pass_filter.cpp
  src/passivity.cpp
  src/wave.cpp
  src/task_mapping.cpp
  src/task_controllers.cpp
  src/task_sides.cpp
  src/plant.cpp
  src/sides.cpp
  src/sensor.cpp
  src/sliding_mode_controller.cpp
  src/sliding_mode_observer.cpp
  src/world.cpp
)
add_library(teleop::core ALIAS teleop_core)
set_target_properties(teleop_core PROPERTIES EXPORT_NAME core OUTPUT_NAME teleop_core)
target_include_directories(teleop_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(teleop_core PUBLIC Eigen3::Eigen PRIVATE teleop_warnings)
target_compile_features(teleop_core PUBLIC cxx_std_17)

install(TARGETS teleop_core EXPORT teleopTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
