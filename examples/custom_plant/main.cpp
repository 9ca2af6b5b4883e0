// SPDX-License-Identifier: MIT
// custom_plant: PGGPM against DDPG on a plant of your own (cart.hpp), built against an
// installed pggpm (CMakeLists.txt: find_package(pggpm COMPONENTS experiment)).
//
//   custom_plant [out] [seeds] [episodes]     defaults: out/cart 0-9 30
//
// Writes what train_pendulum writes into `out` (which must be empty, or hold this run to
// resume: docs/experiment.md) and prints the summary table. Exit status 0 when every run
// finished, 1 otherwise. docs/custom-environment.md walks through it.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "cart.hpp"

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "out/cart";
  const std::string seeds = argc > 2 ? argv[2] : "0-9";
  long episodes = 30;
  if (argc > 3) {
    char* end = nullptr;
    episodes = std::strtol(argv[3], &end, 10);
    if (end == argv[3] || *end != '\0' || episodes < 1 || episodes > 1000000) {
      std::fprintf(stderr, "custom_plant: episodes must be an integer in 1..1000000 (got '%s')\n", argv[3]);
      return 1;
    }
  }
  if (argc > 4) {
    std::fprintf(stderr, "usage: custom_plant [out] [seeds] [episodes]\n");
    return 1;
  }
  try {
    const pggpm::experiment::Result r = train_cart(out, seeds, static_cast<int>(episodes));
    for (const std::string& f : r.failed) std::fprintf(stderr, "custom_plant: run %s\n", f.c_str());
    if (r.summary) std::printf("%s", pggpm::experiment::summary_table(*r.summary).c_str());
    std::printf("%zu runs in %.1f s; outputs in %s/\n", r.runs.size(), r.total_wall_seconds, out.c_str());
    return r.ok() ? 0 : 1;
  } catch (const std::exception& e) {  // a bad seed list, an output directory in use, ...
    std::fprintf(stderr, "custom_plant: %s\n", e.what());
    return 1;
  }
}
