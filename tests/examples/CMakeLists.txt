# End-to-end checks of the examples: run them as a user would, then assert the
# issue's acceptance properties on what they wrote.
if(NOT (TARGET paper_reproduction AND TARGET patient_sweep AND TARGET rope_tensions))
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
set(out ${CMAKE_CURRENT_BINARY_DIR}/runs)

add_test(NAME examples.paper_reproduction.default
         COMMAND paper_reproduction --out ${out}/default)
add_test(NAME examples.paper_reproduction.paper
         COMMAND paper_reproduction --preset paper --out ${out}/paper)
add_test(NAME examples.patient_sweep
         COMMAND sh -c "$<TARGET_FILE:patient_sweep> --json > ${out}/sweep.json")
add_test(NAME examples.rope_tensions
         COMMAND sh -c "$<TARGET_FILE:rope_tensions> --json > ${out}/ropes.json")
set_tests_properties(examples.paper_reproduction.default examples.paper_reproduction.paper
                     examples.patient_sweep examples.rope_tensions PROPERTIES FIXTURES_SETUP example_runs LABELS examples)
# Bad flags and values: a message and exit code 2.
foreach(args "--cycles;abc" "--cycles;0" "--preset;fast" "--mass-kg;-3" "--height-m" "--bogus")
  string(REPLACE ";" "_" tag "${args}")
  string(REPLACE ";" " " argstr "${args}")
  add_test(NAME examples.paper_reproduction.rejects${tag}
           COMMAND sh -c "$<TARGET_FILE:paper_reproduction> ${argstr} --out ${out}/bad; test $? -eq 2")
  set_tests_properties(examples.paper_reproduction.rejects${tag} PROPERTIES LABELS examples)
endforeach()

rlc_add_test(test_examples SOURCES test_examples.cpp LABELS examples
             LIBS nlohmann_json::nlohmann_json PROPERTIES FIXTURES_REQUIRED example_runs)
target_compile_definitions(test_examples PRIVATE RLC_EXAMPLE_RUNS="${out}")
file(MAKE_DIRECTORY ${out})

# Scenario files: re-run from the scenario recorded in summary.json,
# default.toml = the built-in default. Runs the examples itself.
rlc_add_test(test_scenario_rerun SOURCES test_scenario_rerun.cpp LABELS examples
             LIBS nlohmann_json::nlohmann_json PROPERTIES FIXTURES_REQUIRED example_runs)
target_compile_definitions(test_scenario_rerun PRIVATE RLC_EXAMPLE_RUNS="${out}"
  RLC_PAPER_REPRODUCTION="$<TARGET_FILE:paper_reproduction>"
  RLC_PATIENT_SWEEP="$<TARGET_FILE:patient_sweep>"
  RLC_PLC_LOOP="$<TARGET_FILE:plc_loop>"
  RLC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/examples/scenarios")
add_dependencies(test_scenario_rerun paper_reproduction patient_sweep plc_loop)
include(cli_tests.cmake)
