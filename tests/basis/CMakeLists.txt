rlc_add_test(test_basis SOURCES test_periodic_hat_basis.cpp LABELS basis)
