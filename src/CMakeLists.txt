# The compiled engine parts that are not headers: the thread pool, box_depth's
# batch scheduler and its kernels, built once per instruction set and chosen at
# run time. The Python module links it; the C++ tests build their own copy
# (rangefuse_add_engine) with their sanitizer flags.
find_package(Threads REQUIRED)
set(RANGEFUSE_GENERATED_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated" CACHE INTERNAL "the engine's generated headers")
rangefuse_write_isa_table("${RANGEFUSE_GENERATED_DIR}/rangefuse_isas.hpp")

# A static library `name` holding the engine, compiled with the extra options ARGN.
function(rangefuse_add_engine name)
  # FP exceptions are never inspected, so comparisons may be evaluated without
  # branches; this lets the pixel loops vectorise. Results are unchanged. No FMA
  # contraction in the kernels: every build rounds as the portable one does
  # (numpy's percentile formula, sums).
  set(_rf_engine_flags $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math -Wall -Wextra>)
  add_library(${name} STATIC "${PROJECT_SOURCE_DIR}/src/thread_pool.cpp" "${PROJECT_SOURCE_DIR}/src/box_depth_batch.cpp"
                             "${PROJECT_SOURCE_DIR}/src/box_depth_isa.cpp")
  foreach(isa IN LISTS RANGEFUSE_ISAS)
    rangefuse_isa_flags(isa_flags ${isa})
    add_library(${name}_${isa} OBJECT "${PROJECT_SOURCE_DIR}/src/box_depth_kernels.cpp")
    target_link_libraries(${name}_${isa} PRIVATE rangefuse::core)
    set_target_properties(${name}_${isa} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
    target_compile_definitions(${name}_${isa} PRIVATE RANGEFUSE_KERNEL_ISA=${isa} RANGEFUSE_ISA_NAMESPACE=isa_${isa})
    target_compile_options(${name}_${isa} PRIVATE ${isa_flags} ${_rf_engine_flags}
                           $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off> ${ARGN})
    target_sources(${name} PRIVATE $<TARGET_OBJECTS:${name}_${isa}>)
  endforeach()
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden)
  target_include_directories(${name} PUBLIC "${PROJECT_SOURCE_DIR}/src" PRIVATE "${RANGEFUSE_GENERATED_DIR}")
  target_link_libraries(${name} PUBLIC rangefuse::core Threads::Threads)
  target_compile_options(${name} PRIVATE ${_rf_engine_flags} ${ARGN})
endfunction()

if(RANGEFUSE_BUILD_PYTHON)
  rangefuse_add_engine(rangefuse_engine)
endif()
