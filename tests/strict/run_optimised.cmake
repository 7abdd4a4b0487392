# cmake -DCXX=... -DINCLUDE_DIR=... -DSOURCE=... -DWORK_DIR=... -DLEVELS="-O2|-O3|-Os" -P run_optimised.cmake
# Builds SOURCE natively at each optimisation level of LEVELS (as a Release or
# firmware build compiles it, without the tests' sanitizers) and runs it; fails
# when a build fails or a run exits non-zero, with its output.
string(REPLACE "|" ";" LEVELS "${LEVELS}")
file(MAKE_DIRECTORY ${WORK_DIR})
foreach(level IN LISTS LEVELS)
  set(program ${WORK_DIR}/program${level})
  execute_process(COMMAND ${CXX} -std=c++17 ${level} -DNDEBUG -fno-exceptions -fno-rtti -I${INCLUDE_DIR} ${SOURCE}
                          -o ${program}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${CXX} ${level} build of ${SOURCE} failed:\n${err}")
  endif()
  execute_process(COMMAND ${program} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${SOURCE} built with ${level} exited ${rc}:\n${out}${err}")
  endif()
  message(STATUS "${level}: ${out}")
endforeach()
