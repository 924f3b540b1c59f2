# teleop::mujoco: core::DynamicsModel computed by MuJoCo from an MJCF file (Debian's
# libmujoco-dev 2.2). Built only when find_package(mujoco) succeeds (top-level CMakeLists.txt).
add_library(teleop_mujoco src/mujoco_dynamics.cpp)
add_library(teleop::mujoco ALIAS teleop_mujoco)
set_target_properties(teleop_mujoco PROPERTIES EXPORT_NAME mujoco OUTPUT_NAME teleop_mujoco)
target_include_directories(teleop_mujoco PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# MuJoCo stays private: the public header only forward-declares mjModel_/mjData_.
target_link_libraries(teleop_mujoco PUBLIC teleop::core PRIVATE mujoco::mujoco teleop_warnings)
# Exported because teleop::config (static) links it.
install(TARGETS teleop_mujoco EXPORT teleopTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
