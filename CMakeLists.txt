# maglev_bench: a catkin package at the repository root whose C core also builds and
# tests with plain CMake and no ROS:
#   cmake -S . -B build/core -DMAGLEV_CORE_ONLY=ON && cmake --build build/core && ctest --test-dir build/core
cmake_minimum_required(VERSION 3.16)
project(maglev_bench C CXX)

# Under catkin_make (CATKIN_DEVEL_PREFIX is set) the node is built too; a plain cmake
# builds the core alone unless asked otherwise.
if(DEFINED CATKIN_DEVEL_PREFIX)
  set(MAGLEV_CORE_ONLY_DEFAULT OFF)
else()
  set(MAGLEV_CORE_ONLY_DEFAULT ON)
endif()
option(MAGLEV_CORE_ONLY "Build only the C core, its tools and tests (no ROS)"
  ${MAGLEV_CORE_ONLY_DEFAULT})
option(MAGLEV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MAGLEV_TSAN "Build with ThreadSanitizer" OFF)
# Warnings are errors in CI and in ./maglev test (which set this), never in a user's own
# build: a newer compiler's new warning must not stop catkin_make on the lab PC.
option(MAGLEV_WERROR "Treat compiler warnings as errors (CI, ./maglev test)" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

set(MAGLEV_WARNINGS -Wall -Wextra)
if(MAGLEV_WERROR)
  list(APPEND MAGLEV_WARNINGS -Werror)
endif()
if(MAGLEV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MAGLEV_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# the package's version (package.xml), for the tools' --version
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/package.xml MAGLEV_PACKAGE_XML)
string(REGEX MATCH "<version>([^<]+)</version>" _ "${MAGLEV_PACKAGE_XML}")
set(MAGLEV_VERSION "${CMAKE_MATCH_1}")
add_compile_definitions(MAGLEV_VERSION="${MAGLEV_VERSION}")

find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
find_package(urdfdom REQUIRED)
find_package(Threads REQUIRED)

# ---- catkin: the package's messages, services, action and reconfigure options, before
# any target (the core's targets are the same in both builds)
if(NOT MAGLEV_CORE_ONLY)
  find_package(catkin REQUIRED COMPONENTS
    actionlib actionlib_msgs diagnostic_msgs diagnostic_updater dynamic_reconfigure
    geometry_msgs message_generation roscpp sensor_msgs std_msgs std_srvs tf2 tf2_geometry_msgs
    tf2_ros visualization_msgs)
  catkin_python_setup() # the Python client (setup.py, python/maglev_bench), before the messages
  add_message_files(FILES MaglevState.msg CoilCurrents.msg LatencyHistogram.msg)
  add_service_files(FILES InjectFault.srv RecordStart.srv RecordStop.srv Release.srv
    ListControllers.srv LoadController.srv SwitchController.srv UnloadController.srv)
  add_action_files(FILES MoveTo.action)
  generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs std_msgs)
  generate_dynamic_reconfigure_options(cfg/Controller.cfg)
  catkin_package(
    CATKIN_DEPENDS actionlib actionlib_msgs diagnostic_msgs diagnostic_updater
    dynamic_reconfigure geometry_msgs message_runtime roscpp sensor_msgs std_msgs std_srvs tf2
    tf2_geometry_msgs tf2_ros visualization_msgs)
endif()

# ---- the C core: no ROS, no allocation in the cycle --------------------------------
add_library(maglev_core STATIC
  src/core/common.c
  src/core/linalg.c
  src/core/rig.c
  src/core/model.c
  src/core/estimator.c
  src/core/traj.c
  src/core/alloc.c
  src/core/controller.c
  src/core/ctl_plugin.c
  src/core/ctl_runner.c
  src/core/lat_hist.c
  src/core/ctl_external.c
  src/core/ctl_builtin.c
  src/core/ctl_model.c
  src/core/plant.c
  src/core/ctl_goal.c
  src/core/mbox.c
  src/core/loop.c
  src/core/params.c
  src/core/params_yaml.c
  src/core/field.c
  src/core/winding.c
  src/core/thermal.c
  src/core/field_rig.c
  src/core/body.c
  src/core/field_table.c
  src/core/field_poly.c
  src/core/freevib.c
  src/core/calib.c
  src/proto/can_proto.c
  src/core/rec_ring.c
  src/core/recorder.c
  src/hw/hw.c
  src/hw/hw_sim.c
  src/hw/cansock.c
  src/hw/hw_socketcan.c)
