# C++ tests: Catch2 (v2 on Debian 12, v3 on Debian 13), strict header checks,
# the Cortex-M4 cross-compile and a find_package consumer of an install.
find_package(Catch2 REQUIRED)
list(APPEND CMAKE_MODULE_PATH "${Catch2_DIR}")  # Catch.cmake sits beside the v2 and v3 configs
include(CTest)

set(RANGEFUSE_STRICT_FLAGS -Wall -Wextra -Wpedantic -Werror -Wconversion -Wshadow)

add_executable(rangefuse_tests cpp/test_box.cpp cpp/test_camera.cpp cpp/test_ranging.cpp cpp/test_scan.cpp cpp/test_box_depth.cpp cpp/test_fit.cpp
                               cpp/test_partition.cpp cpp/test_distortion.cpp cpp/test_assignment.cpp cpp/test_tracker.cpp cpp/test_fusion.cpp cpp/test_thread_pool.cpp cpp/test_box_depth_batch.cpp cpp/test_rangers.cpp cpp/test_frame.cpp
                               cpp/test_frame_engine.cpp)
find_package(Threads REQUIRED)
target_compile_options(rangefuse_tests PRIVATE -Wall -Wextra -Wpedantic -Werror)
option(RANGEFUSE_SANITIZE "Build the C++ tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(_rf_sanitize "")
if(RANGEFUSE_SANITIZE)
  set(_rf_sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(rangefuse_tests PRIVATE ${_rf_sanitize})
  target_link_options(rangefuse_tests PRIVATE ${_rf_sanitize})
endif()
# The engine (src/) with the tests' sanitizers.
rangefuse_add_engine(rangefuse_engine_tests ${_rf_sanitize})
target_link_libraries(rangefuse_tests PRIVATE rangefuse::rangefuse rangefuse_engine_tests Catch2::Catch2WithMain)
include(Catch)
# Catch2 v2's discovery splits a test name at ';' into tests that match
# nothing and pass without running: refuse such names.
file(GLOB _rf_catch_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cpp")
foreach(source IN LISTS _rf_catch_sources)
  file(STRINGS "${source}" _rf_semicolon_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(_rf_semicolon_names)
    message(FATAL_ERROR "${source}: a TEST_CASE name holds ';', which ctest would split: ${_rf_semicolon_names}")
  endif()
endforeach()
catch_discover_tests(rangefuse_tests TEST_PREFIX "cpp: ")

# Every core header compiles on its own, strictly, without exceptions or RTTI.
set(_rf_core_headers config status point box distortion frames camera ranging polar scan image_view box_depth metrics poly_accumulator fit trajectory
                      detail/partition detail/assignment tracker uncertainty fusion rangers mount_fit
                      version rangefuse)
foreach(header IN LISTS _rf_core_headers)
  set(_tu "${CMAKE_CURRENT_BINARY_DIR}/header_check/${header}.cpp")
  file(WRITE "${_tu}.in" "#include \"rangefuse/${header}.hpp\"\n#include \"rangefuse/${header}.hpp\"\n")
  configure_file("${_tu}.in" "${_tu}" COPYONLY)
  list(APPEND _rf_header_tus "${_tu}")
endforeach()
add_library(rangefuse_header_check OBJECT ${_rf_header_tus} firmware/instantiate.cpp strict/instantiate_eigen_layer.cpp)
target_link_libraries(rangefuse_header_check PRIVATE rangefuse::rangefuse)
target_compile_options(rangefuse_header_check PRIVATE ${RANGEFUSE_STRICT_FLAGS} -fno-exceptions -fno-rtti)

add_subdirectory(firmware)

# The examples and the float instantiations compile at -O3 with -Werror, as a
# Release build of the examples compiles them: the warnings that need the
# optimiser's flow analysis (-Warray-bounds, -Wmaybe-uninitialized) appear
# only there, not in the -fsyntax-only strict check below.
get_target_property(_rf_eigen_include_dirs Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
list(GET _rf_eigen_include_dirs 0 _rf_eigen_include_dir)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/optimised_check)
string(JOIN "|" _rf_optimised_list ${PROJECT_SOURCE_DIR}/examples/firmware_pipeline.cpp
       ${PROJECT_SOURCE_DIR}/examples/locate_people.cpp ${CMAKE_CURRENT_SOURCE_DIR}/firmware/instantiate.cpp)
string(JOIN "|" _rf_optimised_flags -std=c++17 -O3 -DNDEBUG -Wall -Wextra -Werror -fno-exceptions -fno-rtti -c -o
       ${CMAKE_CURRENT_BINARY_DIR}/optimised_check/check.o)
add_test(NAME optimised_examples_werror
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} "-DFLAGS=${_rf_optimised_flags}"
                 -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DEIGEN_DIR=${_rf_eigen_include_dir}
                 "-DSOURCES=${_rf_optimised_list}" -P ${CMAKE_CURRENT_SOURCE_DIR}/strict/compile_check.cmake)

# The firmware example built and run natively at -O2, -O3 and -Os, as users
# build it (the tests' Debug build with sanitizers can hide what the optimiser
# changes).
add_test(NAME optimised_firmware_pipeline_runs
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
                 -DSOURCE=${PROJECT_SOURCE_DIR}/examples/firmware_pipeline.cpp
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/optimised_run "-DLEVELS=-O2|-O3|-Os"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/strict/run_optimised.cmake)

add_test(NAME consumer_find_package
         COMMAND ${CMAKE_COMMAND} -DRANGEFUSE_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)

# libFuzzer needs clang; the harness runs for RANGEFUSE_FUZZ_SECONDS in ctest.
set(RANGEFUSE_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzzer runs under ctest")
find_program(RANGEFUSE_CLANGXX NAMES clang++ clang++-19 clang++-16 clang++-14)
if(RANGEFUSE_CLANGXX)
  get_target_property(_rf_eigen_dirs Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  list(GET _rf_eigen_dirs 0 _rf_eigen_dir)
  set(_rf_strict_sources ${_rf_header_tus} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/instantiate.cpp
                         ${CMAKE_CURRENT_SOURCE_DIR}/strict/instantiate_eigen_layer.cpp)
  string(REPLACE ";" "|" _rf_strict_list "${_rf_strict_sources}")  # compile_check.cmake splits on |
  # clang's -Wconversion includes sign conversion, and -Wall warns on bitwise bool operations.
  string(JOIN "|" _rf_strict_flags -std=c++17 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror -fno-exceptions
         -fno-rtti -fsyntax-only)
  add_test(NAME strict_clang_headers
           COMMAND ${CMAKE_COMMAND} -DCXX=${RANGEFUSE_CLANGXX} "-DFLAGS=${_rf_strict_flags}"
                   -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DEIGEN_DIR=${_rf_eigen_dir}
                   "-DSOURCES=${_rf_strict_list}" -P ${CMAKE_CURRENT_SOURCE_DIR}/strict/compile_check.cmake)
  add_test(NAME fuzz_box_depth
           COMMAND ${CMAKE_COMMAND} -DCLANGXX=${RANGEFUSE_CLANGXX} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_box_depth.cpp
                   -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz
                   -DSECONDS=${RANGEFUSE_FUZZ_SECONDS} -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.cmake)
  set_tests_properties(fuzz_box_depth PROPERTIES TIMEOUT 600)
  # One harness per core header with a state or a solver of its own.
  foreach(_rf_target IN ITEMS distortion tracker assignment fusion frame)
    add_test(NAME fuzz_${_rf_target}
             COMMAND ${CMAKE_COMMAND} -DCLANGXX=${RANGEFUSE_CLANGXX}
                     -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${_rf_target}.cpp
                     -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz_${_rf_target}
                     -DSECONDS=${RANGEFUSE_FUZZ_SECONDS} -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.cmake)
    set_tests_properties(fuzz_${_rf_target} PROPERTIES TIMEOUT 600)
  endforeach()
  # The AVX2 and AVX-512 kernels (compress-store partitions) where this CPU runs them.
  if(EXISTS /proc/cpuinfo AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    file(READ /proc/cpuinfo _rf_cpuinfo)
    set(_rf_fuzz_isas "")
    foreach(_rf_isa IN LISTS RANGEFUSE_ISAS)  # cmake/rangefuse_isa.cmake: the kernels' one list of features
      set(_rf_runs ON)
      set(_rf_fuzz_flags_${_rf_isa} "")
      foreach(_rf_feature IN LISTS RANGEFUSE_ISA_FEATURES_${_rf_isa})
        string(REPLACE "bmi" "bmi1" _rf_cpu_flag "${_rf_feature}")  # /proc/cpuinfo spells BMI bmi1
        string(REPLACE "bmi12" "bmi2" _rf_cpu_flag "${_rf_cpu_flag}")
        if(NOT _rf_cpuinfo MATCHES " ${_rf_cpu_flag} ")
          set(_rf_runs OFF)
        endif()
        list(APPEND _rf_fuzz_flags_${_rf_isa} "-m${_rf_feature}")
      endforeach()
      string(REPLACE ";" "|" _rf_fuzz_flags_${_rf_isa} "${_rf_fuzz_flags_${_rf_isa}}")
      if(_rf_runs AND NOT _rf_isa STREQUAL "baseline")
        list(APPEND _rf_fuzz_isas ${_rf_isa})
      endif()
    endforeach()
    foreach(_rf_isa IN LISTS _rf_fuzz_isas)
      add_test(NAME fuzz_box_depth_${_rf_isa}
               COMMAND ${CMAKE_COMMAND} -DCLANGXX=${RANGEFUSE_CLANGXX}
                       -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_box_depth.cpp -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
                       -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz_${_rf_isa} -DSECONDS=${RANGEFUSE_FUZZ_SECONDS}
                       "-DISA_FLAGS=${_rf_fuzz_flags_${_rf_isa}}" -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.cmake)
      set_tests_properties(fuzz_box_depth_${_rf_isa} PROPERTIES TIMEOUT 600)
    endforeach()
  endif()
elseif(RANGEFUSE_REQUIRE_ALL_TESTS)
  message(FATAL_ERROR "clang++ not found for the libFuzzer harness: apt-get install clang libclang-rt-dev")
else()
  message(WARNING "clang++ not found: the box_depth fuzzer is not registered")
endif()
