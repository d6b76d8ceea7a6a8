rlc_add_test(test_control SOURCES test_tracking_errors.cpp test_rlc_controller.cpp
             test_pd_controller.cpp test_closed_loop.cpp test_computed_torque.cpp
             LABELS control)
