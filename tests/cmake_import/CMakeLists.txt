# A stand-alone consumer of the *installed* rlc package.
cmake_minimum_required(VERSION 3.20)
project(rlc_consumer LANGUAGES CXX)
find_package(rlc 0.1 CONFIG REQUIRED)
add_executable(rlc_consumer main.cpp)
target_link_libraries(rlc_consumer PRIVATE rlc::rlc)
