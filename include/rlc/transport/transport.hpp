// Transport component: PLC data blocks (layout + codec), the PlcTransport
// concept, and the S7 client/transport (ISO-on-TCP, POSIX sockets).
// Layout for the PLC programmer: docs/s7-data-blocks.md.
#pragma once

#include "rlc/transport/big_endian.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/s7_client.hpp"
#include "rlc/transport/s7_protocol.hpp"
#include "rlc/transport/s7_transport.hpp"
#include "rlc/transport/simulated_plc.hpp"
#include "rlc/transport/status.hpp"
