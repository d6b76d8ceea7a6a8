# Transport tests.
#   test_transport       codec, S7 frame parsers, client against a scripted peer  (label transport)
#   test_transport_fuzz  >= 1e6 random/mutated reply frames into the parsers        (label transport)
#   test_transport_s7    client against a real Snap7 server on loopback             (label s7)
#                        needs tests/transport/snap7_server/install.sh to have run.
rlc_add_test(test_transport
  SOURCES test_data_blocks.cpp test_s7_protocol.cpp test_s7_fake_peer.cpp
  LABELS transport)
target_compile_definitions(test_transport PRIVATE RLC_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

rlc_add_test(test_transport_fuzz SOURCES test_s7_fuzz.cpp LABELS transport)
# Keep the million-frame loop well under a minute in Debug + ASan builds.
target_compile_options(test_transport_fuzz PRIVATE -O1)

find_program(RLC_NODE_EXECUTABLE node)
if(NOT RLC_NODE_EXECUTABLE)
  set(RLC_NODE_EXECUTABLE node)  # the tests fail with a message telling what to install
endif()
rlc_add_test(test_transport_s7 SOURCES test_s7_snap7.cpp LABELS s7)
target_compile_definitions(test_transport_s7 PRIVATE
  RLC_SNAP7_SERVER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/snap7_server"
  RLC_NODE_EXECUTABLE="${RLC_NODE_EXECUTABLE}")
