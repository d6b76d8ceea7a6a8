// The interface the control loop uses to talk to the PLC: a concept, so that
// the loop calls concrete classes (S7Transport, a stand-in PLC) without
// virtual dispatch.
#pragma once

#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/status.hpp"

#include <concepts>

namespace rlc {

/// A PLC link for one control period: write the command block, read the
/// feedback block, each before an absolute deadline. Both are noexcept, must
/// not allocate after set-up, and report failures as TransportStatus.
template <typename T, typename Scalar = double>
concept PlcTransport = requires(T& t, const BasicCommandBlock<Scalar>& command,
                                BasicFeedbackBlock<Scalar>& feedback, Deadline deadline) {
  { t.write_command(command, deadline) }
  noexcept->std::same_as<TransportStatus>;
  { t.read_feedback(feedback, deadline) }
  noexcept->std::same_as<TransportStatus>;
};

}  // namespace rlc
