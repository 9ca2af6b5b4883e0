// SPDX-License-Identifier: MIT
#pragma once
// A FrozenPolicy (nn/frozen_policy.hpp) as one self-contained C99 header, for firmware
// written in C: the packed parameter block as a `static const float` array (it goes to
// flash), the sizes as macros, and a forward function,
//
//   static inline void <name>_act(const float *observation, float *action);
//
// that needs nothing but <math.h> (tanhf) and 2 × (widest layer) floats of stack:
// no allocation, no initialisation, no C++ runtime, reentrant. Every weight is written
// as a hexadecimal float literal, so the header holds the policy's floats bit for bit.
//
// The same array is what FrozenPolicy::from_parameters takes, so C++ firmware can run
// the library's kernel on it in place (the Cortex-M4 image in embedded/cortex_m4 does).
// The C forward function sums each row in column order (one chain); the library's
// kernel spreads a row over several chains whose count depends on the vector width, so
// the two agree to rounding, not bit for bit (docs/deployment.md gives the measured
// difference). Training side: returns a std::string, checks its arguments with
// PGGPM_ENSURE.

#include <cctype>
#include <cstddef>
#include <cstdio>
#include <string>

#include "pggpm/core/assert.hpp"
#include "pggpm/nn/frozen_policy.hpp"

