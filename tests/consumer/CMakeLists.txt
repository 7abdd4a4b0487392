# A downstream project that finds an installed rangefuse.
cmake_minimum_required(VERSION 3.16...3.31)
project(rangefuse_consumer LANGUAGES CXX)
find_package(rangefuse 0.1 CONFIG REQUIRED COMPONENTS eigen)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rangefuse::rangefuse)
