rlc_add_test(test_model SOURCES test_leg_model.cpp test_disturbance.cpp test_rk4.cpp
             LABELS model)
