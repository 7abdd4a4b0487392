cmake_minimum_required(VERSION 3.16...3.31)

# The version lives in one place: include/rangefuse/version.hpp.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/rangefuse/version.hpp" _rf_version_line
     REGEX "^#define RANGEFUSE_VERSION_STRING ")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" _rf_version "${_rf_version_line}")
project(rangefuse VERSION ${_rf_version} LANGUAGES CXX)

include(GNUInstallDirs)

# Where ccache is installed, files compiled before (by an earlier pip install .
# or a test build in another directory) come from its cache;
# -DCMAKE_CXX_COMPILER_LAUNCHER= turns it off.
find_program(RANGEFUSE_CCACHE ccache)
if(RANGEFUSE_CCACHE AND NOT DEFINED CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${RANGEFUSE_CCACHE}")
endif()

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(_rf_top_level ON)
else()
  set(_rf_top_level OFF)
endif()
# The Python module is built by scikit-build-core (SKBUILD); a plain C++ build
# of the top-level project does not need pybind11.
if(_rf_top_level AND DEFINED SKBUILD)
  set(_rf_python_default ON)
else()
  set(_rf_python_default OFF)
endif()
if(_rf_top_level AND NOT DEFINED SKBUILD)
  set(_rf_dev_default ON)
else()
  set(_rf_dev_default OFF)
endif()

option(RANGEFUSE_BUILD_TESTS "Build the C++ tests (Catch2) and the firmware checks" ${_rf_dev_default})
option(RANGEFUSE_BUILD_PYTHON "Build the Python extension rangefuse._core (pybind11)" ${_rf_python_default})
option(RANGEFUSE_BUILD_EXAMPLES "Build the C++ examples" ${_rf_dev_default})
option(RANGEFUSE_BUILD_BENCHMARKS "Build the C++ benchmarks" ${_rf_dev_default})
option(RANGEFUSE_REQUIRE_ALL_TESTS "Fail configuration when a tool an optional test needs (ARM toolchain, clang, OpenCV) is missing" OFF)
option(RANGEFUSE_INSTALL "Install the headers and the CMake package" ${_rf_top_level})

option(RANGEFUSE_EIGEN "Provide rangefuse::rangefuse, the Eigen layer (fits, trajectories, fit_mount); needs Eigen 3.4"
       ON)

# rangefuse::core: the dependency-free headers (C++17, no heap, no exceptions).
add_library(rangefuse_core INTERFACE)
add_library(rangefuse::core ALIAS rangefuse_core)
set_target_properties(rangefuse_core PROPERTIES EXPORT_NAME core)
target_compile_features(rangefuse_core INTERFACE cxx_std_17)
target_include_directories(rangefuse_core INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# rangefuse::rangefuse: the core plus the Eigen layer.
if(RANGEFUSE_EIGEN)
  if(NOT TARGET Eigen3::Eigen)
    find_package(Eigen3 3.4 QUIET NO_MODULE)
    if(NOT Eigen3_FOUND)
      message(FATAL_ERROR "Eigen 3.4 was not found. The Eigen layer (fits, trajectories, fit_mount) and the Python "
                          "module need it: apt-get install libeigen3-dev (Debian, Ubuntu), or point Eigen3_DIR at "
                          "an Eigen install; -DRANGEFUSE_EIGEN=OFF builds the dependency-free core alone.")
    endif()
  endif()
  add_library(rangefuse INTERFACE)
  add_library(rangefuse::rangefuse ALIAS rangefuse)
  target_link_libraries(rangefuse INTERFACE rangefuse_core Eigen3::Eigen)
endif()

if(RANGEFUSE_INSTALL)
  include(CMakePackageConfigHelpers)
  set(_rf_cmake_dir "${CMAKE_INSTALL_DATADIR}/cmake/rangefuse")
  install(TARGETS rangefuse_core EXPORT rangefuseCoreTargets)
  install(EXPORT rangefuseCoreTargets NAMESPACE rangefuse:: DESTINATION "${_rf_cmake_dir}")
  if(RANGEFUSE_EIGEN)
    install(TARGETS rangefuse EXPORT rangefuseTargets)
    install(EXPORT rangefuseTargets NAMESPACE rangefuse:: DESTINATION "${_rf_cmake_dir}")
  endif()
  install(DIRECTORY include/rangefuse DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  configure_package_config_file(cmake/rangefuseConfig.cmake.in "${PROJECT_BINARY_DIR}/rangefuseConfig.cmake"
                                INSTALL_DESTINATION "${_rf_cmake_dir}")
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/rangefuseConfigVersion.cmake"
                                   COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/rangefuseConfig.cmake" "${PROJECT_BINARY_DIR}/rangefuseConfigVersion.cmake"
          DESTINATION "${_rf_cmake_dir}")
endif()

if(RANGEFUSE_BUILD_PYTHON OR RANGEFUSE_BUILD_TESTS)
  include(cmake/rangefuse_isa.cmake)  # RANGEFUSE_ISAS, for src/ and the tests' fuzzers
  add_subdirectory(src)
endif()
if(RANGEFUSE_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
if(RANGEFUSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RANGEFUSE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(RANGEFUSE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
