// SPDX-License-Identifier: MIT
// train_pendulum's JSON config (every field of the real binder) on arbitrary text.
#include <stdexcept>

#include "fuzz_common.hpp"
#include "pggpm/experiment/settings.hpp"

using pggpm::experiment::bind_all;
using pggpm::experiment::Settings;

std::string seed() {
  Settings s;
  pggpm::experiment::ConfigBinder b;
  bind_all(b, s);
  return b.to_json().dump(2);
}

void consume(std::string_view data) {
  Settings s;
  pggpm::experiment::ConfigBinder b;
  bind_all(b, s);
  try {
    b.apply_json_text(std::string(data));
    s.resolve();
    (void)b.to_json().dump();
  } catch (const std::invalid_argument&) {
  }
}
