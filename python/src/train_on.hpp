// SPDX-License-Identifier: MIT
#pragma once
// The definition of pggpm::python::train_on (train.hpp), included by train_<env>.cpp only.

#include <atomic>
#include <chrono>
#include <exception>
#include <future>
#include <optional>
#include <string>
#include <utility>

#include <nanobind/stl/string.h>

#include "train.hpp"

namespace pggpm::python {

template <class Env>
TrainOutcome train_on(experiment::Settings& s, TrainCall& call, experiment::Environment<Env> environment) {
  const experiment::Spec spec = s.spec();
  experiment::Options o = call.options;
  std::atomic<bool> stop{false};
  o.stop = &stop;
  // The callable's first exception, kept (and destroyed) with the GIL held.
  std::optional<nb::python_error> callback_error;
  std::optional<experiment::ProgressPrinter> printer;
  if (!call.progress.is_none()) {
    printer.emplace([&](const std::string& text, bool final) {
      nb::gil_scoped_acquire gil;
      if (callback_error) return;
      try {
        call.progress(text, final);
      } catch (nb::python_error& e) {
        callback_error.emplace(std::move(e));
        stop.store(true);
      }
    });
    o.progress = &*printer;
  }
  experiment::Plan plan;
  try {
    plan = experiment::plan<Env>(spec, o);
  } catch (const std::exception& e) {
    throw nb::value_error(("invalid configuration: " + std::string(e.what())).c_str());
  }
  TrainOutcome outcome;
  {
    nb::gil_scoped_release released;
    auto done = std::async(std::launch::async, [&] { return experiment::run<Env>(spec, o, environment, plan); });
    while (done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      nb::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {  // KeyboardInterrupt (or another handler's exception)
        PyErr_Clear();
        outcome.interrupted_by_user = true;
        stop.store(true);
      }
    }
    outcome.result = done.get();  // run() reports failures in Result; anything else is rethrown
  }
  if (callback_error) throw std::move(*callback_error);
  return outcome;
}

}  // namespace pggpm::python
