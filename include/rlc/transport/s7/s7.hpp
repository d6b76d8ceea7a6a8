// S7 transport: the data blocks' S7 byte layout and codec, the S7 protocol
// (ISO-on-TCP), the S7 client and PlcTransport (POSIX sockets). No plant: the
// stand-in PLCs are in rlc/virtual_plc/. CMake: rlc::s7.
#pragma once

#include "rlc/transport/s7/big_endian.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/transport/s7/s7_client.hpp"
#include "rlc/transport/s7/s7_protocol.hpp"
#include "rlc/transport/s7/s7_transport.hpp"
#include "rlc/transport/transport.hpp"
