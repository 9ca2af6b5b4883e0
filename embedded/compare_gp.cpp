// SPDX-License-Identifier: MIT
// pggpm_compare_gp <transitions.f32> <output.txt> <tolerance>: checks the transition GP
// run elsewhere (the Cortex-M4 image, embedded/cortex_m4/gp.cpp) against this build's
// library running the same code (embedded/gp_check.hpp) on the same transitions.
//   transitions.f32  little-endian float32, kTransitionFloats per transition
//   output.txt       the run's lines "gp basis <m> added <n> projected <n> discarded <n>
//                    replaced <n>" and "g <k> <mean 0> <mean 1> <mean 2> <variance>" (the
//                    floats' IEEE-754 bits in hex); other lines are ignored
// Passes when the basis size and the outcome of every kind of add agree exactly (the
// novelty and replacement decisions were the same) and every prediction is present with
// |got − ref| ≤ tolerance · scale, where the scale of mean output d is the largest |ref|
// of that output over all predictions and the scale of the latent variance is the
// kernel's prior variance α (which bounds it): float rounding in a prediction is
// relative to the size of the quantities it is computed from, not to a mean that happens
// to be near 0. Prints the largest such relative difference and how many predictions are
// not bit-identical, and, as the yardstick for the tolerance, the same measure between
// this build's float model and the same model in double (float's own rounding error).
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "gp_check.hpp"
#include "pggpm/io/file.hpp"

