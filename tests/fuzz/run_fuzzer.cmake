# cmake -DCLANGXX=... -DSOURCE=... -DINCLUDE_DIR=... -DWORK_DIR=... -DSECONDS=... [-DISA_FLAGS=a|b] -P run_fuzzer.cmake
# Builds a libFuzzer harness (tests/fuzz/fuzz_<target>.cpp) with ASan and UBSan
# (and ISA_FLAGS, e.g. the AVX-512 kernels' -m flags) and runs it for a fixed
# time from a fixed seed; any crash, sanitizer report, trap or input that runs
# over 20 s (a hang) fails the test. The log gets the executions and the
# coverage (libFuzzer's cov: edges and ft: features).
file(MAKE_DIRECTORY "${WORK_DIR}/corpus")
get_filename_component(name "${SOURCE}" NAME_WE)
string(REPLACE "|" ";" isa_flags "${ISA_FLAGS}")
execute_process(COMMAND ${CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                        ${isa_flags} -I${INCLUDE_DIR} ${SOURCE} -o ${WORK_DIR}/${name}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the fuzzer failed (apt-get install clang libclang-rt-dev):\n${err}")
endif()
execute_process(COMMAND ${WORK_DIR}/${name} -seed=1 -max_total_time=${SECONDS} -max_len=4096 -timeout=20
                        -print_final_stats=1 ${WORK_DIR}/corpus
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" runs "${err}")
string(REGEX MATCHALL "#[0-9]+[ \t]+(DONE|INITED)[^\n]*" progress "${err}")
list(POP_BACK progress coverage)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the fuzzer found a failure:\n${err}")
endif()
message(STATUS "${name} clean for ${SECONDS} s: ${runs}; ${coverage}")
