// SPDX-License-Identifier: MIT
// pggpm.train on LunarLanderContinuous-v3, when the package was built with Box2D.
#include "train_on.hpp"

#ifdef PGGPM_HAVE_BOX2D
#include "pggpm/envs/lunar_lander.hpp"
#endif

namespace pggpm::python {

TrainOutcome train_lunar_lander(experiment::Settings& s, TrainCall& call) {
#ifdef PGGPM_HAVE_BOX2D
  return train_on<envs::LunarLander>(s, call);
#else
  (void)s;
  (void)call;
  throw nb::value_error(
      "invalid configuration: this build of pggpm has no Box2D environments (build it with libbox2d-dev installed)");
#endif
}

}  // namespace pggpm::python
