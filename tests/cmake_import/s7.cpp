// Consumer of rlc::s7: the S7 link and the fixed-rate runner (sockets, threads).
#include <rlc/runtime/fixed_rate_runner.hpp>
#include <rlc/transport/s7/s7.hpp>

int main() {
  // The S7 transport satisfies the loop's transport concept; the runner's
  // config validates (a period of 1 ms).
  static_assert(rlc::PlcTransport<rlc::S7Transport, double>);
  rlc::RunnerConfig runner;
  runner.validate();
  rlc::CommandBuffer bytes{};
  return rlc::encode(rlc::CommandBlock{}, bytes) == rlc::CodecStatus::kOk ? 0 : 1;
}
