# Cross-compiles the core headers for a Cortex-M4F and checks the object file
# for heap, exception and RTTI symbols.
find_program(RANGEFUSE_ARM_CXX arm-none-eabi-g++)
find_program(RANGEFUSE_ARM_NM arm-none-eabi-nm)
if(NOT RANGEFUSE_ARM_CXX OR NOT RANGEFUSE_ARM_NM)
  if(RANGEFUSE_REQUIRE_ALL_TESTS)
    message(FATAL_ERROR "arm-none-eabi-g++ not found: apt-get install gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib")
  endif()
  message(WARNING "arm-none-eabi-g++ not found: the firmware cross-compile test is not registered")
  return()
endif()

add_test(NAME firmware_cortex_m4
         COMMAND ${CMAKE_COMMAND} -DARM_CXX=${RANGEFUSE_ARM_CXX} -DARM_NM=${RANGEFUSE_ARM_NM}
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/instantiate.cpp -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
                 -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/instantiate_cortex_m4.o
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_firmware.cmake)

# Negative control: the same check must reject code that allocates and throws.
add_test(NAME firmware_check_rejects_heap
         COMMAND ${CMAKE_COMMAND} -DARM_CXX=${RANGEFUSE_ARM_CXX} -DARM_NM=${RANGEFUSE_ARM_NM}
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/negative_control.cpp -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
                 -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/negative_control.o -DALLOW_EXCEPTIONS=ON
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_firmware.cmake)
set_tests_properties(firmware_check_rejects_heap PROPERTIES PASS_REGULAR_EXPRESSION "forbidden symbols")

# The geometry core in float must need no double arithmetic: no soft-double
# helpers (__aeabi_d*) in the object, and a negative control that has them.
add_test(NAME firmware_float_geometry_no_soft_double
         COMMAND ${CMAKE_COMMAND} -DARM_CXX=${RANGEFUSE_ARM_CXX} -DARM_NM=${RANGEFUSE_ARM_NM}
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/instantiate_float_geometry.cpp
                 -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/float_geometry.o
                 -DFORBID_DOUBLE=ON -P ${CMAKE_CURRENT_SOURCE_DIR}/check_firmware.cmake)
add_test(NAME firmware_check_rejects_soft_double
         COMMAND ${CMAKE_COMMAND} -DARM_CXX=${RANGEFUSE_ARM_CXX} -DARM_NM=${RANGEFUSE_ARM_NM}
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/negative_control_double.cpp
                 -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/negative_double.o
                 -DFORBID_DOUBLE=ON -DMIN_FUNCTIONS=1 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_firmware.cmake)
set_tests_properties(firmware_check_rejects_soft_double PROPERTIES PASS_REGULAR_EXPRESSION "soft-double helpers")

# The firmware example, built bare-metal and run on an emulated Cortex-M4 board
# (QEMU's mps2-an386, semihosting for output and exit status), with a negative
# control: a program that fails its own check must fail the test.
find_program(RANGEFUSE_ARM_CC arm-none-eabi-gcc)
find_program(RANGEFUSE_ARM_SIZE arm-none-eabi-size)
find_program(RANGEFUSE_QEMU_ARM qemu-system-arm)
set(_rf_newlib_specs /usr/lib/arm-none-eabi/lib/rdimon.specs)
if(NOT RANGEFUSE_QEMU_ARM OR NOT RANGEFUSE_ARM_CC OR NOT RANGEFUSE_ARM_SIZE OR NOT EXISTS ${_rf_newlib_specs})
  if(RANGEFUSE_REQUIRE_ALL_TESTS)
    message(FATAL_ERROR "qemu-system-arm or newlib's semihosting specs not found: "
                        "apt-get install qemu-system-arm libnewlib-arm-none-eabi")
  endif()
  message(WARNING "qemu-system-arm not found: the emulated Cortex-M4 run is not registered")
  return()
endif()
foreach(_rf_program IN ITEMS examples/firmware_pipeline.cpp tests/firmware/mps2/fails_its_check.cpp
                             tests/firmware/mps2/instruction_counts.cpp)
  get_filename_component(_rf_name ${_rf_program} NAME_WE)
  set(_rf_expect fitted)
  if(_rf_name STREQUAL instruction_counts)
    set(_rf_expect "instructions per SysTick tick")
  endif()
  add_test(NAME qemu_mps2_an386_${_rf_name}
           COMMAND ${CMAKE_COMMAND} -DARM_CC=${RANGEFUSE_ARM_CC} -DARM_CXX=${RANGEFUSE_ARM_CXX}
                   -DARM_SIZE=${RANGEFUSE_ARM_SIZE} -DQEMU=${RANGEFUSE_QEMU_ARM}
                   -DSOURCE=${PROJECT_SOURCE_DIR}/${_rf_program} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/mps2/${_rf_name} "-DEXPECT_OUTPUT=${_rf_expect}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/mps2/run_on_mps2.cmake)
endforeach()
set_tests_properties(qemu_mps2_an386_fails_its_check PROPERTIES PASS_REGULAR_EXPRESSION "exited with status 1 on")
