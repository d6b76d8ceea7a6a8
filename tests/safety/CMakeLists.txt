# Unit tests: supervisor, soft start, profile files, runner (fast, any build type).
rlc_add_test(test_safety SOURCES test_supervisor.cpp test_profile.cpp test_runner.cpp LABELS safety)
