rlc_add_test(test_core SOURCES test_status_names.cpp LABELS core)
