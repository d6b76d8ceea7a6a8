# Unit tests: supervisor, soft start, speed ramp, profile files, runner.
rlc_add_test(test_safety SOURCES test_supervisor.cpp test_profile.cpp test_runner.cpp
             test_soft_start.cpp LABELS safety)

# Closed-loop tests (soak: 3 M periods; speed change; soft start; fault
# injection on the simulated loop): optimised even in Debug builds, and a
# generous timeout for sanitizer builds.
rlc_add_test(test_safety_sim SOURCES test_closed_loop.cpp test_fault_injection.cpp LABELS safety
             PROPERTIES TIMEOUT 600)
target_compile_options(test_safety_sim PRIVATE ${RLC_OPTIMISED})
