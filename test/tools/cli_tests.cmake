# The command-line programs' conventions (test/tools/check_cli.py, src/tools/cli.h), one
# CTest per program: --help lists every option of its table with its default and exits 0,
# --version prints package.xml's version, a bad option or value exits 2, roslaunch's
# NAME:=VALUE arguments are skipped, and maglev_model --out makes a missing nested directory
# (about 10 s for maglev_model, well under a second for each of the others). Included by
# CMakeLists.txt inside its BUILD_TESTING AND MAGLEV_CORE_ONLY block (PYTHON3_EXE is found).
foreach(p maglev_model maglev_can_dbc maglev_headless maglev_rec2csv maglev_freevib
    maglev_faults maglev_goal_streams maglev_rig_emulator maglev_bench_cycle maglev_bench_plant
    maglev_bench_control maglev_bench_soak maglev_bench_field)
  add_test(NAME tools.cli_conventions.${p} COMMAND ${PYTHON3_EXE}
    ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/check_cli.py ${CMAKE_CURRENT_SOURCE_DIR} ${p}
    $<TARGET_FILE:${p}>)
  set_tests_properties(tools.cli_conventions.${p} PROPERTIES TIMEOUT 120)
endforeach()
