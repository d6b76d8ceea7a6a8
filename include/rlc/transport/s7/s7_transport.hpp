// PlcTransport over a real S7 link: the command block is written to one DB,
// the feedback block read from another (one Write Var + one Read Var job per
// control period for blocks that fit the PDU).
#pragma once

#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/transport/s7/s7_client.hpp"
#include "rlc/transport/s7/s7_config.hpp"
#include "rlc/transport/status.hpp"

#include <cstdint>

namespace rlc {

class S7Transport {
 public:
  /// A real PLC: ControlLoop refuses to run it without a safety supervisor.
  static constexpr bool kDrivesHardware = true;

  explicit S7Transport(S7TransportConfig config) : cfg_(config), client_(std::move(config.client)) {
    if (cfg_.command_offset % 2 != 0)
      detail::throw_config_error("s7.command_offset", cfg_.command_offset, "must be even");
    if (cfg_.feedback_offset % 2 != 0)
      detail::throw_config_error("s7.feedback_offset", cfg_.feedback_offset, "must be even");
  }

  S7Client& client() noexcept { return client_; }
  const S7Client& client() const noexcept { return client_; }
  [[nodiscard]] TransportStatus connect(Deadline deadline) noexcept {
    return client_.connect(deadline);
  }

  /// Encodes and writes the command block. kBadBlock (nothing sent) when it
  /// does not encode; see last_codec_status().
  template <typename Scalar>
  [[nodiscard]] TransportStatus write_command(const BasicCommandBlock<Scalar>& command,
                                              Deadline deadline) noexcept {
    codec_status_ = encode(command, command_buf_);
    if (codec_status_ != CodecStatus::kOk) return TransportStatus::kBadBlock;
    const auto s = client_.write_db(cfg_.command_db, cfg_.command_offset, command_buf_, deadline);
    if (s == TransportStatus::kOk) {
      last_sequence_ = command.sequence;
      written_ = true;
    }
    return s;
  }

  /// Reads and decodes the feedback block. kBadBlock (feedback untouched)
  /// when the bytes read do not decode; see last_codec_status().
  template <typename Scalar>
  [[nodiscard]] TransportStatus read_feedback(BasicFeedbackBlock<Scalar>& feedback,
                                              Deadline deadline) noexcept {
    TransportStatus s = read_once(feedback, deadline);
    while (cfg_.await_echo && s == TransportStatus::kOk && written_ &&
           feedback.sequence_echo != last_sequence_ && TransportClock::now() < deadline) {
      BasicFeedbackBlock<Scalar> again;
      if (read_once(again, deadline) != TransportStatus::kOk) break;  // keep the good block
      feedback = again;
    }
    return s;
  }

  CodecStatus last_codec_status() const noexcept { return codec_status_; }
  const S7TransportConfig& config() const noexcept { return cfg_; }
  /// Raw bytes of the last command written / feedback read.
  const CommandBuffer& command_bytes() const noexcept { return command_buf_; }
  const FeedbackBuffer& feedback_bytes() const noexcept { return feedback_buf_; }

 private:
  template <typename Scalar>
  TransportStatus read_once(BasicFeedbackBlock<Scalar>& feedback, Deadline deadline) noexcept {
    const auto s = client_.read_db(cfg_.feedback_db, cfg_.feedback_offset, feedback_buf_, deadline);
    if (s != TransportStatus::kOk) return s;
    codec_status_ = decode(feedback_buf_, feedback);
    return transport_status(codec_status_);
  }

  S7TransportConfig cfg_;
  S7Client client_;
  CommandBuffer command_buf_{};
  FeedbackBuffer feedback_buf_{};
  CodecStatus codec_status_{CodecStatus::kOk};
  std::int32_t last_sequence_{0};
  bool written_{false};
};

static_assert(PlcTransport<S7Transport, double>);
static_assert(PlcTransport<S7Transport, float>);

}  // namespace rlc
