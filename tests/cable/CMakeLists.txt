# Ropes: geometry, structure matrix A′ and tension solvers (label cable).
rlc_add_test(test_cable
  SOURCES test_geometry.cpp test_kinematics.cpp test_pseudo_inverse.cpp test_bounded.cpp
          test_feasibility.cpp
  LABELS cable)

# The full 100 000-problem oracle comparison, the near-edge grid (≈ 0.5 M
# solves) and the closed-form solver against the oracle, built with
# optimisation even in Debug so they stay within a few seconds.
rlc_add_test(test_cable_oracle SOURCES test_oracle.cpp LABELS cable)
target_compile_options(test_cable_oracle PRIVATE ${RLC_OPTIMISED})
rlc_add_test(test_cable_grid SOURCES test_grid.cpp test_closed_form.cpp LABELS cable)
target_compile_options(test_cable_grid PRIVATE ${RLC_OPTIMISED})
