// SPDX-License-Identifier: MIT
#pragma once
// The activations a dense layer can apply, as a plain enumeration with no dependencies,
// so a target-side header (nn/frozen_policy.hpp) can name them. Their definitions and
// derivatives are in nn/activation.hpp.

#include <cstdint>

namespace pggpm::nn {

enum class Activation : std::uint8_t { kIdentity = 0, kReLU = 1, kTanh = 2 };

inline const char* activation_name(Activation a) {
  switch (a) {
    case Activation::kIdentity: return "identity";
    case Activation::kReLU: return "relu";
    case Activation::kTanh: return "tanh";
  }
  return "?";
}

}  // namespace pggpm::nn
