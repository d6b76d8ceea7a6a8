#include "s7_server.hpp"

#include <snap7_libmain.h>

namespace rlc {
namespace examples {
namespace {

// Snap7's data callback: DB areas in bytes only (what rlc's client sends).
int on_rw_area(void* server, int /*sender*/, int operation, PS7Tag tag, void* data) {
  if (tag->Area != S7AreaDB || tag->WordLen != S7WLByte) return 1;
  return static_cast<const S7Server*>(server)->handle(operation == OperationWrite, tag->DBNumber,
                                                      tag->Start, tag->Size,
                                                      static_cast<std::uint8_t*>(data))
             ? 0
             : 1;
}

}  // namespace

S7Server::S7Server(Job job, void* user) : job_(job), user_(user), server_(Srv_Create()) {
  Srv_SetRWAreaCallback(server_, on_rw_area, this);
}

S7Server::~S7Server() {
  Srv_Stop(server_);
  Srv_Destroy(server_);
}

std::string S7Server::start(const std::string& host, std::uint16_t port) {
  Srv_SetParam(server_, p_u16_LocalPort, &port);
  const int rc = Srv_StartTo(server_, host.c_str());
  if (rc == 0) return {};
  char text[256];
  Srv_ErrorText(rc, text, sizeof text);
  return text;
}

void S7Server::stop() {
  Srv_Stop(server_);
}

}  // namespace examples
}  // namespace rlc
