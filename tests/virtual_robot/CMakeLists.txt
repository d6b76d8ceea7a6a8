# Virtual robot (label virtual_robot): the leg plant of the stand-in PLC as its
# own process behind the node-snap7 test server, driven over TCP by
# ControlLoop + S7Transport. Needs tests/transport/snap7_server/install.sh.
add_executable(rlc_virtual_robot virtual_robot.cpp)
target_link_libraries(rlc_virtual_robot PRIVATE rlc::rlc rlc::s7 rlc_project_options)

find_program(RLC_NODE_EXECUTABLE node)
if(NOT RLC_NODE_EXECUTABLE)
  set(RLC_NODE_EXECUTABLE node)  # the tests fail with a message telling what to install
endif()
rlc_add_test(test_virtual_robot SOURCES test_virtual_robot.cpp LABELS virtual_robot
             PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
add_dependencies(test_virtual_robot rlc_virtual_robot)
target_compile_definitions(test_virtual_robot PRIVATE
  RLC_SNAP7_SERVER_DIR="${PROJECT_SOURCE_DIR}/tests/transport/snap7_server"
  RLC_NODE_EXECUTABLE="${RLC_NODE_EXECUTABLE}"
  RLC_VIRTUAL_ROBOT_EXE="$<TARGET_FILE:rlc_virtual_robot>")
# Optimised even in Debug builds (assertions stay on): 20 gait cycles are
# 60 000 periods of TCP round trips plus the controller's own work, which at
# -O0 does not fit the 60 s budget (see test_virtual_robot.cpp).
target_compile_options(rlc_virtual_robot PRIVATE ${RLC_OPTIMISED})
target_compile_options(test_virtual_robot PRIVATE ${RLC_OPTIMISED})

# Bad arguments: one line on stderr and exit code 2 (before any connection).
foreach(args "--host;10.0.0.1;--port;1" "--port;0" "--port;x" "--bogus" "" "--port;1;--max-periods")
  string(REPLACE ";" "_" tag "${args}")
  string(REPLACE ";" " " argstr "${args}")
  add_test(NAME virtual_robot.rejects${tag}
           COMMAND sh -c "$<TARGET_FILE:rlc_virtual_robot> ${argstr} >/dev/null 2>&1; test $? -eq 2")
  set_tests_properties(virtual_robot.rejects${tag} PROPERTIES LABELS virtual_robot)
endforeach()

# The session as a user runs it on hardware (plc_loop --plc) against the
# virtual robot: labels virtual_robot and session. plc_loop runs in real time
# (20 gait cycles ≈ 70 s).
if(TARGET plc_loop)
  find_package(nlohmann_json 3 REQUIRED)
  rlc_add_test(test_session_over_tcp SOURCES test_session_over_tcp.cpp
               LABELS virtual_robot session plc LIBS rlc::s7 nlohmann_json::nlohmann_json
               PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  add_dependencies(test_session_over_tcp rlc_virtual_robot plc_loop)
  target_compile_definitions(test_session_over_tcp PRIVATE
    RLC_SNAP7_SERVER_DIR="${PROJECT_SOURCE_DIR}/tests/transport/snap7_server"
    RLC_NODE_EXECUTABLE="${RLC_NODE_EXECUTABLE}"
    RLC_VIRTUAL_ROBOT_EXE="$<TARGET_FILE:rlc_virtual_robot>"
    RLC_PLC_LOOP_EXE="$<TARGET_FILE:plc_loop>"
    RLC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/examples/scenarios")
endif()

# Both legs over TCP (labels virtual_robot and bilateral): the two-leg robot.
if(TARGET rlc::scenario)
  rlc_add_test(test_bilateral_over_tcp SOURCES test_bilateral_over_tcp.cpp
               LABELS virtual_robot bilateral LIBS rlc::s7 rlc::scenario
               PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  add_dependencies(test_bilateral_over_tcp rlc_virtual_robot)
  target_compile_definitions(test_bilateral_over_tcp PRIVATE
    RLC_SNAP7_SERVER_DIR="${PROJECT_SOURCE_DIR}/tests/transport/snap7_server"
    RLC_NODE_EXECUTABLE="${RLC_NODE_EXECUTABLE}"
    RLC_VIRTUAL_ROBOT_EXE="$<TARGET_FILE:rlc_virtual_robot>")
  target_compile_options(test_bilateral_over_tcp PRIVATE ${RLC_OPTIMISED})
endif()

# The virtual S7-1200 executable (examples/virtual_s7_1200, built when Snap7's
# sources are installed) driven by plc_loop over TCP in real time.
if(TARGET plc_loop AND TARGET virtual_s7_1200)
  rlc_add_test(test_virtual_s7_1200_over_tcp SOURCES test_virtual_s7_1200_over_tcp.cpp
               LABELS virtual_robot session plc LIBS nlohmann_json::nlohmann_json
               PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  add_dependencies(test_virtual_s7_1200_over_tcp virtual_s7_1200 plc_loop plc_probe)
  target_compile_definitions(test_virtual_s7_1200_over_tcp PRIVATE
    RLC_SNAP7_SERVER_DIR="${PROJECT_SOURCE_DIR}/tests/transport/snap7_server"
    RLC_NODE_EXECUTABLE="${RLC_NODE_EXECUTABLE}"
    RLC_VIRTUAL_ROBOT_EXE="$<TARGET_FILE:rlc_virtual_robot>"
    RLC_VIRTUAL_S7_1200_EXE="$<TARGET_FILE:virtual_s7_1200>"
    RLC_PLC_PROBE_EXE="$<TARGET_FILE:plc_probe>"
    RLC_PLC_LOOP_EXE="$<TARGET_FILE:plc_loop>"
    RLC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/examples/scenarios")
endif()

# One two-leg session as a user runs it (plc_loop --plc on a bilateral
# scenario) against the two-leg virtual robot: labels virtual_robot, bilateral
# and session.
if(TARGET plc_loop)
  rlc_add_test(test_bilateral_session_over_tcp SOURCES test_bilateral_session_over_tcp.cpp
               LABELS virtual_robot bilateral session LIBS rlc::rlc nlohmann_json::nlohmann_json
               PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  add_dependencies(test_bilateral_session_over_tcp rlc_virtual_robot plc_loop)
  target_compile_definitions(test_bilateral_session_over_tcp PRIVATE
    RLC_SNAP7_SERVER_DIR="${PROJECT_SOURCE_DIR}/tests/transport/snap7_server"
    RLC_NODE_EXECUTABLE="${RLC_NODE_EXECUTABLE}"
    RLC_VIRTUAL_ROBOT_EXE="$<TARGET_FILE:rlc_virtual_robot>"
    RLC_PLC_LOOP_EXE="$<TARGET_FILE:plc_loop>"
    RLC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/examples/scenarios")
endif()
