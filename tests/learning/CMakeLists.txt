rlc_add_test(test_learning SOURCES test_disturbance_learner.cpp test_impedance_bound_law.cpp
             test_noise_robustness.cpp
             LABELS learning)
