// SPDX-License-Identifier: MIT
// train_pendulum --env lunar_lander: LunarLanderContinuous-v3, when this build has the Box2D
// environments (pggpm::box2d_envs); otherwise a message that says so.
#include "train_on.hpp"

#ifdef PGGPM_HAVE_BOX2D
#include "pggpm/envs/lunar_lander.hpp"
#endif

namespace pggpm::apps::train_pendulum {

#ifdef PGGPM_HAVE_BOX2D
int train_lunar_lander(Settings& s, experiment::Options o, bool plot, const Registered& reg) {
  return train_on<envs::LunarLander>(s, std::move(o), plot, reg);
}
#else
int train_lunar_lander(Settings&, experiment::Options, bool, const Registered&) {
  std::fprintf(stderr,
               "train_pendulum: invalid configuration: this build has no Box2D environments (pggpm::box2d_envs "
               "was not built: install libbox2d-dev and reconfigure)\n");
  return kExitBadInput;
}
#endif

}  // namespace pggpm::apps::train_pendulum
