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

# Warning and sanitizer flags for everything this project builds itself
# (never propagated to users of the installed package).
add_library(rlc_project_options INTERFACE)
target_compile_options(rlc_project_options INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${RLC_WERROR}>:-Werror>)
if(RLC_SANITIZE)
  target_compile_options(rlc_project_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(rlc_project_options INTERFACE -fsanitize=address,undefined)
endif()

if(RLC_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS rlc EXPORT rlcTargets)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT rlcTargets NAMESPACE rlc:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/rlc)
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
