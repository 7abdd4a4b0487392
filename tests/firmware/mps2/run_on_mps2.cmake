# Builds a program bare-metal for QEMU's mps2-an386 (Cortex-M4F, hard float),
# reports its size, runs it under QEMU with semihosting and fails unless it
# exits 0 (the program checks its own results).
# cmake -DARM_CC=... -DARM_CXX=... -DARM_SIZE=... -DQEMU=... -DSOURCE=... -DINCLUDE_DIR=... -DWORK_DIR=...
#       [-DEXPECT_OUTPUT=regex] -P run_on_mps2.cmake
# QEMU runs with -icount shift=0 (one virtual nanosecond per instruction), so
# the virtual clock, and SysTick with it, counts instructions deterministically.
set(cpu -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
set(here ${CMAKE_CURRENT_LIST_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
get_filename_component(name ${SOURCE} NAME_WE)
set(elf ${WORK_DIR}/${name}.elf)

function(run_or_fail what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}${err}")
  endif()
endfunction()

run_or_fail("startup compile" ${ARM_CC} ${cpu} -Os -c ${here}/startup.c -o ${WORK_DIR}/startup.o)
run_or_fail("${name} compile" ${ARM_CXX} ${cpu} -std=c++17 -Os -fno-exceptions -fno-rtti -ffunction-sections
            -fdata-sections -Wall -Wextra -Werror -I${INCLUDE_DIR} -c ${SOURCE} -o ${WORK_DIR}/${name}.o)
# newlib-nano with semihosted stdio and exit (librdimon); %f needs _printf_float.
run_or_fail("link" ${ARM_CXX} ${cpu} --specs=nano.specs --specs=rdimon.specs -u _printf_float -nostartfiles
            -Wl,--gc-sections -T ${here}/mps2_an386.ld ${WORK_DIR}/startup.o ${WORK_DIR}/${name}.o -o ${elf})

execute_process(COMMAND ${ARM_SIZE} ${elf} OUTPUT_VARIABLE size)
message(STATUS "arm-none-eabi-size (text = code and constants, data + bss = static RAM):\n${size}")

execute_process(COMMAND ${QEMU} -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none
                        -semihosting-config enable=on,target=native -icount shift=0 -kernel ${elf}
                TIMEOUT 120 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "QEMU mps2-an386 output:\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${name} exited with status ${rc} on the emulated Cortex-M4")
endif()
if(EXPECT_OUTPUT AND NOT out MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "${name}'s output does not match '${EXPECT_OUTPUT}'")
endif()
message(STATUS "${name} ran on the emulated Cortex-M4 and passed its own checks")
