# The C++ twin of the S7-1200 PLC program (include/rlc/virtual_plc/) against
# the PLC spec: mode table, watchdog, command checks, interlocks, scaling,
# feedback bytes, allocation-free scan (label plc).
rlc_add_test(test_plc_program SOURCES test_plc_program.cpp LABELS plc)
# The virtual S7-1200 in simulated time: its link model, its program's world,
# and whole sessions over it (labels plc and session).
if(TARGET rlc::scenario)
  rlc_add_test(test_virtual_s7_1200 SOURCES test_virtual_s7_1200.cpp LABELS plc session
               LIBS rlc::scenario PROPERTIES TIMEOUT 300)
  target_compile_options(test_virtual_s7_1200 PRIVATE ${RLC_OPTIMISED})
endif()
