rlc_add_test(test_sim SOURCES test_closed_loop.cpp test_leg_plant.cpp LABELS sim)
