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
             PROPERTIES TIMEOUT 90)
add_dependencies(test_virtual_robot rlc_virtual_robot)
target_compile_definitions(test_virtual_robot PRIVATE
  RLC_SNAP7_SERVER_DIR="${PROJECT_SOURCE_DIR}/tests/transport/snap7_server"
  RLC_NODE_EXECUTABLE="${RLC_NODE_EXECUTABLE}"
  RLC_VIRTUAL_ROBOT_EXE="$<TARGET_FILE:rlc_virtual_robot>")
