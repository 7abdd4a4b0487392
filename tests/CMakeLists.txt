# C++ tests: Catch2 (v2 on Debian 12, v3 on Debian 13), strict header checks,
# the Cortex-M4 cross-compile and a find_package consumer of an install.
find_package(Catch2 REQUIRED)
list(APPEND CMAKE_MODULE_PATH "${Catch2_DIR}")  # Catch.cmake sits beside the v2 and v3 configs
include(CTest)

set(RANGEFUSE_STRICT_FLAGS -Wall -Wextra -Wpedantic -Werror -Wconversion -Wshadow)

add_executable(rangefuse_tests cpp/test_box.cpp cpp/test_camera.cpp cpp/test_ranging.cpp cpp/test_scan.cpp)
target_link_libraries(rangefuse_tests PRIVATE rangefuse::rangefuse Catch2::Catch2WithMain)
target_compile_options(rangefuse_tests PRIVATE -Wall -Wextra -Wpedantic -Werror)
option(RANGEFUSE_SANITIZE "Build the C++ tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(RANGEFUSE_SANITIZE)
  set(_rf_sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(rangefuse_tests PRIVATE ${_rf_sanitize})
  target_link_options(rangefuse_tests PRIVATE ${_rf_sanitize})
endif()
include(Catch)
catch_discover_tests(rangefuse_tests TEST_PREFIX "cpp: ")

# Every core header compiles on its own, strictly, without exceptions or RTTI.
set(_rf_core_headers status box camera ranging polar scan version rangefuse)
foreach(header IN LISTS _rf_core_headers)
  set(_tu "${CMAKE_CURRENT_BINARY_DIR}/header_check/${header}.cpp")
  file(WRITE "${_tu}.in" "#include \"rangefuse/${header}.hpp\"\n#include \"rangefuse/${header}.hpp\"\n")
  configure_file("${_tu}.in" "${_tu}" COPYONLY)
  list(APPEND _rf_header_tus "${_tu}")
endforeach()
add_library(rangefuse_header_check OBJECT ${_rf_header_tus} firmware/instantiate.cpp)
target_link_libraries(rangefuse_header_check PRIVATE rangefuse::rangefuse)
target_compile_options(rangefuse_header_check PRIVATE ${RANGEFUSE_STRICT_FLAGS} -fno-exceptions -fno-rtti)

add_subdirectory(firmware)

add_test(NAME consumer_find_package
         COMMAND ${CMAKE_COMMAND} -DRANGEFUSE_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
