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
