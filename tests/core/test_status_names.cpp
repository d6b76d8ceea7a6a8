// One status convention (ARCHITECTURE.md, "Statuses"): every result enum has a
// fixed one-byte underlying type, success is kOk = 0, and to_string names each
// value in snake_case, every name distinct, with "unknown" for anything past
// the last enumerator (a value read back from a log or a wire).
#include <rlc/learning/learned_profile.hpp>
#include <rlc/rlc.hpp>
#include <rlc/session/session_state.hpp>
#include <rlc/virtual_plc/plc_program.hpp>

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <string_view>
#include <type_traits>

namespace {

bool is_snake_case(std::string_view s) {
  if (s.empty() || s.front() == '_' || s.back() == '_') return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

/// Checks the names of E's values 0 .. last and that last + 1 is "unknown".
template <typename E>
void expect_named(E last, const char* what) {
  SCOPED_TRACE(what);
  using U = std::underlying_type_t<E>;
  std::set<std::string_view> seen;
  for (int v = 0; v <= int(last); ++v) {
    const std::string_view name = to_string(E(U(v)));
    EXPECT_TRUE(is_snake_case(name)) << v << ": '" << name << "'";
    EXPECT_NE(name, "unknown") << v;
    EXPECT_TRUE(seen.insert(name).second) << "'" << name << "' named twice";
  }
  EXPECT_EQ(to_string(E(U(int(last) + 1))), "unknown");
}

/// A result enum: the above, one byte, and success first, named "ok".
template <typename E>
void expect_result(E last, const char* what) {
  static_assert(sizeof(E) == 1, "a result enum is one byte");
  static_assert(int(E::kOk) == 0, "success is kOk = 0");
  expect_named(last, what);
  EXPECT_EQ(to_string(E::kOk), "ok") << what;
}

}  // namespace

TEST(StatusConvention, EveryResultEnumIsOneByteWithKOkFirstAndEveryValueNamed) {
  using namespace rlc;
  expect_result(TransportStatus::kTornBlock, "TransportStatus");
  expect_result(CodecStatus::kTornBlock, "CodecStatus");
  expect_result(ControlStatus::kLearningRejected, "ControlStatus");
  expect_result(LearnerStatus::kOutOfBounds, "LearnerStatus");
  expect_result(ClockStatus::kInvalidSpeed, "ClockStatus");
  expect_result(TensionStatus::kRefused, "TensionStatus");
  expect_result(RopeKinematicsStatus::kZeroLength, "RopeKinematicsStatus");
  expect_result(SafetyVerdict::kHoldLast, "SafetyVerdict");
  expect_result(FeedbackCheck::kPlcFault, "FeedbackCheck");
  expect_result(LoopStatus::kOtherLegFault, "LoopStatus");
  expect_result(CommandStatus::kNotLearning, "CommandStatus");
  expect_result(virtual_plc::CommandCheck::kBadApplyCycle, "CommandCheck");
}

TEST(StatusConvention, EveryStateModeAndReasonIsNamed) {
  using namespace rlc;
  expect_named(FaultReason::kRopeForce, "FaultReason");
  expect_named(SessionState::kFault, "SessionState");
  expect_named(OperatorCommandKind::kEmergencyStop, "OperatorCommandKind");
  expect_named(GaitMode::kStopping, "GaitMode");
  expect_named(LegSide::kRight, "LegSide");
  expect_named(PlcMode::kFaultReset, "PlcMode");
  expect_named(virtual_plc::PlcState::kFault, "PlcState");
  expect_named(virtual_plc::DriveMode::kHold, "DriveMode");
  expect_named(ProfileError::Code::kOutOfBounds, "ProfileError::Code");
}
