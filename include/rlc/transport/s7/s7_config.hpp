// The S7 link's settings, apart from the socket code that uses them: a
// scenario holds them without pulling in the client (s7_client.hpp).
#pragma once

#include "rlc/transport/s7/s7_protocol.hpp"

#include <chrono>
#include <cstdint>
#include <string>

namespace rlc {

/// Connection parameters of an S7Client.
struct S7ClientConfig {
  std::string host{"127.0.0.1"};  ///< IPv4 address or host name (resolved once, at construction)
  std::uint16_t port{102};        ///< ISO-on-TCP port
  s7::ConnectionType connection_type{s7::ConnectionType::kPG};
  int rack{0};                                      ///< 0..7 (S7-1200/1500: 0)
  int slot{1};                                      ///< 0..31 (S7-1200/1500: 1; S7-300: 2)
  std::uint16_t local_tsap{0x0100};                 ///< calling TSAP
  std::uint16_t requested_pdu{480};                 ///< PDU length asked for in Setup Communication
  std::chrono::milliseconds connect_timeout{3000};  ///< used by connect() without a deadline
  std::chrono::milliseconds stale_reply_timeout{1000};  ///< wait for a timed-out job's reply
  bool auto_reconnect{true};  ///< reconnect on the next call after the link dropped
  std::chrono::milliseconds reconnect_interval{200};  ///< min. time between automatic attempts
};

/// Where the blocks live on the PLC, and how S7Transport reads them.
struct S7TransportConfig {
  S7ClientConfig client{};
  std::uint16_t command_db{100};     ///< DB holding the command block
  std::uint32_t command_offset{0};   ///< byte offset of the block inside it (even)
  std::uint16_t feedback_db{101};    ///< DB holding the feedback block
  std::uint32_t feedback_offset{0};  ///< byte offset of the block inside it (even)
  /// read_feedback reads again, until its deadline, while the block does not
  /// echo the last command written: for a PLC that answers within the period
  /// but not always before the next read. The last good block is returned
  /// when the deadline comes first (the loop then sees the lag).
  bool await_echo{false};
};

}  // namespace rlc
