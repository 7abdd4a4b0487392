# cmake -DCXX=... -DINCLUDE_DIR=... -DSOURCE=... -DWORK_DIR=... -DLEVELS="-O2|-O3|-Os" -P run_optimised.cmake
# Builds SOURCE natively at each optimisation level of LEVELS (as a Release or
# firmware build compiles it, without the tests' sanitizers) and runs it; fails
# when a build fails or a run exits non-zero, with its output.
include(${CMAKE_CURRENT_LIST_DIR}/../run_command.cmake)
string(REPLACE "|" ";" LEVELS "${LEVELS}")
file(MAKE_DIRECTORY ${WORK_DIR})
foreach(level IN LISTS LEVELS)
  set(program ${WORK_DIR}/program${level})
  run(${CXX} -std=c++17 ${level} -DNDEBUG -fno-exceptions -fno-rtti -I${INCLUDE_DIR} ${SOURCE} -o ${program})
  run(${program})
endforeach()
