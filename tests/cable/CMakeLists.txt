# Ropes: geometry, structure matrix A′ and tension solvers (label cable).
rlc_add_test(test_cable
  SOURCES test_geometry.cpp test_kinematics.cpp test_pseudo_inverse.cpp test_bounded.cpp
          test_feasibility.cpp
  LABELS cable)

# The full 100 000-problem oracle comparison, built with optimisation even in
# Debug so it stays within a few seconds.
rlc_add_test(test_cable_oracle SOURCES test_oracle.cpp LABELS cable)
target_compile_options(test_cable_oracle PRIVATE -O2)
# GCC 12's SLP vectoriser folds the double→float→double round trip of Eigen
# casts of 6-vectors at -O2 (the float oracle comparison rounds its data that
# way); keep it off for this test executable.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_cable_oracle PRIVATE -fno-tree-slp-vectorize)
endif()
