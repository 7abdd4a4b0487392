# cmake -DCXX=... -DINCLUDE_DIR=... -DEIGEN_DIR=... -DSOURCES="a|b" -P optimised_check.cmake
# Compiles each source at -O3 with -Wall -Wextra -Werror, as a Release build of
# the examples does: the warnings that need the optimiser's flow analysis
# (-Warray-bounds, -Wmaybe-uninitialized) appear only there, not in the
# -fsyntax-only strict check.
set(flags -std=c++17 -O3 -DNDEBUG -Wall -Wextra -Werror -fno-exceptions -fno-rtti -c -o ${WORK_DIR}/optimised_check.o)
file(MAKE_DIRECTORY ${WORK_DIR})
string(REPLACE "|" ";" SOURCES "${SOURCES}")
foreach(source IN LISTS SOURCES)
  execute_process(COMMAND ${CXX} ${flags} -I${INCLUDE_DIR} -isystem ${EIGEN_DIR} ${source}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${CXX} -O3 -Werror compile of ${source} failed:\n${err}")
  endif()
endforeach()
list(LENGTH SOURCES count)
message(STATUS "-O3 -Wall -Wextra -Werror compile clean for ${count} sources")
