// SPDX-License-Identifier: MIT
// A trained policy for Python: nn::FrozenPolicy loaded from a "POLI" record (what
// train_pendulum writes to policies/<algo>-seed<N>.pggpm), act() on one float32
// observation or a batch of them.

#include <nanobind/stl/string.h>

#include <string>
#include <string_view>

#include "common.hpp"
#include "pggpm/nn/frozen_policy.hpp"

namespace pggpm::python {

void bind_policy(nb::module_& m) {
  nb::class_<nn::FrozenPolicy>(m, "FrozenPolicy")
      .def_static(
          "from_record",
          [](nb::bytes record) {
            nn::PolicyStatus status = nn::PolicyStatus::kOk;
            auto policy = nn::FrozenPolicy::from_record(std::string_view(record.c_str(), record.size()), &status);
            if (!policy) value_error(std::string("policy record refused: ") + nn::policy_status_name(status));
            return new nn::FrozenPolicy(std::move(*policy));
          },
          nb::arg("record"), nb::rv_policy::take_ownership)
      .def_prop_ro("observation_dim", &nn::FrozenPolicy::observation_dim)
      .def_prop_ro("action_dim", &nn::FrozenPolicy::action_dim)
      .def(
          "act",
          [](nn::FrozenPolicy& p, const InF32& observations) {
            const auto d = static_cast<std::size_t>(p.observation_dim());
            const auto a = static_cast<std::size_t>(p.action_dim());
            if (observations.ndim() == 1) {
              expect_size(observations.shape(0), d, "act: observation");
              auto out = new_array<float>({a});
              p.act(observations.data(), out.data);
              return out.array;
            }
            if (observations.ndim() != 2)
              value_error("act: expected one observation (" + std::to_string(d) + ",) or a batch (n, " +
                          std::to_string(d) + ")");
            expect_size(observations.shape(1), d, "act: observation");
            const std::size_t n = observations.shape(0);
            auto out = new_array<float>({n, a});
            for (std::size_t i = 0; i < n; ++i) p.act(observations.data() + i * d, out.data + i * a);
            return out.array;
          },
          nb::arg("observations"));
}

}  // namespace pggpm::python
