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

rlc_add_test(test_scenario SOURCES test_scenario.cpp test_scenario_errors.cpp test_scenario_fields.cpp
             test_scenario_plausibility.cpp LABELS scenario
             LIBS tomlplusplus::tomlplusplus)
target_compile_definitions(test_scenario PRIVATE
  RLC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/examples/scenarios")

# Regenerates examples/scenarios/{default,paper_table2}.toml from the built-in
# scenarios (run it when a library default changes; not a test).
add_executable(write_builtin_scenarios EXCLUDE_FROM_ALL write_builtin_scenarios.cpp)
target_link_libraries(write_builtin_scenarios PRIVATE rlc::rlc rlc_project_options
                      tomlplusplus::tomlplusplus)
