# A stand-alone consumer of the *installed* rlc package: one executable per
# target (rlc::rlc always; rlc::s7, rlc::scenario, rlc::mujoco when listed in
# RLC_CONSUMER_COMPONENTS, i.e. when this rlc was built with them).
cmake_minimum_required(VERSION 3.20)
project(rlc_consumer LANGUAGES CXX)
set(RLC_CONSUMER_COMPONENTS "" CACHE STRING "rlc components to build consumers for (comma-separated)")
string(REPLACE "," ";" RLC_CONSUMER_COMPONENTS "${RLC_CONSUMER_COMPONENTS}")
find_package(rlc 0.1 CONFIG REQUIRED COMPONENTS ${RLC_CONSUMER_COMPONENTS})
add_executable(rlc_consumer main.cpp)
target_link_libraries(rlc_consumer PRIVATE rlc::rlc)
foreach(component IN LISTS RLC_CONSUMER_COMPONENTS)
  add_executable(rlc_consumer_${component} ${component}.cpp)
  target_link_libraries(rlc_consumer_${component} PRIVATE rlc::${component})
endforeach()
