rlc_add_test(test_sim SOURCES test_closed_loop.cpp LABELS sim)
