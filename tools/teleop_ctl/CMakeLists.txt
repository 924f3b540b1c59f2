# SPDX-License-Identifier: Apache-2.0
# teleop_ctl: the operator's run-time controls of a task-space pair over the DDS command topic
# (docs/task_space.md).
add_executable(teleop_ctl main.cpp)
target_link_libraries(teleop_ctl PRIVATE teleop::dds teleop::idl teleop::core teleop::config
  teleop::app teleop_warnings)
install(TARGETS teleop_ctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
