# cmake -DCXX=... -DFLAGS="a|b" -DINCLUDE_DIR=... -DEIGEN_DIR=... -DSOURCES="a|b" -P compile_check.cmake
# Compiles each source with CXX and FLAGS (both lists split on |); fails on the
# first source that does not compile, with the compiler's messages.
string(REPLACE "|" ";" flags "${FLAGS}")
string(REPLACE "|" ";" SOURCES "${SOURCES}")
foreach(source IN LISTS SOURCES)
  execute_process(COMMAND ${CXX} ${flags} -I${INCLUDE_DIR} -isystem ${EIGEN_DIR} ${source}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${CXX} ${flags} compile of ${source} failed:\n${err}")
  endif()
endforeach()
list(LENGTH SOURCES count)
message(STATUS "${CXX} ${flags}: compile clean for ${count} sources")
