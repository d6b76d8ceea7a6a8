# fit_gait (examples/fit_gait.cpp), run as a user would: a CSV sampled from a
# known gait in, the [trajectory] table out, loaded back by the scenario loader.
if(NOT TARGET fit_gait)
  return()
endif()
find_package(tomlplusplus 3 QUIET)
if(NOT TARGET tomlplusplus::tomlplusplus)
  find_path(RLC_TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h REQUIRED)
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  target_include_directories(tomlplusplus::tomlplusplus INTERFACE ${RLC_TOMLPLUSPLUS_INCLUDE_DIR})
endif()
rlc_add_test(test_fit_gait SOURCES test_fit_gait.cpp LABELS cli
             LIBS tomlplusplus::tomlplusplus)
target_compile_definitions(test_fit_gait PRIVATE
  RLC_FIT_GAIT="$<TARGET_FILE:fit_gait>"
  RLC_FIT_RUNS="${CMAKE_CURRENT_BINARY_DIR}/runs"
  RLC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/examples/scenarios")
add_dependencies(test_fit_gait fit_gait)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/runs)
