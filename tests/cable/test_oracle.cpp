// The bounded solver against the independent enumeration oracle on 100 000
// random feasible and infeasible problems (double) and 20 000 (float).
//
// Why enumeration is an oracle: the optimum δ* = T* − T_m has some pattern
// (each rope free, at its lower or at its upper bound). With the fixed ropes
// held, δ*_F is the minimum-norm least-squares solution of A_F δ_F = rhs —
// otherwise a nearby point with the same residual and smaller norm would exist
// inside the box. So δ* is among the 3^6 candidates, and the best feasible
// candidate (least residual, then least norm) is the optimum, for feasible
// (residual 0) and infeasible problems alike.
#include "oracle_check.hpp"

#include <gtest/gtest.h>

namespace {

TEST(BoundedOracle, HundredThousandRandomProblemsDouble) {
  const auto st = rlc::test::run_oracle_comparison<double>(12345, 100000);
  EXPECT_EQ(st.feasible + st.infeasible + st.borderline, 100000);
  EXPECT_GT(st.feasible, 30000);
  EXPECT_GT(st.infeasible, 15000);
  EXPECT_GT(st.at_bound, 10000);
  EXPECT_LT(st.borderline, 500);
  EXPECT_LE(st.max_iterations, 12);
  RecordProperty("feasible", st.feasible);
  RecordProperty("infeasible", st.infeasible);
  RecordProperty("max_iterations", st.max_iterations);
  std::printf(
      "feasible %d (at bound %d), infeasible %d, borderline %d; worst |A'T - tau| %.3g N·m, "
      "worst objective rel %.3g, worst fallback excess %.3g N·m, max iterations %d\n",
      st.feasible, st.at_bound, st.infeasible, st.borderline, st.worst_equality_nm,
      st.worst_objective_rel, st.worst_residual_excess, st.max_iterations);
}

TEST(BoundedOracle, TwentyThousandRandomProblemsFloat) {
  const auto st = rlc::test::run_oracle_comparison<float>(54321, 20000);
  EXPECT_GT(st.feasible, 6000);
  EXPECT_GT(st.infeasible, 3000);
  std::printf(
      "float: feasible %d, infeasible %d, borderline %d; worst |A'T - tau| %.3g N·m, "
      "max iterations %d\n",
      st.feasible, st.infeasible, st.borderline, st.worst_equality_nm, st.max_iterations);
}

}  // namespace
