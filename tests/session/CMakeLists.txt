# The therapy session: states, commands, soft start, profile, log, real-time
# path (allocation count), pacing. Closed-loop runs: optimised even in Debug.
if(TARGET rlc::scenario)
  rlc_add_test(test_session SOURCES test_session.cpp test_session_parts.cpp test_state_machine.cpp
               LABELS session
               LIBS rlc::scenario PROPERTIES TIMEOUT 600)
  target_compile_options(test_session PRIVATE ${RLC_OPTIMISED})
  # Both legs in one session, on the two-leg stand-in (labels bilateral and session).
  rlc_add_test(test_bilateral_session SOURCES test_bilateral_session.cpp LABELS bilateral session
               LIBS rlc::scenario PROPERTIES TIMEOUT 300)
  target_compile_options(test_bilateral_session PRIVATE ${RLC_OPTIMISED})
  # The PLC's side of the contract, in process (labels plc and session).
  rlc_add_test(test_session_plc SOURCES test_session_plc.cpp LABELS plc session
               LIBS rlc::scenario PROPERTIES TIMEOUT 300)
  target_compile_options(test_session_plc PRIVATE ${RLC_OPTIMISED})
endif()

# No unsupervised path to hardware: ControlLoop on S7Transport without a
# supervisor is a compile error naming the session; with one it compiles.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(_flags -std=c++20 -fsyntax-only -I${PROJECT_SOURCE_DIR}/include)
foreach(_dir IN LISTS _eigen_inc)
  list(APPEND _flags -isystem ${_dir})
endforeach()
set(_src ${CMAKE_CURRENT_SOURCE_DIR}/unsupervised_hardware.cpp)
add_test(NAME session.refuses_unsupervised_hardware
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/structure/expect_failure.py
                 "needs a safety supervisor: run it in a TherapySession"
                 ${CMAKE_CXX_COMPILER} ${_flags} ${_src})
add_test(NAME session.compiles_supervised_hardware
         COMMAND ${CMAKE_CXX_COMPILER} ${_flags} -DRLC_SUPERVISED ${_src})
set_tests_properties(session.refuses_unsupervised_hardware session.compiles_supervised_hardware
                     PROPERTIES LABELS session)

# The session report: plc_loop --out writes the log and the cycle table, and
# examples/plots/session.gp draws them (a non-empty PNG).
find_program(RLC_GNUPLOT gnuplot)
if(TARGET plc_loop AND RLC_GNUPLOT)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/session_report)
  add_test(NAME session.report_plot
           COMMAND sh -c "rm -rf '${_dir}' && '$<TARGET_FILE:plc_loop>' --cycles 2 --ramp-s 1 --out '${_dir}' >/dev/null && test -s '${_dir}/session_log.csv' && test -s '${_dir}/session_cycles.csv' && '${RLC_GNUPLOT}' -e \"dir='${_dir}'\" '${PROJECT_SOURCE_DIR}/examples/plots/session.gp' && test -s '${_dir}/session.png'")
  set_tests_properties(session.report_plot PROPERTIES LABELS session)
endif()
