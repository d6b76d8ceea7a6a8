// Consumer of rlc::scenario: a scenario round-trips through its TOML text.
#include <rlc/scenario/toml.hpp>

int main() {
  const rlc::Scenario s;
  const rlc::Scenario back = rlc::parse_scenario(rlc::to_toml(s));
  return rlc::to_toml(back) == rlc::to_toml(s) ? 0 : 1;
}
