# Installs the rangefuse build tree into a fresh prefix, then configures, builds
# and runs tests/consumer against it with find_package(rangefuse CONFIG).
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
include(${CMAKE_CURRENT_LIST_DIR}/../run_command.cmake)
run(${CMAKE_COMMAND} --install "${RANGEFUSE_BUILD_DIR}" --prefix "${prefix}")
if(NOT EXISTS "${prefix}/share/cmake/rangefuse/rangefuseConfigVersion.cmake")
  message(FATAL_ERROR "the install has no rangefuseConfigVersion.cmake")
endif()
run(${CMAKE_COMMAND} -S "${CONSUMER_SOURCE_DIR}" -B "${WORK_DIR}/build" -G "${CMAKE_GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
find_program(consumer NAMES consumer PATHS "${WORK_DIR}/build" NO_DEFAULT_PATH)
run("${consumer}")
# The core alone, with Eigen unfindable.
run(${CMAKE_COMMAND} -S "${CONSUMER_SOURCE_DIR}/../consumer_core" -B "${WORK_DIR}/build_core" -G "${CMAKE_GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build_core")
find_program(core_consumer NAMES core_consumer PATHS "${WORK_DIR}/build_core" NO_DEFAULT_PATH)
run("${core_consumer}")