namespace pggpm::nn {

/// The longest `name` export_c_header() takes: with the longest suffix it appends
/// ("_HIDDEN_ACTIVATION", 18 characters) every identifier stays within the 63 initial
/// characters C99 guarantees significant (C99 5.2.4.1).
inline constexpr std::size_t kMaxExportNameLength = 63 - 18;

/// The C99 header for `policy`; `name` (a C identifier of at most kMaxExportNameLength
/// characters) prefixes every symbol and, upper-cased, every macro. `source` is quoted
/// in the header's first comment.
inline std::string export_c_header(const FrozenPolicy& policy, const std::string& name, const std::string& source) {
  PGGPM_ENSURE(!name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_'),
               "export_c_header: '%s' is not a C identifier", name.c_str());
  for (char ch : name)
    PGGPM_ENSURE(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_',
                 "export_c_header: '%s' is not a C identifier", name.c_str());
  PGGPM_ENSURE(name.size() <= kMaxExportNameLength,
               "export_c_header: the name has %zu characters, at most %zu (so that every identifier stays within the "
               "63 characters C99 keeps significant)",
               name.size(), kMaxExportNameLength);
  std::string upper = name;
  for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));

  std::string out;
  // Each line is formatted at its full length (a fixed buffer would cut long names).
  auto emit = [&](const char* fmt, auto... args) {
    const int n = std::snprintf(nullptr, 0, fmt, args...);
    PGGPM_ASSERT(n >= 0);
    const std::size_t at = out.size();
    out.resize(at + static_cast<std::size_t>(n) + 1);
    std::snprintf(&out[at], static_cast<std::size_t>(n) + 1, fmt, args...);
    out.resize(at + static_cast<std::size_t>(n));
  };
  const int layers = policy.num_layers();
  const float* base = policy.parameters();
  int widest = 0;
  for (int l = 1; l <= layers; ++l) widest = policy.size(l) > widest ? policy.size(l) : widest;
  widest = detail::padded_rows(widest);

  out += "/* " + name + ".h: a pggpm policy (nn::FrozenPolicy) as one self-contained C99 header.\n";
  out += "   Exported by nn/export_c.hpp from " + source + "; do not edit.\n   Sizes {";
  for (int l = 0; l <= layers; ++l) emit(l ? ", %d" : "%d", policy.size(l));
  emit("}, hidden %s, output %s.\n", activation_name(policy.hidden_activation()),
       activation_name(policy.output_activation()));
  out += "   " + name + "_act(observation, action): action = pi(observation); no allocation, reentrant,\n";
  emit("   %d floats of stack. */\n", 2 * widest);
  emit("#ifndef %s_H\n#define %s_H\n\n#include <math.h>\n\n", upper.c_str(), upper.c_str());
  emit("#define %s_OBSERVATION_DIM %d\n", upper.c_str(), policy.observation_dim());
  emit("#define %s_ACTION_DIM %d\n", upper.c_str(), policy.action_dim());
  emit("#define %s_NUM_LAYERS %d\n", upper.c_str(), layers);
  emit("#define %s_HIDDEN_ACTIVATION %d /* 0 identity, 1 relu, 2 tanh */\n", upper.c_str(),
       static_cast<int>(policy.hidden_activation()));
  emit("#define %s_OUTPUT_ACTIVATION %d\n", upper.c_str(), static_cast<int>(policy.output_activation()));
  emit("#define %s_PARAMETER_COUNT %zu\n\n", upper.c_str(), policy.parameter_count());
  emit("static const int %s_sizes[%d] = {", name.c_str(), layers + 1);
  for (int l = 0; l <= layers; ++l) emit(l ? ", %d" : "%d", policy.size(l));
  out += "};\n\n";
  out +=
      "/* nn::FrozenPolicy's packed parameter block: per layer W (panels of up to 128 rows\n"
      "   padded to 16, columns contiguous; row-major below 16 rows) and b, then the action\n"
      "   center and scale; every segment 16 floats aligned. */\n";
  emit("static const float %s_parameters[%zu] = {\n", name.c_str(), policy.parameter_count());
  for (std::size_t k = 0; k < policy.parameter_count(); ++k) {
    emit("%a", static_cast<double>(base[k]));
    out += k + 1 < policy.parameter_count() ? ((k + 1) % 6 == 0 ? "f,\n" : "f, ") : "f\n";
  }
  out += "};\n\n";

  // One loop per layer over its packed rows (each a single chain in column order).
  emit("static inline void %s_act(const float *observation, float *action) {\n", name.c_str());
  emit("  float buffer[2][%d];\n  const float *x = observation;\n  int i, j;\n", widest);
  for (int l = 0; l < layers; ++l) {
    const detail::MatVecLayer& L = policy.packed_layer(l);
    const long w = static_cast<long>(L.w - base), b = static_cast<long>(L.b - base);
    const int act = static_cast<int>(L.activation);
    emit("  { /* layer %d: %d -> %d */\n", l, L.in, L.out);
    emit("    float *y = buffer[%d];\n", l % 2);
    emit("    for (i = 0; i < %d; ++i) {\n", L.out);
    emit("      float s = %s_parameters[%ld + i];\n", name.c_str(), b);
    if (L.layout == detail::MatVecLayout::kRowMajor) {
      emit("      for (j = 0; j < %d; ++j) s += %s_parameters[%ld + i * %d + j] * x[j];\n", L.in, name.c_str(), w,
           L.in);
    } else {
      // Panel p holds rows [128p, 128p + rows_p): W(i, j) at w + 128p·in + j·rows_p + (i − 128p).
      const int rows = detail::padded_rows(L.out);
      emit("      const int r0 = i / %d * %d;\n", detail::kPanelRows, detail::kPanelRows);
      emit("      const int panel = %d - r0 < %d ? %d - r0 : %d;\n", rows, detail::kPanelRows, rows,
           detail::kPanelRows);
      emit("      const float *col = %s_parameters + %ld + r0 * %d + (i - r0);\n", name.c_str(), w, L.in);
      emit("      for (j = 0; j < %d; ++j) s += col[j * panel] * x[j];\n", L.in);
    }
    if (act == 1) out += "      y[i] = s < 0.0f ? 0.0f : s;\n";
    else if (act == 2) out += "      y[i] = tanhf(s);\n";
    else out += "      y[i] = s;\n";
    out += "    }\n    x = y;\n  }\n";
  }
  const long center = static_cast<long>(policy.action_center_data() - base);
  const long scale = static_cast<long>(policy.action_scale_data() - base);
  emit("  for (i = 0; i < %d; ++i) action[i] = %s_parameters[%ld + i] + %s_parameters[%ld + i] * x[i];\n",
       policy.action_dim(), name.c_str(), center, name.c_str(), scale);
  out += "}\n\n#endif\n";
  return out;
}

}  // namespace pggpm::nn
