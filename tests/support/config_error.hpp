// Configuration-error checks shared by the tests: `make()` must throw
// rlc::ConfigError whose message names `field` and shows `value`.
#pragma once

#include <gtest/gtest.h>
#include <rlc/core/validation.hpp>

#include <string>

namespace rlc::test {

template <typename Make>
void expect_config_error(Make make, const std::string& field, const std::string& value) {
  try {
    make();
    ADD_FAILURE() << "no ConfigError for " << field;
  } catch (const rlc::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(field), std::string::npos) << what;
    EXPECT_NE(what.find(value), std::string::npos) << what;
  }
}

}  // namespace rlc::test
