# The therapy session: states, commands, soft start, profile, log, real-time
# path (allocation count), pacing. Closed-loop runs: optimised even in Debug.
if(TARGET rlc::scenario)
  rlc_add_test(test_session SOURCES test_session.cpp test_session_parts.cpp LABELS session
               LIBS rlc::scenario PROPERTIES TIMEOUT 600)
  target_compile_options(test_session PRIVATE -O2)
endif()
