# The benchmarks are Python scripts that time rangefuse against the numpy, scipy
# and OpenCV code users write, in the same run. `cmake --build <dir> --target bench`
# runs them against the installed package (pip install . first), as `make bench` does.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
file(GLOB _rf_benchmarks CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.py")
set(_rf_bench_commands)
foreach(script IN LISTS _rf_benchmarks)
  list(APPEND _rf_bench_commands COMMAND ${Python_EXECUTABLE} ${script})
endforeach()
add_custom_target(bench ${_rf_bench_commands} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} USES_TERMINAL)
