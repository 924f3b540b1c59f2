# SPDX-License-Identifier: Apache-2.0
# teleop_record: records every teleop topic to MCAP (CDR payloads as on the wire, the IDL text
# as the schema), checks that nothing the nodes published was lost, and exports the merged
# per-tick CSV (teleop_sim's columns) or a summary of a recording. See README.md here.
set(_idl ${PROJECT_SOURCE_DIR}/idl/teleop.idl)
set(_idl_header ${CMAKE_CURRENT_BINARY_DIR}/generated/teleop_idl_text.hpp)
add_custom_command(
  OUTPUT ${_idl_header}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND ${CMAKE_COMMAND} -DIN=${_idl} -DOUT=${_idl_header}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  DEPENDS ${_idl} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
  COMMENT "embedding teleop.idl into teleop_record"
  VERBATIM)

add_subdirectory(live)

# The ROS 2 messages a --dds-naming ros2 recording names as its schemas (MCAP's ros2 profile:
# encoding ros2msg, the .msg text; none of the recorded types nests another).
set(_msg_headers)
foreach(msg MasterState SlaveState Telemetry Status)
  set(_in ${PROJECT_SOURCE_DIR}/ros2/teleop_msgs/msg/${msg}.msg)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/generated/teleop_msgs_${msg}_text.hpp)
  add_custom_command(
    OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
    COMMAND ${CMAKE_COMMAND} -DIN=${_in} -DOUT=${_out} -DVAR=${msg}Msg
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
    DEPENDS ${_in} ${CMAKE_CURRENT_SOURCE_DIR}/embed_idl.cmake
    COMMENT "embedding ${msg}.msg into teleop_record"
    VERBATIM)
  list(APPEND _msg_headers ${_out})
endforeach()

# Reading recordings back (export's joined table, the decoded telemetry): teleop_record's
# `export` and the Python module's read_mcap.
add_library(teleop_record_read STATIC read.cpp)
add_library(teleop::record_read ALIAS teleop_record_read)
target_include_directories(teleop_record_read PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(teleop_record_read PUBLIC teleop::idl teleop::mcap teleop::telemetry
  PRIVATE teleop::dds teleop_warnings)

add_executable(teleop_record main.cpp recorder.cpp recorder_topic.hpp inspect.cpp ${_idl_header}
  ${_msg_headers})
target_include_directories(teleop_record PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(teleop_record PRIVATE teleop::record_read teleop::dds teleop::idl teleop::mcap teleop::telemetry
  teleop::runtime teleop::core teleop::app teleop::live_server Threads::Threads teleop_warnings)
# Its default participant profile, found at run time in the data directory beside the DDS
# profiles (teleop::app's dataDir()).
teleop_data(DESTINATION config/fastdds FILES ${CMAKE_CURRENT_SOURCE_DIR}/recorder_loopback.xml)
install(TARGETS teleop_record RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The Foxglove layout of the live view and the recordings (the paper's Figs. 1-3).
teleop_data(DESTINATION config/foxglove FILES ${PROJECT_SOURCE_DIR}/config/foxglove/teleop.json
  ${PROJECT_SOURCE_DIR}/config/foxglove/arm2.json ${PROJECT_SOURCE_DIR}/config/foxglove/arm3.json
  ${PROJECT_SOURCE_DIR}/config/foxglove/desk_to_arm6.json)
