# The benchmarks are Python scripts that time rangefuse against the numpy code
# users write, in the same run. `cmake --build <dir> --target bench` runs them
# against the installed package (pip install . first).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter)
add_custom_target(bench COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_geometry.py
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} USES_TERMINAL)
