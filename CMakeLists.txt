# maglev_bench: a catkin package at the repository root whose C core also builds and
# tests with plain CMake and no ROS:
#   cmake -S . -B build/core -DMAGLEV_CORE_ONLY=ON && cmake --build build/core && ctest --test-dir build/core
cmake_minimum_required(VERSION 3.16)
project(maglev_bench C CXX)

option(MAGLEV_CORE_ONLY "Build only the C core, its tools and tests (no ROS)" OFF)
option(MAGLEV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MAGLEV_TSAN "Build with ThreadSanitizer" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

set(MAGLEV_WARNINGS -Wall -Wextra -Werror)
if(MAGLEV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MAGLEV_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
find_package(urdfdom REQUIRED)
find_package(Threads REQUIRED)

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
  src/core/mailbox.c
  src/core/loop.c
  src/core/params.c
  src/core/params_yaml.c
  src/hw/hw.c
  src/hw/hw_sim.c)
target_include_directories(maglev_core PUBLIC include)
target_compile_options(maglev_core PRIVATE ${MAGLEV_WARNINGS})
target_link_libraries(maglev_core PUBLIC PkgConfig::YAML Threads::Threads m)

# ---- URDF to rig frames (urdfdom, still no ROS) -------------------------------------
add_library(maglev_urdf STATIC src/urdf/rig_urdf.cpp)
target_include_directories(maglev_urdf PUBLIC include ${urdfdom_INCLUDE_DIRS})
target_compile_options(maglev_urdf PRIVATE ${MAGLEV_WARNINGS})
target_link_libraries(maglev_urdf PUBLIC maglev_core ${urdfdom_LIBRARIES})

# ---- C unit tests (CTest); each TEST(name) in a file is one CTest test --------------
include(CTest)
if(BUILD_TESTING)
  set(MAGLEV_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}")
  foreach(t model integrator estimator traj controller mailbox rig params)
    add_executable(test_${t} test/unit/test_${t}.c test/unit/testlib.c)
    target_compile_options(test_${t} PRIVATE ${MAGLEV_WARNINGS})
    target_compile_definitions(test_${t} PRIVATE MAGLEV_SOURCE_DIR="${MAGLEV_TEST_DATA}")
    target_link_libraries(test_${t} PRIVATE maglev_urdf maglev_core)
    set_target_properties(test_${t} PROPERTIES LINKER_LANGUAGE CXX)
    file(STRINGS test/unit/test_${t}.c cases REGEX "^TEST\\(([a-z0-9_]+)\\)")
    foreach(c ${cases})
      string(REGEX REPLACE "^TEST\\(([a-z0-9_]+)\\).*" "\\1" name "${c}")
      add_test(NAME ${t}.${name} COMMAND test_${t} ${name})
      set_tests_properties(${t}.${name} PROPERTIES TIMEOUT 300)
    endforeach()
  endforeach()
endif()

if(MAGLEV_CORE_ONLY)
  return()
endif()

# ---- the ROS 1 node (catkin) ---------------------------------------------------------
find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs geometry_msgs message_generation tf2 tf2_ros tf2_geometry_msgs)

add_message_files(FILES MaglevState.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(
  CATKIN_DEPENDS roscpp std_msgs geometry_msgs message_runtime tf2 tf2_ros tf2_geometry_msgs)

add_executable(maglev_node src/node/maglev_node.cpp src/node/ros_bridge.cpp)
target_include_directories(maglev_node PRIVATE include src/node ${catkin_INCLUDE_DIRS})
target_compile_options(maglev_node PRIVATE ${MAGLEV_WARNINGS} -Wno-deprecated-copy)
target_link_libraries(maglev_node maglev_urdf maglev_core ${catkin_LIBRARIES})
add_dependencies(maglev_node ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

install(TARGETS maglev_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch urdf config rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS tools/maglev_status.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/ros/bench_tf.test)
  add_rostest(test/ros/bench_goal.test)
  add_rostest(test/ros/bench_bad_goals.test)
  add_rostest(test/ros/bench_state_rate.test)
endif()
