find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.12 CONFIG REQUIRED)

pybind11_add_module(_core MODULE module.cpp common.cpp bind_box.cpp bind_frames.cpp bind_camera.cpp bind_ranging.cpp
                    bind_polar.cpp bind_scan.cpp bind_box_depth.cpp bind_fit.cpp bind_trajectory.cpp bind_metrics.cpp
                    bind_assignment.cpp bind_tracker.cpp bind_frame.cpp)
# The engine (src/): thread pool, batch scheduler and the kernels per instruction set.
target_link_libraries(_core PRIVATE rangefuse::rangefuse rangefuse_engine)
target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math -Wall -Wextra>)

# wheel.install-dir = "rangefuse": this lands next to python/rangefuse/__init__.py.
install(TARGETS _core LIBRARY DESTINATION .)
