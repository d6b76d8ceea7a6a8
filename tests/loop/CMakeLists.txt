# Loop tests (label loop): the stub PLC, ControlLoop against it, and an
# end-to-end run of the plc_loop example.
rlc_add_test(test_loop SOURCES test_simulated_plc.cpp test_control_loop.cpp LABELS loop)

if(TARGET plc_loop)
  find_package(nlohmann_json 3 REQUIRED)
  rlc_add_test(test_loop_example SOURCES test_plc_loop_example.cpp LABELS loop
               LIBS nlohmann_json::nlohmann_json)
  add_dependencies(test_loop_example plc_loop)
  target_compile_definitions(test_loop_example PRIVATE RLC_PLC_LOOP_EXE="$<TARGET_FILE:plc_loop>")
  # Bad flags and values: a message and exit code 2.
  foreach(args "--cycles;0" "--cycles;x" "--port;70000" "--bogus" "--plc")
    string(REPLACE ";" "_" tag "${args}")
    string(REPLACE ";" " " argstr "${args}")
    add_test(NAME loop.plc_loop.rejects${tag}
             COMMAND sh -c "$<TARGET_FILE:plc_loop> ${argstr} >/dev/null 2>&1; test $? -eq 2")
    set_tests_properties(loop.plc_loop.rejects${tag} PROPERTIES LABELS loop)
  endforeach()
endif()

# The state predictor over a slow PLC link (labels loop and plc).
rlc_add_test(test_state_predictor SOURCES test_state_predictor.cpp LABELS loop plc LIBS rlc::s7)
