// SPDX-License-Identifier: MIT
// pggpm._core.train: the library's experiment (experiment/run.hpp) from a configuration in
// config.json's keys (experiment/settings.hpp), as train_pendulum runs it from its flags:
// the same run directory, CSVs, checkpoints, summary.json and resume. python/pggpm/train.py
// turns the caller's dict into the JSON text and the progress into a display.

#include <nanobind/stl/string.h>

#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "common.hpp"
#include "train.hpp"

namespace pggpm::python {

namespace {

/// The environments pggpm.train runs, one line each: defaults (experiment/settings.hpp) and
/// the instantiation of train_on.hpp for them (train_<env>.cpp).
struct Registered {
  const experiment::EnvDefaults& defaults;
  TrainOutcome (*train)(experiment::Settings&, TrainCall&);
};
const Registered kEnvironments[] = {
    {experiment::kPendulumDefaults, train_pendulum},
    {experiment::kLunarLanderDefaults, train_lunar_lander},
    {experiment::kMountainCarDefaults, train_mountain_car},
};
static_assert(std::size(kEnvironments) == std::size(experiment::kEnvDefaults), "an environment without its training");

/// The configuration's "env" (default: the first registered), read before binding because
/// the defaults of every other key depend on it.
const Registered& requested_env(const std::string& config_json) {
  std::string env = kEnvironments[0].defaults.name;
  try {
    const nlohmann::json j = nlohmann::json::parse(config_json);
    if (j.is_object() && j.contains("env")) {
      if (!j["env"].is_string()) throw nb::value_error("config key 'env': expected a string");
      env = j["env"].get<std::string>();
    }
  } catch (const nlohmann::json::exception&) {
    // apply_json_text() names what is wrong with the text
  }
  for (const Registered& r : kEnvironments)
    if (env == r.defaults.name) return r;
  throw nb::value_error(("config key 'env': unknown environment '" + experiment::detail::excerpt(env) + "' (expected " +
                         experiment::env_names() + ")")
                            .c_str());
}

nb::dict train(const std::string& config_json, const std::string& out, unsigned jobs, int checkpoint_every, bool resume,
               bool overwrite, nb::object progress) {
  const Registered& environment = requested_env(config_json);
  const experiment::EnvDefaults& defaults = environment.defaults;
  experiment::Settings s(defaults);
  experiment::ConfigBinder binder;
  bind_all(binder, s);
  try {
    binder.apply_json_text(config_json, "config");
  } catch (const std::invalid_argument& e) {
    throw nb::value_error(e.what());
  }
  TrainCall call;
  experiment::Options& o = call.options;
  o.out = out;
  o.jobs = jobs;
  o.checkpoint_every = checkpoint_every;
  o.resume = resume;
  o.overwrite = overwrite;
  o.program = "pggpm.train";
  o.config_text = binder.to_json().dump(2) + "\n";
  if (resume) o.config_text = experiment::resumable_config_text(defaults, out, o.config_text);
  call.progress = std::move(progress);
  TrainOutcome outcome = environment.train(s, call);
  const experiment::Result& r = outcome.result;
  std::string failed;
  for (const std::string& f : r.failed) failed += "\n  " + f;
  if (outcome.interrupted_by_user) {  // Ctrl-C stops the caller's script too, as Python's own code would
    const std::string what = r.interrupted ? "the runs are checkpointed: continue with resume=True, out='" + out + "'"
                                           : "every run had finished its last episode: out='" + out + "' is complete";
    PyErr_SetString(PyExc_KeyboardInterrupt, ("pggpm.train: interrupted; " + what).c_str());
    throw nb::python_error();
  }
  if (r.interrupted) throw std::runtime_error("pggpm.train: the runs were stopped before they finished");
  if (!r.summary) throw std::runtime_error("pggpm.train: every run failed:" + failed);
  nlohmann::json j = experiment::comparison_json(*r.summary, r.agent, r.matched, r.total_wall_seconds, r.jobs);
  j["failed"] = r.failed;
  j["out"] = out;
  return nb::cast<nb::dict>(nb::module_::import_("json").attr("loads")(j.dump()));
}

}  // namespace

void bind_train(nb::module_& m) {
  m.def("train", &train, nb::arg("config_json"), nb::arg("out"), nb::arg("jobs"), nb::arg("checkpoint_every"),
        nb::arg("resume"), nb::arg("overwrite"), nb::arg("progress").none(),
        "Runs the experiment configured by `config_json` (config.json's keys) into `out`; returns its summary.");
}

}  // namespace pggpm::python
