# A downstream project that uses only the dependency-free core: it must
# configure, build and run with Eigen made unfindable.
cmake_minimum_required(VERSION 3.16...3.31)
project(rangefuse_core_consumer LANGUAGES CXX)
set(CMAKE_DISABLE_FIND_PACKAGE_Eigen3 TRUE)
find_package(rangefuse 0.1 CONFIG REQUIRED COMPONENTS core)
if(TARGET rangefuse::rangefuse)
  message(FATAL_ERROR "rangefuse::rangefuse is defined although Eigen was made unfindable")
endif()
add_executable(core_consumer ../consumer/main.cpp)
target_link_libraries(core_consumer PRIVATE rangefuse::core)
