// Transport component: PLC data blocks, the PlcTransport concept, the
// simulated PLC, and (for now) the S7 client/transport in rlc/transport/s7/.
// Layout for the PLC programmer: docs/s7-data-blocks.md.
#pragma once

#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/s7/s7.hpp"
#include "rlc/transport/simulated_plc.hpp"
#include "rlc/transport/status.hpp"
