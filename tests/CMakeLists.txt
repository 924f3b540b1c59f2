# SPDX-License-Identifier: Apache-2.0
# Tests in layers: closed-form unit checks, seeded property tests, closed-loop scenario tests on
# the paper's setup, config validation, and the tools run as real subprocesses.
find_package(GTest REQUIRED)
include(GoogleTest)

# teleop_add_gtest(name source... [TIMEOUT s] [LIBS lib...])
function(teleop_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 60)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main teleop_warnings)
  target_compile_definitions(${name} PRIVATE
    TELEOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TELEOP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()

teleop_add_gtest(test_core_blocks SOURCES unit/test_core_blocks.cpp LIBS teleop::core)
teleop_add_gtest(test_observer SOURCES unit/test_observer.cpp LIBS teleop::core)
# The contact-stabilised slave law and the hand operator (docs/stiff_contact.md).
teleop_add_gtest(test_contact_law SOURCES unit/test_contact_law.cpp LIBS teleop::core)
# The passivity observer and controllers (docs/stiff_contact.md "Passivity").
teleop_add_gtest(test_passivity SOURCES unit/test_passivity.cpp LIBS teleop::core)
teleop_add_gtest(test_wave SOURCES unit/test_wave.cpp LIBS teleop::core)
teleop_add_gtest(test_task_mapping SOURCES unit/test_task_mapping.cpp LIBS teleop::core)
teleop_add_gtest(test_kinematics SOURCES unit/test_kinematics.cpp LIBS teleop::core)
teleop_add_gtest(test_task_controllers SOURCES unit/test_task_controllers.cpp LIBS teleop::core)
teleop_add_gtest(test_task_sides SOURCES unit/test_task_sides.cpp LIBS teleop::core)
# The in-process run's networks: delay trace, jitter, reordering, Gilbert-Elliott loss.
teleop_add_gtest(test_link_model SOURCES unit/test_link_model.cpp LIBS teleop::core)
teleop_add_gtest(test_observer_substep SOURCES unit/test_observer_substep.cpp LIBS teleop::core)
# core::DynamicsModel: LinearDynamics, and MujocoDynamics on config/mujoco where teleop::mujoco
# is built. Interposes malloc to count allocations, so it links nothing else.
teleop_add_gtest(test_dynamics SOURCES unit/test_dynamics.cpp LIBS teleop::core)
if(TARGET teleop::mujoco)
  target_link_libraries(test_dynamics PRIVATE teleop::mujoco)
  target_compile_definitions(test_dynamics PRIVATE TELEOP_HAVE_MUJOCO=1)
endif()
# The rigid_body path's observer and controllers: reductions to the linear equations, the
# reaching law per joint, and (with MuJoCo) the arm and the per-period evaluation's cost.
teleop_add_gtest(test_joint_space SOURCES unit/test_joint_space.cpp LIBS teleop::core)
if(TARGET teleop::mujoco)
  target_link_libraries(test_joint_space PRIVATE teleop::mujoco)
  target_compile_definitions(test_joint_space PRIVATE TELEOP_HAVE_MUJOCO=1)
endif()
teleop_add_gtest(test_property SOURCES unit/test_property.cpp LIBS teleop::control TIMEOUT 120)
teleop_add_gtest(test_scenario SOURCES scenario/test_scenario.cpp
  LIBS teleop::control teleop::config TIMEOUT 300)
teleop_add_gtest(test_reference_trace SOURCES scenario/test_reference_trace.cpp
  LIBS teleop::control teleop::config TIMEOUT 120)
if(TARGET teleop::mujoco)
  # The rigid_body path closed-loop on MuJoCo's model of the paper's plant.
  teleop_add_gtest(test_rigid_body SOURCES scenario/test_rigid_body.cpp
    LIBS teleop::control teleop::config TIMEOUT 300)
endif()
if(TARGET teleop_mujoco_device)
  # The MuJoCo device on config/mujoco and small models of its own; interposes malloc
  # (count_allocations.hpp), so it links nothing else that does.
  teleop_add_gtest(test_mujoco_device SOURCES unit/test_mujoco_device.cpp
    LIBS teleop::mujoco_device)
  # The task-space tool from MuJoCo (site pose, mj_jacSite) and DLS on the shipped models.
  teleop_add_gtest(test_mujoco_kinematics SOURCES unit/test_mujoco_kinematics.cpp
    LIBS teleop::mujoco)
  # The slave's law in task space closed around the 6-DOF arm on MuJoCo.
  teleop_add_gtest(test_task_space SOURCES scenario/test_task_space.cpp
    LIBS teleop::mujoco teleop::mujoco_device TIMEOUT 120)
  # The task-space pair in one process: desk3 -> mapping -> arm6 over 10 ms each way.
  teleop_add_gtest(test_task_space_pair SOURCES scenario/test_task_space_pair.cpp
    LIBS teleop::mujoco teleop::mujoco_device TIMEOUT 120)
  # config/desk_to_arm6.yaml through the config loader and control::Simulation (teleop_sim's
  # path): the operator's script against issue 21's bounds.
  teleop_add_gtest(test_desk_to_arm6 SOURCES scenario/test_desk_to_arm6.cpp
    LIBS teleop::control teleop::config TIMEOUT 120)
  # config/mujoco_paper.yaml (MuJoCo devices) against config/paper.yaml.
  teleop_add_gtest(test_mujoco_scenario SOURCES scenario/test_mujoco_scenario.cpp
    LIBS teleop::control teleop::config TIMEOUT 120)
endif()
teleop_add_gtest(test_mass_mismatch SOURCES scenario/test_mass_mismatch.cpp
  LIBS teleop::control teleop::config TIMEOUT 120)
teleop_add_gtest(test_config SOURCES unit/test_config.cpp LIBS teleop::config teleop::control)
if(TARGET teleop_mujoco_device)
  target_compile_definitions(test_config PRIVATE TELEOP_HAVE_MUJOCO=1)  # ConfigMujoco.*
endif()
# Bounds on every config time, tick count, size and count (a FIFO or /dev/zero loaded in a
# forked child under a 1 GiB address-space limit).
teleop_add_gtest(test_config_bounds SOURCES unit/test_config_bounds.cpp LIBS teleop::config)
teleop_add_gtest(test_config_reference SOURCES unit/test_config_reference.cpp LIBS teleop::config)
teleop_add_gtest(test_discovery_address SOURCES unit/test_discovery_address.cpp LIBS teleop::config)
teleop_add_gtest(test_mcap SOURCES unit/test_mcap.cpp LIBS teleop::mcap)
# Hostile files (a 4 GB claim in 97 bytes, zstd bombs, huge records, a FIFO) read in forked
# children under a 1 GiB address-space limit; peak RSS asserted.
teleop_add_gtest(test_mcap_hostile SOURCES unit/test_mcap_hostile.cpp LIBS teleop::mcap
  TIMEOUT 120)
# The node's tick in one process (no DDS): safe modes, joins, bad measurements, throwing drivers,
# lock-step's reorder buffer (a header of teleop::runtime that needs no middleware).
teleop_add_gtest(test_supervisor SOURCES unit/test_supervisor.cpp LIBS teleop::control)
teleop_add_gtest(test_control_tick SOURCES unit/test_control_tick.cpp LIBS teleop::control)
target_include_directories(test_control_tick PRIVATE ${PROJECT_SOURCE_DIR}/common/runtime/include)

# teleop::mcap files checked by the MCAP reference TypeScript reader (tests/mcap/validate.mjs,
# npm packages installed by tests/mcap/install.sh): each compression built, and a truncated copy
# in recovery mode. Skipped (77) only where node is missing.
add_executable(mcap_write_sample mcap/write_sample.cpp)
target_link_libraries(mcap_write_sample PRIVATE teleop::mcap teleop_warnings)
string(REPLACE ";" "," _teleop_mcap_compressions "${TELEOP_MCAP_COMPRESSIONS}")
add_test(NAME mcap.validate_reference_reader
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap/run_validate.sh $<TARGET_FILE:mcap_write_sample>
          ${CMAKE_CURRENT_BINARY_DIR}/mcap_validate ${_teleop_mcap_compressions})
set_tests_properties(mcap.validate_reference_reader PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)

# Driver plugins for the loader tests (tests/plugins/test_plugins.cpp says what each is): a good
# one, and one per way the loader must refuse a driver.
# (The good one is the literal "": an empty element would be dropped from a list variable.)
set(TELEOP_TEST_PLUGIN_REFUSED _wrong_abi _v1_entry _no_entry _old_string_abi _eigen_unaligned
  _forged_eigen _null_name _null_create _null_destroy)
foreach(variant "" ${TELEOP_TEST_PLUGIN_REFUSED})
  add_library(teleop_test_plugin${variant} MODULE plugins/test_plugins.cpp)
  target_link_libraries(teleop_test_plugin${variant} PRIVATE teleop::device_api)
  set_target_properties(teleop_test_plugin${variant} PROPERTIES PREFIX "lib"
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins CXX_VISIBILITY_PRESET hidden)
endforeach()
target_compile_definitions(teleop_test_plugin_wrong_abi PRIVATE TEST_PLUGIN_ABI=999)
target_compile_definitions(teleop_test_plugin_v1_entry PRIVATE TEST_PLUGIN_ABI=1
  TEST_PLUGIN_V1_ENTRY)
target_compile_definitions(teleop_test_plugin_no_entry PRIVATE TEST_PLUGIN_NO_ENTRY)
# Really another layout: libstdc++'s pre-C++11 std::string, and Eigen without static alignment
# (core::AxisVector 56 bytes instead of 64).
target_compile_definitions(teleop_test_plugin_old_string_abi PRIVATE _GLIBCXX_USE_CXX11_ABI=0)
target_compile_definitions(teleop_test_plugin_eigen_unaligned PRIVATE
  EIGEN_MAX_STATIC_ALIGN_BYTES=0)
target_compile_definitions(teleop_test_plugin_forged_eigen PRIVATE TEST_PLUGIN_FORGED_EIGEN)
target_compile_definitions(teleop_test_plugin_null_name PRIVATE TEST_PLUGIN_NULL_NAME)
target_compile_definitions(teleop_test_plugin_null_create PRIVATE TEST_PLUGIN_NULL_CREATE)
target_compile_definitions(teleop_test_plugin_null_destroy PRIVATE TEST_PLUGIN_NULL_DESTROY)
teleop_add_gtest(test_devices SOURCES unit/test_devices.cpp LIBS teleop::hw)
if(TARGET teleop_mujoco_device)
  target_compile_definitions(test_devices PRIVATE TELEOP_HAVE_MUJOCO=1)  # the MuJoCo devices too
endif()
target_compile_definitions(test_devices PRIVATE
  TELEOP_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins"
  TELEOP_EMULATOR="$<TARGET_FILE:device_emulator>"
  TELEOP_UDP_PLUGIN="$<TARGET_FILE:teleop_udp_device>")
foreach(variant "" ${TELEOP_TEST_PLUGIN_REFUSED})
  add_dependencies(test_devices teleop_test_plugin${variant})
endforeach()
add_dependencies(test_devices device_emulator teleop_udp_device)

if(TELEOP_BUILD_DDS)
  # Header-only DDS-free parts of teleop::dds: no Fast DDS headers are compiled here.
  teleop_add_gtest(test_delay_injector SOURCES unit/test_delay_injector.cpp LIBS teleop::core)
  teleop_add_gtest(test_no_alloc SOURCES unit/test_no_alloc.cpp LIBS teleop::control teleop::dds)
  if(TARGET teleop_mujoco_device)
    target_compile_definitions(test_no_alloc PRIVATE TELEOP_HAVE_MUJOCO=1)
  endif()
  teleop_add_gtest(test_convert SOURCES unit/test_convert.cpp LIBS teleop::dds)
  # --dds-naming ros2: names, the pair as a namespace, the ROS 2 layouts byte by byte.
  teleop_add_gtest(test_ros2_naming SOURCES unit/test_ros2_naming.cpp LIBS teleop::dds)
  target_include_directories(test_delay_injector PRIVATE ${PROJECT_SOURCE_DIR}/common/dds/include)
  # LinkHealth against forged samples (far-future stamps, seq 2^64-1): header only, DDS-free.
  teleop_add_gtest(test_link_health SOURCES unit/test_link_health.cpp)
  target_include_directories(test_link_health PRIVATE ${PROJECT_SOURCE_DIR}/common/dds/include)
  teleop_add_gtest(test_shutdown_watchdog SOURCES unit/test_shutdown_watchdog.cpp)
  target_include_directories(test_shutdown_watchdog PRIVATE
    ${PROJECT_SOURCE_DIR}/common/dds/include)
  target_link_libraries(test_shutdown_watchdog PRIVATE Threads::Threads)
  # teleop_record --serve's protocol, subscription table and feed (no sockets; the server
  # itself: integration.liveview).
  teleop_add_gtest(test_live_protocol SOURCES unit/test_live_protocol.cpp
    LIBS teleop::live_protocol)
  # The recorder's tool frames (foxglove.FrameTransforms from task-space telemetry).
  find_package(nlohmann_json 3.9 REQUIRED)
  teleop_add_gtest(test_tool_frames SOURCES unit/test_tool_frames.cpp
    LIBS teleop::idl teleop::mcap teleop::core teleop::live_protocol nlohmann_json::nlohmann_json)
  target_include_directories(test_tool_frames PRIVATE ${PROJECT_SOURCE_DIR}/tools/teleop_record
    ${PROJECT_SOURCE_DIR}/common/dds/include)
endif()

# The tools as real subprocesses, and the analysis scripts (Debian's python3 with numpy and
# matplotlib, not whatever python3 comes first on PATH).
set(TELEOP_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy and matplotlib")
add_test(NAME tools.teleop_sim
  COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_teleop_sim.py
          --binary $<TARGET_FILE:teleop_sim>)
set_tests_properties(tools.teleop_sim PROPERTIES TIMEOUT 180)
# config/stiff_wall.yaml over the stiff cells, and each mechanism of the contact law removed.
add_test(NAME scenario.stiff_contact
  COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scenario/test_stiff_contact.py
          --binary $<TARGET_FILE:teleop_sim>)
set_tests_properties(scenario.stiff_contact PROPERTIES TIMEOUT 240)
# config/arm2_contact.yaml: the task-space contact law on MuJoCo's table, and without it.
add_test(NAME scenario.arm2_contact
  COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scenario/test_arm2_contact.py
          --binary $<TARGET_FILE:teleop_sim>)
set_tests_properties(scenario.arm2_contact PROPERTIES TIMEOUT 120)
# docs/config_reference.md is what the loader reads (its key table and its own record of how).
add_test(NAME config.reference
  COMMAND ${CMAKE_SOURCE_DIR}/scripts/config_reference.sh --check
          --binary $<TARGET_FILE:config_reference>)
set_tests_properties(config.reference PROPERTIES TIMEOUT 60)
# The Foxglove layouts plot fields that exist, for the configs they go with.
add_test(NAME tools.foxglove_layouts
  COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_foxglove_layouts.py)
set_tests_properties(tools.foxglove_layouts PROPERTIES TIMEOUT 60)
# The README's two commands share build/ without reconfiguring each other's (scripts/configure.sh).
add_test(NAME scripts.one_build_folder
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_one_build_folder.sh ${PROJECT_BINARY_DIR})
set_tests_properties(scripts.one_build_folder PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
add_test(NAME scripts.plot_metrics
  COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_metrics.py)
set_tests_properties(scripts.plot_metrics PROPERTIES TIMEOUT 120)

# The installed package: a consumer project and a device driver outside the tree find
# teleop::core and teleop::device_api.
add_test(NAME install.find_package
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
          -DDRIVER_DIR=${PROJECT_SOURCE_DIR}/examples/drivers/udp_device
          -DPYTHON=${TELEOP_PYTHON} -DEXPECT_PYTHON=$<TARGET_EXISTS:teleop_python>
          -DPYTHON_SITE=${TELEOP_PYTHON_INSTALL_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run.cmake)
set_tests_properties(install.find_package PROPERTIES TIMEOUT 300)
if(TELEOP_BUILD_DDS)
  # The installed binaries, copied to another prefix and run from outside both trees with their
  # default profiles: a recorded lock-step pair, teleop_sim, --help; nothing read but the prefix.
  add_test(NAME install.relocated_binaries
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/install/test_relocated.py
            --build-dir ${PROJECT_BINARY_DIR} --source-dir ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.relocated_binaries PROPERTIES TIMEOUT 300)
endif()

if(TELEOP_BUILD_DDS)
  # One integration script as two ctest entries: NAME runs its tests that need the machine to
  # themselves (real-time deadlines, per-tick bounds) alone (RUN_SERIAL); NAME.shared runs those
  # marked nodes.shares_the_machine (lock-step, file checks, probes with time to spare) beside
  # other tests. An entry whose part selects no test fails.
  function(teleop_integration_test name script timeout)
    foreach(part alone shared)
      set(_entry ${name})
      if(part STREQUAL "shared")
        set(_entry ${name}.shared)
      endif()
      add_test(NAME ${_entry}
        COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/${script}
                --bin-dir ${PROJECT_BINARY_DIR} --part ${part} ${ARGN})
      set_tests_properties(${_entry} PROPERTIES TIMEOUT ${timeout})
    endforeach()
    set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
  endfunction()

  # Real master_node/slave_node processes over Fast DDS on the loopback profile; each test on its
  # own DDS domain. The real-time class runs alone: its timing checks need a quiet machine.
  foreach(suite LockStep RealTime BadInput)
    add_test(NAME integration.nodes.${suite}
      COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_nodes.py
              --bin-dir ${PROJECT_BINARY_DIR} ${suite})
    set_tests_properties(integration.nodes.${suite} PROPERTIES TIMEOUT 300)
  endforeach()
  set_tests_properties(integration.nodes.RealTime PROPERTIES RUN_SERIAL TRUE)
  add_test(NAME integration.bad_input
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_bad_input.py
            --bin-dir ${PROJECT_BINARY_DIR})
  set_tests_properties(integration.bad_input PROPERTIES TIMEOUT 300)
  teleop_integration_test(integration.safety test_safety.py 300)
  add_test(NAME integration.devices_udp
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_devices_udp.py
            --bin-dir ${PROJECT_BINARY_DIR})
  set_tests_properties(integration.devices_udp PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  add_test(NAME integration.two_hosts
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_two_hosts.py
            --bin-dir ${PROJECT_BINARY_DIR})
  set_tests_properties(integration.two_hosts PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
    RUN_SERIAL TRUE)
  # A site through a Fast DDS Discovery Server (docs/discovery.md), in network namespaces (one
  # for the server, one per process): no discovery without the server; two pairs and a recorder
  # through it; the server SIGKILLed and restarted under a running real-time pair, which sees
  # no fault. Skipped (77) without root, iproute2 or fastdds-tools.
  add_test(NAME integration.discovery_server
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_discovery_server.py
            --bin-dir ${PROJECT_BINARY_DIR})
  set_tests_properties(integration.discovery_server PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77
    RUN_SERIAL TRUE)
  # teleop_record against real nodes: a lock-step recording exported equal to teleop_sim, 60 s
  # at 1 kHz without loss, a SIGKILLed recording recovered, bad input (validate.mjs where node is).
  teleop_integration_test(integration.recorder test_recorder.py 300
    --compressions ${_teleop_mcap_compressions})
  # teleop_record --serve, the live view, with Foxglove's own client and decoder (npm packages of
  # tests/liveview, installed by its install.sh; the test runs it on a fresh clone): payloads equal
  # to the node CSVs tick for tick, the default decimation, a stuck viewer dropped without the
  # pair's timing changing beyond noise, hostile clients, bad --serve arguments. Skipped (77)
  # only where node is missing.
  # The task-space pair's frame transforms in lock-step and the argument checks share the
  # machine (integration.liveview.shared).
  teleop_integration_test(integration.liveview test_liveview.py 420)
  set_tests_properties(integration.liveview integration.liveview.shared PROPERTIES
    SKIP_RETURN_CODE 77)
  # DDS Security (scripts/make_certs.sh identities): a secure pair runs the paper scenario; a
  # participant without credentials, with another CA's certificate, or without permission
  # (tests/tools/dds_probe) can neither read nor inject. Skipped (77) only without openssl.
  add_executable(dds_probe tools/dds_probe.cpp)
  # teleop::config: its header-only pair-name rule (--pair).
  target_link_libraries(dds_probe PRIVATE teleop::dds teleop::idl teleop::config teleop::app CLI11::CLI11
    teleop_warnings)
  target_compile_definitions(dds_probe PRIVATE
    TELEOP_DDS_CONFIG_DIR="${TELEOP_BUILD_DATA_DIR}/config/fastdds")
  teleop_integration_test(integration.security test_security.py 300)
  set_tests_properties(integration.security integration.security.shared PROPERTIES
    SKIP_RETURN_CODE 77)
  # A third participant injecting garbage (NaN, 7 axes, 1e300; in lock-step on the batch topics,
  # also a bad tick count) on both state topics: rejected and counted, no effect on the
  # controllers (lock-step still equals teleop_sim), no fault.
  teleop_integration_test(integration.garbage test_garbage.py 240)
  # Hostile bytes (dds_probe --raw: bad boolean/enumeration, wrong lengths) on every topic a
  # node or teleop_record reads, and forged live-session samples (far-future stamp, seq 2^64-1):
  # no process dies, the pair runs to the end, the slave is not blinded.
  teleop_integration_test(integration.hostile test_hostile.py 300)
  # Pairs on one domain (DDS partition teleop.pair.<NAME>): two lock-step pairs at once equal
  # teleop_sim with no cross-talk, recorded together per pair and pair A alone; a real-time
  # pair undisturbed by another pair starting and ending; four recorded lock-step pairs at once
  # (Many); bad pair names.
  foreach(suite LockStep RealTime Many BadInput)
    add_test(NAME integration.pairs.${suite}
      COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_pairs.py
              --bin-dir ${PROJECT_BINARY_DIR} ${suite})
    set_tests_properties(integration.pairs.${suite} PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  endforeach()
endif()

# Formatting of every tracked C++ file (the root .clang-format; generated code is untracked).
find_program(TELEOP_CLANG_FORMAT clang-format)
if(TELEOP_CLANG_FORMAT)
  add_test(NAME format.check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
  set_tests_properties(format.check PROPERTIES TIMEOUT 120)
endif()

if(TELEOP_BUILD_DDS)
  # A lossy, jittery link (10 % loss, 3 ms jitter, both ways) against the ideal one, in real time
  # (docs/safety.md): stable, no safety fault, errors bounded against the same-run baseline.
  add_test(NAME integration.link_faults
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_link_faults.py
            --bin-dir ${PROJECT_BINARY_DIR})
  set_tests_properties(integration.link_faults PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  # config/stiff_wall_wan.yaml as a real-time pair over DDS: the slave rests on a 20 kN/m wall
  # over a delay varying 20-200 ms with 5 % bursty loss (docs/stiff_contact.md).
  add_test(NAME integration.stiff_contact
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_stiff_contact_rt.py
            --bin-dir ${PROJECT_BINARY_DIR})
  set_tests_properties(integration.stiff_contact PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  # config/desk_to_arm6.yaml over DDS: lock-step equal to teleop_sim, and real time within
  # issue 21's bounds (docs/task_space.md).
  if(TARGET teleop::mujoco)
    teleop_integration_test(integration.task_space test_task_space_rt.py 180)
  endif()
endif()

# Fuzzing (tests/fuzz, scripts/fuzz.sh): every libFuzzer target for 5 s, two at a time, after
# its regression inputs, in a clang build of its own inside this build dir (reused between
# runs; the first build takes a few minutes). Skipped (77) where clang or libFuzzer is missing.
# A smoke run that keeps the suite near 10 minutes; `scripts/fuzz.sh` alone fuzzes 30 s per
# target, and longer with --seconds. `ctest -LE fuzz` leaves it out (scripts/test.sh --sanitize
# does).
if(TELEOP_BUILD_DDS)
  add_test(NAME fuzz.all
    COMMAND ${CMAKE_COMMAND} -E env FUZZ_BUILD_DIR=${PROJECT_BINARY_DIR}/fuzz
            FUZZ_WORK_DIR=${PROJECT_BINARY_DIR}/fuzz/work
            bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --seconds 5 --jobs 2)
  set_tests_properties(fuzz.all PROPERTIES LABELS fuzz TIMEOUT 900 SKIP_RETURN_CODE 77
    RUN_SERIAL TRUE)
endif()

if(TELEOP_BUILD_DDS)
  # Another vendor's DDS on our topics (docs/interop.md): programs built by Eclipse Cyclone DDS's
  # idlc from idl/teleop.idl read a real-time pair's state and telemetry (equal to the node CSVs)
  # and play the master, handshake included, to a real slave_node. Cyclone on loopback only
  # (interop/cyclone/loopback.xml). Skipped (77) only where Cyclone DDS is not built.
  set(_teleop_cyclone_args)
  set(_teleop_ros2_args)
  if(TELEOP_BUILD_CYCLONE_INTEROP)
    add_subdirectory(interop/cyclone)
    set(_teleop_cyclone_args --cyclone-reader $<TARGET_FILE:cyclone_reader>
                             --cyclone-master $<TARGET_FILE:cyclone_master>
                             --cyclone-slave $<TARGET_FILE:cyclone_slave>)
    set(_teleop_ros2_args --cyclone-ros2-reader $<TARGET_FILE:cyclone_ros2_reader>
                          --cyclone-ros2-master $<TARGET_FILE:cyclone_ros2_master>
                          --cyclone-ros2-slave $<TARGET_FILE:cyclone_ros2_slave>)
  endif()
  add_test(NAME interop.cyclone
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/interop/test_cyclone.py
            --bin-dir ${PROJECT_BINARY_DIR} ${_teleop_cyclone_args})
  set_tests_properties(interop.cyclone PROPERTIES TIMEOUT 90 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  # --dds-naming ros2 (docs/interop.md, "ROS 2"): the same checks with Cyclone programs built
  # from the IDL rosidl's rules make of ros2/teleop_msgs/msg/*.msg, the recorder in ROS 2
  # naming, a naming mismatch as a missing peer, and the bad-input cases.
  add_test(NAME interop.ros2
    COMMAND ${TELEOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/interop/test_ros2.py
            --bin-dir ${PROJECT_BINARY_DIR} ${_teleop_ros2_args})
  set_tests_properties(interop.ros2 PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endif()

# ros2/teleop_msgs_dds.idl is what rosidl's rules make of ros2/teleop_msgs/msg/*.msg: an edited
# .msg without a regenerated IDL (or a hand-edited IDL) fails here.
add_test(NAME ros2.idl_matches_msg
  COMMAND ${TELEOP_PYTHON} ${PROJECT_SOURCE_DIR}/ros2/msg_to_dds_idl.py
          ${PROJECT_SOURCE_DIR}/ros2/teleop_msgs/msg teleop_msgs
          --check ${PROJECT_SOURCE_DIR}/ros2/teleop_msgs_dds.idl)
set_tests_properties(ros2.idl_matches_msg PROPERTIES TIMEOUT 30)

# The Python module (python/, tests/python with Debian's pytest): simulate against teleop_sim,
# read_mcap against teleop_record export (a recorded lock-step pair over DDS), bad input, and
# examples/python run as a user runs them.
if(TARGET teleop_python)
  add_test(NAME python.module
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
            TELEOP_BIN_DIR=${PROJECT_BINARY_DIR} MPLBACKEND=Agg PYTHONDONTWRITEBYTECODE=1
            ${TELEOP_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.module PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# The licence: LICENSE is Apache-2.0 and every tracked source file says so (SPDX).
add_test(NAME license.spdx COMMAND ${TELEOP_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/spdx.py --check)
set_tests_properties(license.spdx PROPERTIES TIMEOUT 60)

# A -fsanitize build (scripts/test.sh --sanitize): every test knows, so that real-time deadlines
# and memory bounds are scaled or skipped there and say so (tests/integration/nodes.py).
string(REGEX MATCH "-fsanitize=([a-z,]+)" _teleop_sanitize "${CMAKE_CXX_FLAGS}")
if(_teleop_sanitize)
  get_property(_teleop_tests DIRECTORY PROPERTY TESTS)
  foreach(_t IN LISTS _teleop_tests)
    set_property(TEST ${_t} APPEND PROPERTY ENVIRONMENT "TELEOP_SANITIZER=${CMAKE_MATCH_1}")
  endforeach()
endif()
