cmake_minimum_required(VERSION 3.20)
project(rlc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Repetitive learning control for rope-driven lower-limb rehabilitation robots")

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(RLC_IS_TOP_LEVEL ON)
else()
  set(RLC_IS_TOP_LEVEL OFF)
endif()

option(RLC_BUILD_TESTS "Build the rlc test suite" ${RLC_IS_TOP_LEVEL})
option(RLC_BUILD_EXAMPLES "Build the rlc examples" ${RLC_IS_TOP_LEVEL})
option(RLC_BUILD_BENCHMARKS "Build the rlc benchmarks" ${RLC_IS_TOP_LEVEL})
option(RLC_SANITIZE "Build tests and examples with AddressSanitizer and UBSan" OFF)
option(RLC_WERROR "Treat compiler warnings as errors in tests, examples and benchmarks" OFF)
option(RLC_INSTALL "Generate the install target" ${RLC_IS_TOP_LEVEL})

if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()

include(GNUInstallDirs)  # before CMAKE_INSTALL_INCLUDEDIR is used below

add_library(rlc INTERFACE)
add_library(rlc::rlc ALIAS rlc)
target_compile_features(rlc INTERFACE cxx_std_20)
target_include_directories(rlc INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rlc INTERFACE Eigen3::Eigen)

# Optional parts, each its own target (and find_package component):
#   rlc::s7       the S7 link and the fixed-rate runner: POSIX sockets, threads
#   rlc::session  the therapy session (rlc/session/session.hpp): threads
#   rlc::scenario scenario files (rlc/scenario/toml.hpp) and sessions from
#                 them: toml++; uses rlc::s7 and rlc::session
#   rlc::mujoco   the MuJoCo plant (rlc/mujoco/mujoco.hpp): MuJoCo
# rlc::rlc itself is the header-only math core (Eigen only).
find_package(Threads REQUIRED)
add_library(rlc_s7 INTERFACE)
add_library(rlc::s7 ALIAS rlc_s7)
set_target_properties(rlc_s7 PROPERTIES EXPORT_NAME s7)
target_link_libraries(rlc_s7 INTERFACE rlc Threads::Threads)
set(RLC_COMPONENTS s7)
add_library(rlc_session INTERFACE)
add_library(rlc::session ALIAS rlc_session)
set_target_properties(rlc_session PROPERTIES EXPORT_NAME session)
target_link_libraries(rlc_session INTERFACE rlc Threads::Threads)
list(APPEND RLC_COMPONENTS session)

find_package(tomlplusplus 3 QUIET)
if(TARGET tomlplusplus::tomlplusplus)
  add_library(rlc_scenario INTERFACE)
  add_library(rlc::scenario ALIAS rlc_scenario)
  set_target_properties(rlc_scenario PROPERTIES EXPORT_NAME scenario)
  target_link_libraries(rlc_scenario INTERFACE rlc_s7 rlc_session tomlplusplus::tomlplusplus)
  list(APPEND RLC_COMPONENTS scenario)
endif()

find_package(mujoco QUIET)
if(TARGET mujoco::mujoco)
  include(cmake/rlcMujocoIncludeFix.cmake)
  add_library(rlc_mujoco INTERFACE)
  add_library(rlc::mujoco ALIAS rlc_mujoco)
  set_target_properties(rlc_mujoco PROPERTIES EXPORT_NAME mujoco)
  target_link_libraries(rlc_mujoco INTERFACE rlc mujoco::mujoco)
  list(APPEND RLC_COMPONENTS mujoco)
endif()
message(STATUS "rlc: components ${RLC_COMPONENTS}")

# Tests and examples that simulate many gait cycles run optimised in every
# build, assertions on; line tables only (-g1), which halves their compile
# time against -g (CI's budget) and still gives file:line in a debugger.
set(RLC_OPTIMISED -O2 -g1)

# Warning and sanitizer flags for everything this project builds itself
# (never propagated to users of the installed package).
add_library(rlc_project_options INTERFACE)
target_compile_options(rlc_project_options INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${RLC_WERROR}>:-Werror>)
if(RLC_SANITIZE)
  # -O1 -g1 (line tables only): ASan's recommended level, and the build takes
  # less than half the time of -O2 -g, which CI's budget needs; reports still
  # name file and line.
  target_compile_options(rlc_project_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g1)
  target_link_options(rlc_project_options INTERFACE -fsanitize=address,undefined)
endif()

if(RLC_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS rlc EXPORT rlcTargets)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT rlcTargets NAMESPACE rlc:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rlc)
  # One export set per component: rlcConfig.cmake loads a component's targets
  # only after finding that component's dependencies.
  foreach(component IN LISTS RLC_COMPONENTS)
    install(TARGETS rlc_${component} EXPORT rlc_${component}Targets)
    install(EXPORT rlc_${component}Targets NAMESPACE rlc::
            DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rlc)
  endforeach()
  install(FILES cmake/rlcMujocoIncludeFix.cmake DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rlc)
  configure_package_config_file(cmake/rlcConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/rlcConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rlc)
  # Header-only: the package fits any architecture.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rlcConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rlcConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/rlcConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rlc)
  install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rlc)
endif()

# Examples first: the tests run some of them end to end.
if(RLC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(RLC_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(RLC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
