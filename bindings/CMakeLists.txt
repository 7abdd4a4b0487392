find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.12 CONFIG REQUIRED)

pybind11_add_module(_core MODULE module.cpp common.cpp thread_pool.cpp bind_box.cpp bind_frames.cpp bind_camera.cpp bind_ranging.cpp
                    bind_polar.cpp bind_scan.cpp bind_box_depth.cpp box_depth_isa.cpp
                    bind_fit.cpp bind_trajectory.cpp bind_metrics.cpp bind_assignment.cpp bind_tracker.cpp bind_frame.cpp)
find_package(Threads REQUIRED)
target_link_libraries(_core PRIVATE rangefuse::rangefuse Threads::Threads)
# FP exceptions are never inspected, so comparisons may be evaluated without
# branches; this lets the pixel loops of box_depth vectorise. Results are unchanged.
target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math>)
target_compile_options(_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# box_depth's kernels, once per instruction set (box_depth_kernels.hpp): the
# portable build everywhere; on x86-64 also AVX2 and AVX-512 builds, of which
# box_depth_isa.cpp picks the widest the CPU runs. The module itself stays
# portable: only these objects carry the wider instructions. No FMA contraction:
# every build rounds as the portable one does (numpy's percentile formula, sums).
set(_rf_isas baseline)
set(_rf_isa_flags_baseline "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  list(APPEND _rf_isas avx2 avx512)
  set(_rf_isa_flags_avx2 -mavx2 -mfma -mbmi -mbmi2 -mpopcnt)
  set(_rf_isa_flags_avx512 ${_rf_isa_flags_avx2} -mavx512f -mavx512bw -mavx512vl -mavx512dq)
  target_compile_definitions(_core PRIVATE RANGEFUSE_X86_KERNELS)
endif()
foreach(_rf_isa IN LISTS _rf_isas)
  add_library(_rf_box_depth_${_rf_isa} OBJECT box_depth_kernels.cpp)
  target_link_libraries(_rf_box_depth_${_rf_isa} PRIVATE rangefuse::core)
  set_target_properties(_rf_box_depth_${_rf_isa} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
  target_compile_definitions(_rf_box_depth_${_rf_isa} PRIVATE RANGEFUSE_KERNEL_ISA=${_rf_isa})
  target_compile_options(_rf_box_depth_${_rf_isa} PRIVATE ${_rf_isa_flags_${_rf_isa}}
                         $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math -ffp-contract=off -Wall -Wextra>)
  target_sources(_core PRIVATE $<TARGET_OBJECTS:_rf_box_depth_${_rf_isa}>)
endforeach()

# wheel.install-dir = "rangefuse": this lands next to python/rangefuse/__init__.py.
install(TARGETS _core LIBRARY DESTINATION .)
