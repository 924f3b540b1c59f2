# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.22)
project(teleop_dds VERSION 0.1.0 DESCRIPTION "Bilateral teleoperation over DDS with sliding-mode force estimation" LANGUAGES CXX)

option(TELEOP_BUILD_TESTS "Build the unit, scenario and integration tests" ON)
option(TELEOP_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
option(TELEOP_BUILD_DDS "Build the DDS layers, the nodes and the recorder (needs Fast DDS)" ON)
# teleop::mujoco (common/mujoco): core::DynamicsModel from MuJoCo; built only where
# find_package(mujoco) succeeds (Debian's libmujoco-dev, scripts/install_deps.sh).
option(TELEOP_BUILD_MUJOCO "Build teleop::mujoco when MuJoCo is found" ON)
# libFuzzer targets (tests/fuzz): clang only, in a build dir of their own (scripts/fuzz.sh). Every
# target of that build is instrumented for coverage, ASan and UBSan, so configure it with
# CMAKE_CXX_COMPILER=clang++ and build only the fuzz_* targets.
# The Python module `teleop` (python/, pybind11: Debian's pybind11-dev and python3-dev).
option(TELEOP_BUILD_PYTHON "Build the Python module teleop (needs pybind11)" ON)
option(TELEOP_BUILD_FUZZERS "Build the libFuzzer targets (needs clang; instruments everything)" OFF)
# tests/interop/cyclone: programs generated from idl/teleop.idl by Eclipse Cyclone DDS's own idlc
# that read and write our topics (docs/interop.md); on by default where Cyclone DDS is installed
# (Debian's cyclonedds-dev, cyclonedds-tools), and the test is skipped where it is not.
if(TELEOP_BUILD_TESTS AND TELEOP_BUILD_DDS)
  find_package(CycloneDDS QUIET)
endif()
option(TELEOP_BUILD_CYCLONE_INTEROP "Build the Cyclone DDS interoperability test programs"
  ${CycloneDDS_FOUND})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(TeleopWarnings)
include(TeleopData)

if(TELEOP_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TELEOP_BUILD_FUZZERS needs clang (-DCMAKE_CXX_COMPILER=clang++), "
                        "this is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Coverage counters for libFuzzer in every library the targets link; any UB aborts, so the
  # fuzzer sees it as a crash. The fuzz targets add -fsanitize=fuzzer (libFuzzer's main).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

add_subdirectory(common/app)
add_subdirectory(common/core)
# Before config: the config layer builds the rigid_body path's MuJoCo models when it exists.
if(TELEOP_BUILD_MUJOCO)
  find_package(mujoco CONFIG QUIET)
  if(mujoco_FOUND)
    add_subdirectory(common/mujoco)
  else()
    message(STATUS "MuJoCo not found: teleop::mujoco and its tests are not built")
  endif()
endif()
add_subdirectory(common/config)
add_subdirectory(common/telemetry)
add_subdirectory(common/mcap)
add_subdirectory(common/hw)
if(TARGET teleop_mujoco_device)
  # driver: mujoco in the factory the nodes and teleop_sim share.
  target_link_libraries(teleop_hw PRIVATE teleop_mujoco_device)
  target_compile_definitions(teleop_hw PRIVATE TELEOP_HAVE_MUJOCO=1)
endif()
add_subdirectory(common/control)
add_subdirectory(tools/teleop_sim)
add_subdirectory(tools/config_reference)
add_subdirectory(examples/drivers/udp_device)

if(TELEOP_BUILD_DDS)
  find_package(Threads REQUIRED)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  include(TeleopIdl)
  add_subdirectory(idl)
  add_subdirectory(common/dds)
  add_subdirectory(common/runtime)
  add_subdirectory(master_node)
  add_subdirectory(slave_node)
  add_subdirectory(tools/teleop_record)
  add_subdirectory(tools/teleop_ctl)
endif()
if(TELEOP_BUILD_PYTHON AND NOT TELEOP_BUILD_FUZZERS)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
  if(pybind11_FOUND AND Python3_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "teleop-dds: no pybind11 or Python headers: the Python module is not built")
  endif()
endif()

if(TELEOP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TELEOP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(TELEOP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# Run-time data (teleop::app's dataDir()): the example configs and the Fast DDS profiles, under
# <prefix>/${CMAKE_INSTALL_DATADIR}/teleop/config (and staged in the build tree the same way).
file(GLOB _teleop_configs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/*.yaml)
file(GLOB _teleop_dds_profiles CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/fastdds/*.xml)
teleop_data(DESTINATION config FILES ${_teleop_configs})
teleop_data(DESTINATION config/fastdds FILES ${_teleop_dds_profiles})
# The MJCF models the configs name (device.model: mujoco/..., relative to the YAML).
teleop_data(DESTINATION config/mujoco FILES
  config/mujoco/arm2.xml
  config/mujoco/arm2_table.xml
  config/mujoco/arm3.xml
  config/mujoco/arm3_table.xml
  config/mujoco/chain3.xml
  config/mujoco/chain6.xml
  config/mujoco/slide1.xml
  config/mujoco/slide1_wall.xml)
# The delay traces the configs name (link.delay_trace: links/..., relative to the YAML).
teleop_data(DESTINATION config/links FILES config/links/wan_varying.csv)
# The ROS 2 interface package (docs/interop.md, "ROS 2"), for users of an installed teleop-dds
# to build in their ROS 2 workspace, and the DDS IDL rosidl's rules make of it.
install(DIRECTORY ros2/teleop_msgs DESTINATION ${CMAKE_INSTALL_DATADIR}/teleop/ros2)
install(FILES ros2/teleop_msgs_dds.idl ros2/msg_to_dds_idl.py
  DESTINATION ${CMAKE_INSTALL_DATADIR}/teleop/ros2)

# The licence (Apache-2.0), beside the documentation of the install.
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Install/export: others link the core library as teleop::core after find_package(teleop).
include(CMakePackageConfigHelpers)
install(EXPORT teleopTargets NAMESPACE teleop:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/teleop)
configure_package_config_file(cmake/teleopConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/teleopConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/teleop)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/teleopConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/teleopConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/teleopConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/teleop)