target_include_directories(maglev_core PUBLIC include)
# the field plant's inner loops (axpy and dot products over the monomials) are worth the
# vectoriser's full cost model, which -O2 does not use
set_source_files_properties(src/core/field_poly.c PROPERTIES COMPILE_OPTIONS -O3)
target_compile_options(maglev_core PRIVATE ${MAGLEV_WARNINGS})
target_link_libraries(maglev_core PUBLIC PkgConfig::YAML Threads::Threads m)

# ---- URDF to rig frames (urdfdom, still no ROS) -------------------------------------
add_library(maglev_urdf STATIC src/urdf/rig_urdf.cpp)
target_include_directories(maglev_urdf PUBLIC include)
target_include_directories(maglev_urdf SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_compile_options(maglev_urdf PRIVATE ${MAGLEV_WARNINGS})
target_link_libraries(maglev_urdf PUBLIC maglev_core ${urdfdom_LIBRARIES})

# ---- the application layer: one assembly of the bench, supervision, health (no ROS; the
# core does not include its headers)
add_library(maglev_app STATIC src/app/bench.c src/app/health.c src/app/move.c
  src/app/request.c src/app/view.c src/app/node_params.c src/app/pose_goal.c
  src/app/recording.c src/app/inject.c src/app/ratelimit.c src/app/stamp.c src/app/tuning.c
  src/app/command.c src/app/heat_memory.c src/app/plugin_load.c src/app/calibrate.c)
target_include_directories(maglev_app PUBLIC include)
target_compile_options(maglev_app PRIVATE ${MAGLEV_WARNINGS})
target_link_libraries(maglev_app PUBLIC maglev_urdf maglev_core ${CMAKE_DL_LIBS})

# ---- controller plug-ins (ctl_plugin.h): the example to copy, as a shared object --------
add_library(maglev_example_pid MODULE plugins/example_pid/example_pid.c)
target_include_directories(maglev_example_pid PRIVATE include)
target_compile_options(maglev_example_pid PRIVATE ${MAGLEV_WARNINGS})
target_link_libraries(maglev_example_pid PRIVATE m)
set_target_properties(maglev_example_pid PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)

# ---- tools and benchmarks (benchmarks are not tests: rerun them and compare with
# docs/benchmarks.md); each links the core and the URDF reader, C++ because of urdfdom
add_executable(maglev_model src/tools/maglev_model.c src/tools/model_figures.c)
add_executable(maglev_can_dbc src/tools/maglev_can_dbc.c)
add_executable(maglev_bench_cycle bench/bench_common.c bench/bench_cycle.c)
add_executable(maglev_bench_plant bench/bench_common.c bench/bench_plant.c)
add_executable(maglev_bench_control bench/bench_common.c bench/bench_control.c)
# an hour at 5 kHz with a goal every second (docs/reliability.md)
add_executable(maglev_bench_soak bench/bench_common.c bench/bench_soak.c)
# the rig on a CAN interface, and the server's core without ROS (hardware in the loop)
add_executable(maglev_rig_emulator bench/bench_common.c src/tools/maglev_rig_emulator.c)
add_executable(maglev_headless bench/bench_common.c src/tools/maglev_headless.c)
# the calibration against the description (docs/calibration.md), and its campaign on
# random simulated rigs
add_executable(maglev_calibrate bench/bench_common.c src/tools/maglev_calibrate.c)
add_executable(maglev_bench_calib_campaign bench/bench_common.c bench/bench_calib_campaign.c)
# a recording of the full-rate recorder as CSV
add_executable(maglev_rec2csv src/tools/maglev_rec2csv.c)
# the free-vibration experiment's analysis of a recording
add_executable(maglev_freevib src/tools/maglev_freevib.c src/tools/model_figures.c)
# the fault campaign on the simulated rig (docs/reliability.md; a CTest with --check)
add_executable(maglev_faults bench/bench_common.c src/tools/maglev_faults.c)
# the adversarial goal-stream campaign on the closed loop (docs/reliability.md; CTests)
add_executable(maglev_goal_streams bench/bench_common.c src/tools/maglev_goal_streams.c)
foreach(t maglev_model maglev_can_dbc maglev_bench_cycle maglev_bench_plant
    maglev_bench_control maglev_rig_emulator maglev_headless maglev_rec2csv maglev_freevib
    maglev_faults maglev_bench_soak maglev_goal_streams maglev_calibrate
    maglev_bench_calib_campaign)
  target_compile_options(${t} PRIVATE ${MAGLEV_WARNINGS})
  target_link_libraries(${t} PRIVATE maglev_app maglev_urdf maglev_core)
  set_target_properties(${t} PROPERTIES LINKER_LANGUAGE CXX)
endforeach()
target_compile_definitions(maglev_rig_emulator PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(maglev_headless PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(maglev_calibrate PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(maglev_bench_calib_campaign PRIVATE
  MAGLEV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(maglev_faults PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(maglev_goal_streams PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_executable(maglev_bench_field bench/bench_field.c)
target_compile_options(maglev_bench_field PRIVATE ${MAGLEV_WARNINGS})
target_link_libraries(maglev_bench_field PRIVATE maglev_core)

# ---- C unit tests (CTest); each TEST(name) in a file is one CTest test --------------
# (the catkin build of the node leaves them to the core builds of ./maglev test)
include(CTest)
if(BUILD_TESTING AND MAGLEV_CORE_ONLY)
  set(MAGLEV_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}")
  foreach(t model integrator estimator traj controller mailbox lat_hist loop rig params field magnet winding thermal field_rig field_table field_poly freevib sim plant deviation calib body alloc can_proto recorder app app_node plugin)
    add_executable(test_${t} test/unit/test_${t}.c test/unit/testlib.c)
    target_compile_options(test_${t} PRIVATE ${MAGLEV_WARNINGS})
    target_compile_definitions(test_${t} PRIVATE MAGLEV_SOURCE_DIR="${MAGLEV_TEST_DATA}")
    target_link_libraries(test_${t} PRIVATE maglev_app maglev_urdf maglev_core)
    set_target_properties(test_${t} PROPERTIES LINKER_LANGUAGE CXX)
    if(t STREQUAL "recorder")
      # its rec2csv case runs the tool
      add_dependencies(test_${t} maglev_rec2csv)
      target_compile_definitions(test_${t} PRIVATE MAGLEV_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
    endif()
    if(t STREQUAL "plugin")
      # the example plug-in, built in (and as a shared object for loading); the shared
      # objects the loader must refuse
      target_sources(test_${t} PRIVATE plugins/example_pid/example_pid.c)
      add_library(test_plugin_helper SHARED test/plugins/helper.c)
      foreach(bad MALLOC SLEEP ABI NO_ENTRY NO_STEP TLS NEEDED)
        string(TOLOWER ${bad} lower)
        add_library(test_plugin_bad_${lower} MODULE test/plugins/bad_plugins.c)
        target_include_directories(test_plugin_bad_${lower} PRIVATE include)
        target_compile_definitions(test_plugin_bad_${lower} PRIVATE BAD_${bad})
        target_compile_options(test_plugin_bad_${lower} PRIVATE ${MAGLEV_WARNINGS})
        set_target_properties(test_plugin_bad_${lower} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
        add_dependencies(test_${t} test_plugin_bad_${lower})
      endforeach()
      target_link_libraries(test_plugin_bad_needed PRIVATE test_plugin_helper)
      add_dependencies(test_${t} maglev_example_pid)
      target_compile_definitions(test_${t} PRIVATE MAGLEV_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
    endif()
    if(t STREQUAL "loop")
      # count every allocation the core makes (test_loop.c: the cycle never allocates)
      target_link_options(test_${t} PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc
        -Wl,--wrap=realloc -Wl,--wrap=free)
    endif()
    # re-scan the cases whenever the file changes
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS test/unit/test_${t}.c)
    file(STRINGS test/unit/test_${t}.c cases REGEX "^TEST\\(([a-z0-9_]+)\\)")
    foreach(c ${cases})
      string(REGEX REPLACE "^TEST\\(([a-z0-9_]+)\\).*" "\\1" name "${c}")
      add_test(NAME ${t}.${name} COMMAND test_${t} ${name})
      set_tests_properties(${t}.${name} PROPERTIES TIMEOUT 300)
      # property tests (1e5 random sequences and more) run in the gcc suite only; their
      # long forms are documented commands (docs/reliability.md)
      if(name MATCHES "^property_")
        set_tests_properties(${t}.${name} PROPERTIES LABELS slow)
      endif()
      # the calibration of whole deviated rigs: in the gcc suite only (issue 18; the
      # 20-rig campaign is a documented command, docs/calibration.md)
      if(t STREQUAL "calib" AND name MATCHES "^a_(deviated_rig|calibration_corrects|rig_with)")
        set_tests_properties(${t}.${name} PROPERTIES LABELS slow)
      endif()
    endforeach()
  endforeach()
  # the fault campaign on the simulated rig (src/tools/maglev_faults.c): every case ends
  # as expected within the limits; the field plant's run (about a minute) is labelled slow
  # and left to the gcc suite
  add_test(NAME faults.campaign_paper_plant COMMAND maglev_faults --plant paper --check)
  add_test(NAME faults.campaign_field_plant COMMAND maglev_faults --plant field --check)
  set_tests_properties(faults.campaign_paper_plant PROPERTIES TIMEOUT 300)
  set_tests_properties(faults.campaign_field_plant PROPERTIES TIMEOUT 600 LABELS slow)
  # the amplifier-fault landings at the emulated guest's rate and CAN delay (500 Hz, one
  # exchange, 10 % of the answers late, singly) stay under the touchdown limit (in runs of
  # 5-10 they do not: docs/reliability.md)
  add_test(NAME faults.amplifier_landings_at_500_hz_with_late_answers COMMAND maglev_faults
    --plant paper --rate-hz 500 --sensor-latency-s 0.002 --late 0.1 --late-burst 1
    --case amp_overtemp,amp_overcurrent,amp_overcurrent_centering --check)
  # a --set of a name parameter is applied after --plant, not overwritten by its default
  # (the campaign's header names the plant that ran; the paper plant opens in milliseconds)
  add_test(NAME faults.set_sim_plant_is_applied COMMAND maglev_faults --case none
    --set sim/plant=paper --set ctl_model/model=paper)
  set_tests_properties(faults.set_sim_plant_is_applied PROPERTIES
    PASS_REGULAR_EXPRESSION "fault campaign, paper plant" TIMEOUT 120)
  # the envelope on the closed loop: 1000 random goal streams per plant (and with the move
  # limits at their tunable maximum), asserted every cycle on the simulated truth; the gcc
  # suite only (the long form: docs/reliability.md)
  foreach(p paper field)
    add_test(NAME envelope.goal_streams_${p}_plant COMMAND maglev_goal_streams --plant ${p}
      --sequences 1000 --check)
    add_test(NAME envelope.goal_streams_${p}_plant_tuning_max COMMAND maglev_goal_streams
      --plant ${p} --sequences 300 --tuning max --check)
    set_tests_properties(envelope.goal_streams_${p}_plant envelope.goal_streams_${p}_plant_tuning_max
      PROPERTIES TIMEOUT 600 LABELS slow)
  endforeach()
  # a CPU hog on every core during a hold (the loop at SCHED_FIFO: ./maglev test runs as
  # root); timing-sensitive, so alone and in the gcc suite only
  add_test(NAME load.cpu_hog_on_every_core_during_a_hold COMMAND ${CMAKE_COMMAND} -E env
    python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/load/cpu_hog_test.py
    $<TARGET_FILE:maglev_headless> ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(load.cpu_hog_on_every_core_during_a_hold PROPERTIES TIMEOUT 120
    RUN_SERIAL ON LABELS slow)
  find_program(PYTHON3_EXE python3 REQUIRED)
  # the CAN path on a real kernel CAN stack (label vcan: ./maglev test runs these in a qemu
  # guest with vcan, tools/can-vm.sh; the host suites leave them out with -LE vcan)
  add_executable(test_socketcan test/vm/test_socketcan.c test/unit/testlib.c)
  target_include_directories(test_socketcan PRIVATE test/unit)
  target_compile_options(test_socketcan PRIVATE ${MAGLEV_WARNINGS})
  target_compile_definitions(test_socketcan PRIVATE MAGLEV_SOURCE_DIR="${MAGLEV_TEST_DATA}")
  target_link_libraries(test_socketcan PRIVATE maglev_app maglev_urdf maglev_core)
  set_target_properties(test_socketcan PROPERTIES LINKER_LANGUAGE CXX)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS test/vm/test_socketcan.c)
  file(STRINGS test/vm/test_socketcan.c cases REGEX "^TEST\\(([a-z0-9_]+)\\)")
  foreach(c ${cases})
    string(REGEX REPLACE "^TEST\\(([a-z0-9_]+)\\).*" "\\1" name "${c}")
    add_test(NAME vcan.${name} COMMAND test_socketcan ${name})
    set_tests_properties(vcan.${name} PROPERTIES TIMEOUT 120 LABELS vcan RUN_SERIAL ON)
  endforeach()
  # hardware in the loop: maglev_headless on the socketcan backend and maglev_rig_emulator,
  # two processes over vcan0 (test/vm/hil_test.py)
  foreach(name closed_loop_levitation_for_10_s watchdog_lands_when_the_server_is_killed
      malformed_frames_from_cansend_change_nothing candump_capture_decodes_with_the_dbc
      faults_on_the_can_path_end_safely calibrate_a_deviated_rig_over_can)
    add_test(NAME vcan.hil.${name} COMMAND ${PYTHON3_EXE}
      ${CMAKE_CURRENT_SOURCE_DIR}/test/vm/hil_test.py ${name}
      $<TARGET_FILE:maglev_headless> $<TARGET_FILE:maglev_rig_emulator> ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(vcan.hil.${name} PROPERTIES TIMEOUT 1200 LABELS vcan RUN_SERIAL ON)
  endforeach()
  # the node on the socketcan backend, launched (needs the catkin workspace of ./maglev)
  set(MAGLEV_WS "${CMAKE_CURRENT_SOURCE_DIR}/build/.ws" CACHE PATH
    "the catkin workspace the vcan launch tests use")
  foreach(name rig_launch_bad_interface hil_launch)
    add_test(NAME vcan.ros.${name} COMMAND ${PYTHON3_EXE}
      ${CMAKE_CURRENT_SOURCE_DIR}/test/vm/hil_launch_test.py ${name} ${MAGLEV_WS})
    set_tests_properties(vcan.ros.${name} PROPERTIES TIMEOUT 1500 LABELS vcan RUN_SERIAL ON)
  endforeach()
  # libFuzzer (clang only): the CAN decoders, a short run against the committed corpus
  # (the long runs: docs/reliability.md)
  if(CMAKE_C_COMPILER_ID MATCHES "Clang" AND NOT MAGLEV_TSAN)
    add_executable(fuzz_can_decode test/fuzz/fuzz_can_decode.c src/proto/can_proto.c)
    target_include_directories(fuzz_can_decode PRIVATE include)
    target_compile_options(fuzz_can_decode PRIVATE ${MAGLEV_WARNINGS} -g
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(fuzz_can_decode PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_can_decode PRIVATE m)
    add_test(NAME fuzz.can_decoders_short_run COMMAND sh -c
      "mkdir -p fuzz-corpus && exec ./fuzz_can_decode -max_total_time=20 -print_final_stats=1 fuzz-corpus ${CMAKE_CURRENT_SOURCE_DIR}/test/fuzz/corpus/can_decode"
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(fuzz.can_decoders_short_run PROPERTIES TIMEOUT 120 LABELS fuzz)
    # parameter loading: YAML text through the store into every configuration table
    add_executable(fuzz_params test/fuzz/fuzz_params.c src/core/params.c
      src/core/params_yaml.c src/core/common.c src/app/node_params.c)
    target_include_directories(fuzz_params PRIVATE include)
    target_compile_options(fuzz_params PRIVATE ${MAGLEV_WARNINGS} -g
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(fuzz_params PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_params PRIVATE maglev_core PkgConfig::YAML m)
    # the URDF to rig conversion: urdfdom, then rig_build with the package's parameters
    add_executable(fuzz_urdf test/fuzz/fuzz_urdf.cpp src/urdf/rig_urdf.cpp src/core/rig.c
      src/core/linalg.c src/core/common.c src/core/params.c src/core/params_yaml.c)
    target_include_directories(fuzz_urdf PRIVATE include)
    target_include_directories(fuzz_urdf SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
    target_compile_definitions(fuzz_urdf PRIVATE MAGLEV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    target_compile_options(fuzz_urdf PRIVATE ${MAGLEV_WARNINGS} -g
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(fuzz_urdf PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_urdf PRIVATE ${urdfdom_LIBRARIES} maglev_core PkgConfig::YAML m)
    # (urdfdom leaks a few kB of its own on some malformed descriptions, a shared_ptr cycle
    # in its parse: not this package's memory, and the node parses once, at start-up; the
    # URDF run leaves leak detection to the other targets)
    # goal validation: the node's checks of every goal, before and after tf2
    add_executable(fuzz_goal test/fuzz/fuzz_goal.c src/core/ctl_goal.c src/core/params.c
      src/core/common.c src/core/linalg.c)
    target_include_directories(fuzz_goal PRIVATE include)
    target_compile_options(fuzz_goal PRIVATE ${MAGLEV_WARNINGS} -g
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(fuzz_goal PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_goal PRIVATE maglev_core m)
    # goal sequences, values and timing together, into the trajectory module
    add_executable(fuzz_goal_seq test/fuzz/fuzz_goal_seq.c src/core/traj.c)
    target_include_directories(fuzz_goal_seq PRIVATE include)
    target_compile_options(fuzz_goal_seq PRIVATE ${MAGLEV_WARNINGS} -g
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(fuzz_goal_seq PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_goal_seq PRIVATE m)
    set(FUZZ_OPTS_goal_seq "")
    set(FUZZ_ENV_goal_seq "")
    set(FUZZ_OPTS_params "")
    set(FUZZ_OPTS_urdf "-detect_leaks=0")
    set(FUZZ_OPTS_goal "")
    # urdfdom's own leaks on malformed descriptions (docs/reliability.md): -detect_leaks=0
    # stops libFuzzer's check per input, ASAN_OPTIONS the sanitizer's own at exit (which
    # the grown corpus reaches in every run)
    set(FUZZ_ENV_params "")
    set(FUZZ_ENV_urdf "env ASAN_OPTIONS=detect_leaks=0")
    set(FUZZ_ENV_goal "")
    foreach(f params urdf goal goal_seq)
      add_test(NAME fuzz.${f}_short_run COMMAND sh -c
        "mkdir -p fuzz-corpus-${f} && exec ${FUZZ_ENV_${f}} ./fuzz_${f} -max_total_time=20 -max_len=65536 ${FUZZ_OPTS_${f}} -print_final_stats=1 fuzz-corpus-${f} ${CMAKE_CURRENT_SOURCE_DIR}/test/fuzz/corpus/${f}"
        WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(fuzz.${f}_short_run PROPERTIES TIMEOUT 120 LABELS fuzz)
    endforeach()
  endif()
  # the URDF is generated by tools/make_urdf.py and must pass urdfdom's own checker
  find_program(PYTHON3_EXE python3 REQUIRED)
  add_test(NAME urdf.generated_file_is_up_to_date
    COMMAND ${PYTHON3_EXE} tools/make_urdf.py --check
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  find_program(CHECK_URDF_EXE check_urdf)
  if(NOT CHECK_URDF_EXE)
    set(CHECK_URDF_EXE sh -c "echo 'check_urdf not installed (liburdfdom-tools)'; exit 1" --)
  endif()
  add_test(NAME urdf.check_urdf COMMAND ${CHECK_URDF_EXE} urdf/maglev.urdf
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # the model tool runs on the package's rig and reports Earnshaw's zero for the field model
  add_test(NAME tools.maglev_model_reports_the_paper_and_field_models
    COMMAND maglev_model ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(tools.maglev_model_reports_the_paper_and_field_models PROPERTIES
    PASS_REGULAR_EXPRESSION "field model +-?[0-9.]+e-0[5-9]" TIMEOUT 300)
  # the DBC file and the message reference are what the CAN message table gives
  add_test(NAME can.dbc_file_matches_the_message_table
    COMMAND maglev_can_dbc dbc --check ${CMAKE_CURRENT_SOURCE_DIR}/config/maglev.dbc)
  add_test(NAME can.message_reference_matches_the_message_table
    COMMAND maglev_can_dbc markdown --check ${CMAKE_CURRENT_SOURCE_DIR}/docs/can-messages.md)
  # catkin_lint finds no error in the package (rosdep's online rules are not needed)
  find_program(CATKIN_LINT_EXE catkin_lint)
  if(NOT CATKIN_LINT_EXE)
    set(CATKIN_LINT_EXE sh -c "echo 'catkin_lint not installed (catkin-lint)'; exit 1" --)
  endif()
  # the tools refuse what they cannot apply: unknown keys, other tables' keys, values
  add_test(NAME tools.set_and_numbers_refuse_what_they_cannot_apply COMMAND sh
    ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_set_refusals.sh ${CMAKE_CURRENT_BINARY_DIR})
  # every program the tests and tools call is in ./maglev's install lists (a fresh machine
  # has nothing else)
  add_test(NAME tools.every_program_the_tests_call_is_installed COMMAND ${PYTHON3_EXE}
    ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_programs.py ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME tools.catkin_lint_finds_no_error COMMAND ${CATKIN_LINT_EXE} --color never --offline
    ${CMAKE_CURRENT_SOURCE_DIR})
  # dynamic_reconfigure's ranges are the core's safe bounds
  add_test(NAME tools.reconfigure_ranges_are_the_cores_safe_bounds
    COMMAND ${PYTHON3_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_reconfigure_bounds.py
      ${CMAKE_CURRENT_SOURCE_DIR})
  # a plug-in builds outside the tree, against the headers alone
  add_test(NAME tools.the_example_plugin_builds_out_of_tree
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_plugin_out_of_tree.sh
      ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  # the cycle's objects call no allocator, lock or blocking I/O (by their symbols)
  add_test(NAME rt.cycle_objects_call_no_allocator_lock_or_io
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_cycle_symbols.sh
      "$<TARGET_OBJECTS:maglev_core>")
  # every launch file, rostest, package.xml and the URDF is well-formed XML (roslaunch
  # would find out only when launching it)
  add_test(NAME tools.xml_files_are_well_formed COMMAND ${PYTHON3_EXE}
    ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_xml.py ${CMAKE_CURRENT_SOURCE_DIR})
  # the command-line tools' conventions: --help, --version, options (test/tools/cli_tests.cmake)
  include(test/tools/cli_tests.cmake OPTIONAL)
  # the layers depend one way (core <- hw <- app): by the includes, and by the calls
  # between the objects (no two files call each other in a loop)
  add_test(NAME layers.core_reaches_no_backend_or_app_and_no_calls_loop
    COMMAND ${PYTHON3_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_layers.py
      ${CMAKE_CURRENT_SOURCE_DIR} "$<TARGET_OBJECTS:maglev_core>" "$<TARGET_OBJECTS:maglev_app>")
  # with --out: Figs. 5-8 and 10 as CSV + PNG (gnuplot), Table 3 from the free vibration
  add_test(NAME tools.maglev_model_writes_the_figures
    COMMAND ${PYTHON3_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_model_figures.py
      $<TARGET_FILE:maglev_model> ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(tools.maglev_model_writes_the_figures PROPERTIES TIMEOUT 600)
  # the calibration tool from outside: a deviated rig's file, bad usage, a Ctrl-C's landing
  add_test(NAME tools.calibrate_a_deviated_rig
    COMMAND ${PYTHON3_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_calibrate.py
      $<TARGET_FILE:maglev_calibrate> ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(tools.calibrate_a_deviated_rig PROPERTIES TIMEOUT 300 LABELS slow)
  # a restart remembers the coils' heat (app/heat_memory.h)
  add_test(NAME tools.headless_remembers_the_coils_heat
    COMMAND ${PYTHON3_EXE} ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_heat_memory.py
      $<TARGET_FILE:maglev_headless> ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(tools.headless_remembers_the_coils_heat PROPERTIES TIMEOUT 300)
endif()

if(MAGLEV_CORE_ONLY)
  return()
endif()

# ---- the ROS 1 node (catkin; the package's messages and catkin_package() came first) ----
add_executable(maglev_node src/node/main.cpp src/node/convert.cpp src/node/master.cpp
  src/node/services.cpp src/node/publish.cpp src/node/markers.cpp
  src/node/names.cpp src/node/reconfigure_server.cpp src/node/controllers.cpp)
target_include_directories(maglev_node PRIVATE include src/node ${catkin_INCLUDE_DIRS})
target_compile_options(maglev_node PRIVATE ${MAGLEV_WARNINGS} -Wno-deprecated-copy)
target_link_libraries(maglev_node maglev_app maglev_urdf maglev_core ${catkin_LIBRARIES})
add_dependencies(maglev_node ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg
  ${catkin_EXPORTED_TARGETS})

# the tools: where rosrun looks too
set_target_properties(maglev_model maglev_rig_emulator maglev_headless maglev_rec2csv
  maglev_freevib maglev_calibrate PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
# the package's plug-ins beside the node, where a bare ~controller_plugin name is looked up
set_target_properties(maglev_example_pid PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS maglev_example_pid LIBRARY DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS maglev_node maglev_model maglev_rig_emulator maglev_headless maglev_rec2csv
  maglev_freevib maglev_calibrate maglev_can_dbc maglev_bench_cycle maglev_bench_plant maglev_bench_control maglev_bench_field
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch rviz urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# the C headers: what a controller plug-in builds against (docs/controllers.md)
install(DIRECTORY include/maglev DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
catkin_install_python(PROGRAMS scripts/freevib scripts/maglev_rviz DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# (catkin_lint) the developer's scripts (./maglev, tools/*) run from the source tree and the
# fuzz target is a test (catkin_lint's one warning): none belongs in an installed package
#catkin_lint: ignore uninstalled_script

# rostest is a test dependency: without it the bench still builds (./maglev run installs
# only what it needs), and ./maglev test counts every .test file without a result as failed.
if(CATKIN_ENABLE_TESTING)
  find_package(rostest QUIET)
endif()
if(CATKIN_ENABLE_TESTING AND rostest_FOUND)
  add_rostest(test/ros/bench_tf.test)
  add_rostest(test/ros/bench_goal.test)
  add_rostest(test/ros/bench_bad_goals.test)
  add_rostest(test/ros/bench_state_rate.test)
  add_rostest(test/ros/bench_services.test)
  add_rostest(test/ros/bench_paper_goal.test)
  add_rostest(test/ros/bench_move_to.test)
  add_rostest(test/ros/bench_plugin.test)
  add_rostest(test/ros/bench_switch.test)
  add_rostest(test/ros/bench_external.test)
  add_rostest(test/ros/bench_diagnostics.test)
  add_rostest(test/ros/bench_record.test)
  add_rostest(test/ros/bench_markers.test)
  add_rostest(test/ros/bench_reconfigure.test)
  add_rostest(test/ros/bench_bad_params.test)
  add_rostest(test/ros/bench_calibration.test)
  add_rostest(test/ros/bench_heat_memory.test)
  add_rostest(test/ros/bench_rosbag.test)
  add_rostest(test/ros/bench_replay.test)
  add_rostest(test/ros/bench_rviz.test)
  add_rostest(test/ros/bench_two_benches.test)
  add_rostest(test/ros/bench_remote_client.test)
  add_rostest(test/ros/bench_freevib.test)
  add_rostest(test/ros/bench_python_client.test)
  add_rostest(test/ros/bench_freevib_field.test)
  add_rostest(test/ros/bench_service_modes.test)
  add_rostest(test/ros/bench_bad_input.test)
  add_rostest(test/ros/bench_goal_flood.test)
  add_rostest(test/ros/bench_master_restart.test)
  add_rostest(test/ros/bench_hostile_client.test)
  add_rostest(test/ros/bench_time_and_shutdown.test)
elseif(CATKIN_ENABLE_TESTING)
  message(STATUS "rostest is not installed: the rostests are not built")
endif()
