# teleop::hw: the Device interface and the simulated device.
add_library(teleop_hw src/simulated_device.cpp)
add_library(teleop::hw ALIAS teleop_hw)
set_target_properties(teleop_hw PROPERTIES EXPORT_NAME hw)
target_include_directories(teleop_hw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(teleop_hw PUBLIC teleop::core teleop::config PRIVATE teleop_warnings)
