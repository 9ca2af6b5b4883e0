// SPDX-License-Identifier: MIT
#pragma once
// JSON numbers for the experiment's files (config.json, summary.json): JSON cannot hold
// infinities or NaN, so infinities are written as the strings "inf"/"-inf" (which the
// apps' config binder reads back) and NaN as null.

#include <cmath>
#include <nlohmann/json.hpp>

namespace pggpm::experiment {

inline nlohmann::json json_number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return nullptr;
  return v;
}

}  // namespace pggpm::experiment
