find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.12 CONFIG REQUIRED)

pybind11_add_module(_core MODULE module.cpp common.cpp thread_pool.cpp bind_box.cpp bind_frames.cpp bind_camera.cpp bind_ranging.cpp
                    bind_polar.cpp bind_scan.cpp bind_box_depth.cpp
                    bind_fit.cpp bind_trajectory.cpp bind_metrics.cpp bind_assignment.cpp)
find_package(Threads REQUIRED)
target_link_libraries(_core PRIVATE rangefuse::rangefuse Threads::Threads)
# FP exceptions are never inspected, so comparisons may be evaluated without
# branches; this lets the pixel loops of box_depth vectorise. Results are unchanged.
target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math>)
target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# wheel.install-dir = "rangefuse": this lands next to python/rangefuse/__init__.py.
install(TARGETS _core LIBRARY DESTINATION .)
