# Scenario files (TOML via toml++). Skipped when toml++ is not installed
# (Debian: libtomlplusplus-dev), since the scenario component is optional.
find_package(tomlplusplus 3 QUIET)
if(NOT TARGET tomlplusplus::tomlplusplus)
  find_path(RLC_TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h)
  if(NOT RLC_TOMLPLUSPLUS_INCLUDE_DIR)
    message(STATUS "rlc: toml++ not found, scenario tests skipped")
    return()
  endif()
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  target_include_directories(tomlplusplus::tomlplusplus INTERFACE ${RLC_TOMLPLUSPLUS_INCLUDE_DIR})
endif()

rlc_add_test(test_scenario SOURCES test_scenario.cpp test_scenario_errors.cpp LABELS scenario
             LIBS tomlplusplus::tomlplusplus)
target_compile_definitions(test_scenario PRIVATE
  RLC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/examples/scenarios")
