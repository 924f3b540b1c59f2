# teleop::idl: the wire types generated from teleop.idl (fastddsgen 2.3.0, Fast DDS 2.9).
teleop_generate_idl(teleop_idl ${CMAKE_CURRENT_SOURCE_DIR}/teleop.idl)
add_library(teleop::idl ALIAS teleop_idl)
