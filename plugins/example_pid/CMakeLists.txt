# A controller plug-in built on its own, outside the bench's source tree: copy this
# directory, rename the target (maglev_<name>.so: the bench finds a bare name beside its
# programs; any other path is given whole), and point MAGLEV_INCLUDE_DIR at the bench's
# headers (the source tree's include/, or an installed prefix's include/).
#   cmake -S . -B build -DMAGLEV_INCLUDE_DIR=/path/to/maglev_bench/include
#   cmake --build build
#   roslaunch maglev_bench bench.launch controller_plugin:=$PWD/build/maglev_example_pid.so
cmake_minimum_required(VERSION 3.16)
project(maglev_example_pid C)

set(MAGLEV_INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../include" CACHE PATH
  "the maglev_bench headers (the directory holding maglev/ctl_plugin.h)")
if(NOT EXISTS "${MAGLEV_INCLUDE_DIR}/maglev/ctl_plugin.h")
  message(FATAL_ERROR "no maglev/ctl_plugin.h in MAGLEV_INCLUDE_DIR=${MAGLEV_INCLUDE_DIR}")
endif()

add_library(maglev_example_pid MODULE example_pid.c)
target_include_directories(maglev_example_pid PRIVATE "${MAGLEV_INCLUDE_DIR}")
target_compile_options(maglev_example_pid PRIVATE -std=c11 -Wall -Wextra)
target_link_libraries(maglev_example_pid PRIVATE m)
# only the entry point is exported (CTL_PLUGIN_EXPORT); no "lib" prefix
set_target_properties(maglev_example_pid PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
