rlc_add_test(test_trajectory SOURCES test_fourier.cpp test_phase_clock.cpp test_fit.cpp
             test_range_of_motion.cpp LABELS trajectory)
