// The main() of every example: runs the body and turns each kind of failure
// into one line on stderr and an exit code — 2 for a refused command line,
// scenario or output path (nothing was written), 1 for anything else.
#pragma once

#include "cli.hpp"
#include "output.hpp"

#include <rlc/core/validation.hpp>

#include <cstdio>
#include <exception>

namespace rlc::examples {

template <typename Body>
int guarded_main(const char* program, Body&& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s (see --help)\n", program, e.message.c_str());
    return kUsageExit;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.message.c_str());
    return kUsageExit;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return kUsageExit;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace rlc::examples
