# teleop::dds: RAII Fast DDS entities, wire conversions, delay injection and link health.
add_library(teleop_dds src/entities.cpp src/convert.cpp)
add_library(teleop::dds ALIAS teleop_dds)
target_include_directories(teleop_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# teleop::config only for its header-only discovery-server address rule.
target_link_libraries(teleop_dds PUBLIC teleop::core teleop::idl fastrtps fastcdr
  PRIVATE teleop::config teleop_warnings)
