find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.12 CONFIG REQUIRED)

# pip builds every install in a new isolated environment, so pybind11's headers
# sit under a new temporary path each time, and with them every compile line:
# the persistent build folder (build/{wheel_tag}) was compiled anew by each
# `pip install .`. A copy of the headers in the build folder, rewritten only
# where a header's content changed (configure_file), keeps the compile lines
# and the headers' times, so that an install with nothing changed compiles
# nothing.
get_target_property(_rf_pybind11_include pybind11::pybind11_headers INTERFACE_INCLUDE_DIRECTORIES)
set(_rf_pybind11_copy "${CMAKE_BINARY_DIR}/pybind11-include")
foreach(_rf_dir IN LISTS _rf_pybind11_include)
  file(GLOB_RECURSE _rf_headers RELATIVE "${_rf_dir}" "${_rf_dir}/pybind11/*")
  foreach(_rf_header IN LISTS _rf_headers)
    configure_file("${_rf_dir}/${_rf_header}" "${_rf_pybind11_copy}/${_rf_header}" COPYONLY)
  endforeach()
endforeach()
set_target_properties(pybind11::pybind11_headers PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_rf_pybind11_copy}")

# The Eigen fits take about half the compile time; they build as one unity
# translation unit and the other bindings as another, one per core of a small
# machine. Parsing pybind11 and Eigen once per group instead of once per file
# halves `pip install .` on 2 cores. The files of a group share one anonymous
# namespace, so each file's helpers need names of their own: a clash is a
# compile error or, between overloads, a silent change of callee.
set(_rf_fit_bindings bind_fit.cpp bind_trajectory.cpp)
set(_rf_other_bindings
    module.cpp
    common.cpp
    fork_safe_mutex.cpp
    bind_box.cpp
    bind_frames.cpp
    bind_camera.cpp
    bind_ranging.cpp
    bind_polar.cpp
    bind_scan.cpp
    bind_box_depth.cpp
    bind_metrics.cpp
    bind_assignment.cpp
    bind_tracker.cpp
    bind_frame.cpp)
pybind11_add_module(_core MODULE ${_rf_other_bindings} ${_rf_fit_bindings})
if(NOT CMAKE_VERSION VERSION_LESS 3.18)
  set_target_properties(_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(${_rf_fit_bindings} PROPERTIES UNITY_GROUP eigen_fits)
  set_source_files_properties(${_rf_other_bindings} PROPERTIES UNITY_GROUP bindings)
endif()
# The engine (src/): thread pool, batch scheduler and the kernels per instruction set.
target_link_libraries(_core PRIVATE rangefuse::rangefuse rangefuse_engine)
target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math -Wall -Wextra>)

# wheel.install-dir = "rangefuse": this lands next to python/rangefuse/__init__.py.
install(TARGETS _core LIBRARY DESTINATION .)