namespace {
constexpr int kValues = 4;  // mean (3) and latent variance per prediction

std::uint32_t bits(float v) {
  std::uint32_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Adds the first `adds` transitions, then appends every prediction (mean, latent
// variance) to `out`.
template <class GP, class T>
pggpm::embedded::AddTally run(GP& gp, const std::vector<float>& transitions, std::uint32_t adds, std::vector<T>& out) {
  const pggpm::embedded::AddTally tally = pggpm::embedded::add_transitions(gp, transitions.data(), adds);
  const std::size_t count = transitions.size() / pggpm::embedded::kTransitionFloats;
  for (std::size_t k = 0; k < count; ++k) {
    typename GP::Output mean;
    const auto variance =
        pggpm::embedded::predict_transition(gp, transitions.data() + k * pggpm::embedded::kTransitionFloats, mean);
    for (int d = 0; d < 3; ++d) out.push_back(static_cast<T>(mean[d]));
    out.push_back(static_cast<T>(variance));
  }
  return tally;
}
}  // namespace

int main(int argc, char** argv) {
  using pggpm::embedded::kTransitionFloats;
  using pggpm::embedded::TransitionGP;
  if (argc != 4) {
    std::fprintf(stderr, "usage: pggpm_compare_gp <transitions.f32> <output.txt> <tolerance>\n");
    return 2;
  }
  try {
    char* end = nullptr;
    const double tolerance = std::strtod(argv[3], &end);
    if (end == argv[3] || *end != '\0' || !(tolerance >= 0)) {
      std::fprintf(stderr, "pggpm_compare_gp: tolerance '%s' is not a number >= 0\n", argv[3]);
      return 2;
    }
    const std::string raw = pggpm::io::read_file(argv[1]);
    const std::size_t record = sizeof(float) * kTransitionFloats;
    if (raw.empty() || raw.size() % record != 0) {
      std::fprintf(stderr, "pggpm_compare_gp: %s: %zu bytes is not a whole number of %zu-byte transitions\n", argv[1],
                   raw.size(), record);
      return 1;
    }
    std::vector<float> transitions(raw.size() / sizeof(float));
    std::memcpy(transitions.data(), raw.data(), raw.size());
    const auto count = static_cast<std::uint32_t>(raw.size() / record);
    const std::uint32_t adds = std::min(count, pggpm::embedded::kGPAdds);

    // The reference: the same model and procedure, with this build's arithmetic.
    // Static storage, as on the target: Eigen's vector loops start where the data is
    // aligned, so a model's rounding depends on its address modulo the vector size, which
    // a static object keeps fixed for this binary (a heap object would not).
    static TransitionGP gp_float(pggpm::embedded::transition_gp_settings(),
                                 pggpm::embedded::transition_gp_kernel<TransitionGP>());
    TransitionGP* gp = &gp_float;
    std::vector<float> reference;
    const pggpm::embedded::AddTally tally = run(*gp, transitions, adds, reference);
    double scale[kValues] = {0, 0, 0, gp->kernel().signal_variance()};
    for (std::size_t i = 0; i < reference.size(); ++i)
      if (i % kValues < 3) scale[i % kValues] = std::max(scale[i % kValues], std::fabs(double{reference[i]}));
    for (double& s : scale) s = std::max(s, 1e-30);  // an output that is 0 throughout compares absolutely
    // The yardstick: the same model in double.
    using Double = pggpm::embedded::TransitionGPDouble;
    static Double exact_gp(pggpm::embedded::transition_gp_settings(), pggpm::embedded::transition_gp_kernel<Double>());
    std::vector<double> exact;
    run(exact_gp, transitions, adds, exact);
    double float_error = 0;
    for (std::size_t i = 0; i < exact.size(); ++i)
      float_error = std::max(float_error, std::fabs(reference[i] - exact[i]) / scale[i % kValues]);
    std::printf(
        "pggpm_compare_gp: this build's float model against the same in double: largest relative "
        "difference %.3g\n",
        float_error);

    std::vector<int> seen(count, 0);
    std::vector<float> got(reference.size());
    bool summary = false, summary_ok = false;
    std::istringstream lines(pggpm::io::read_file(argv[2]));
    std::string line;
    while (std::getline(lines, line)) {
      unsigned long long k = 0;
      std::uint32_t b[kValues] = {0, 0, 0, 0};
      unsigned long m = 0, n[4] = {0, 0, 0, 0};
      if (std::sscanf(line.c_str(), "gp basis %lu added %lu projected %lu discarded %lu replaced %lu", &m, &n[0], &n[1],
                      &n[2], &n[3]) == 5) {
        summary = true;
        summary_ok = m == static_cast<unsigned long>(gp->size());
        for (int i = 0; i < 4; ++i) summary_ok = summary_ok && n[i] == tally.outcomes[i];
        std::printf(
            "pggpm_compare_gp: basis %lu (here %lld), added %lu projected %lu discarded %lu replaced %lu "
            "(here %u %u %u %u)\n",
            m, static_cast<long long>(gp->size()), n[0], n[1], n[2], n[3], tally.outcomes[0], tally.outcomes[1],
            tally.outcomes[2], tally.outcomes[3]);
        continue;
      }
      if (std::sscanf(line.c_str(), "g %llu %" SCNx32 " %" SCNx32 " %" SCNx32 " %" SCNx32, &k, &b[0], &b[1], &b[2],
                      &b[3]) != 1 + kValues)
        continue;
      if (k >= count) {
        std::fprintf(stderr, "pggpm_compare_gp: prediction %llu, but there are only %u\n", k, count);
        return 1;
      }
      std::memcpy(&got[k * kValues], b, sizeof b);
      ++seen[k];
    }
    if (!summary_ok)
      std::fprintf(stderr, "pggpm_compare_gp: %s\n",
                   summary ? "the basis or the add outcomes differ from the library's"
                           : "no \"gp basis ...\" line in the output");
    std::size_t missing = 0, differ = 0, bad = 0;
    double worst[kValues] = {0, 0, 0, 0};
    for (std::uint32_t k = 0; k < count; ++k) {
      if (seen[k] != 1) {
        ++missing;
        continue;
      }
      bool identical = true;
      for (int v = 0; v < kValues; ++v) {
        const std::size_t i = std::size_t{k} * kValues + static_cast<std::size_t>(v);
        identical = identical && bits(got[i]) == bits(reference[i]);
        const double diff = std::fabs(static_cast<double>(got[i]) - reference[i]);
        if (!(diff <= tolerance * scale[v])) ++bad;
        if (!(diff / scale[v] <= worst[v])) worst[v] = diff / scale[v];
      }
      if (!identical) ++differ;
    }
    std::printf(
        "pggpm_compare_gp: %u predictions, %zu not bit-identical, largest relative difference mean %.3g %.3g %.3g "
        "(scales %.3g %.3g %.3g), variance %.3g (scale %.3g); tolerance %.3g, %zu missing or repeated, %zu "
        "outside\n",
        count, differ, worst[0], worst[1], worst[2], scale[0], scale[1], scale[2], worst[3], scale[3], tolerance,
        missing, bad);
    return summary_ok && missing == 0 && bad == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pggpm_compare_gp: %s\n", e.what());
    return 1;
  }
}
