# cmake -DCLANGXX=... -DINCLUDE_DIR=... -DEIGEN_DIR=... -DSOURCES="a|b" -P clang_check.cmake
# Compiles each source with clang++ and the strict flags (clang's -Wconversion
# includes sign conversion, and -Wall warns on bitwise bool operations).
set(flags -std=c++17 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror -fno-exceptions -fno-rtti -fsyntax-only)
string(REPLACE "|" ";" SOURCES "${SOURCES}")
foreach(source IN LISTS SOURCES)
  execute_process(COMMAND ${CLANGXX} ${flags} -I${INCLUDE_DIR} -isystem ${EIGEN_DIR} ${source}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "clang++ strict compile of ${source} failed:\n${err}")
  endif()
endforeach()
list(LENGTH SOURCES count)
message(STATUS "clang++ strict compile clean for ${count} sources")
