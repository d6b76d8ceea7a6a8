// Transport component, transport-neutral part: the PLC data blocks (decoded
// contents), the PlcTransport concept and the transport statuses. The S7
// byte layout, the S7 link (POSIX sockets) and the stand-in S7 PLC live in
// rlc/transport/s7/ (umbrella rlc/transport/s7/s7.hpp).
#pragma once

#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/status.hpp"
