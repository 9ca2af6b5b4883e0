// SPDX-License-Identifier: MIT
// The environments for Python: one binding per environment type, written once for any
// type that follows the environment contract (include/pggpm/envs/environment.hpp), and
// a vectorised form that steps N environments in one call, optionally on threads. The
// gymnasium classes around them are in python/pggpm/envs.py and python/pggpm/vector.py.
//
// Observations leave as float32 arrays: the environments' observations are doubles
// rounded to float32 (gymnasium's dtype), so the conversion is exact. Actions come in as
// float64 or float32 arrays (float32 converts exactly). A non-finite action raises
// ValueError and leaves the environment as it was (the environments' own check).

#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common.hpp"
#include "pggpm/envs/environment.hpp"
#include "pggpm/envs/mountain_car.hpp"
#include "pggpm/envs/pendulum.hpp"
#ifdef PGGPM_HAVE_BOX2D
#include "pggpm/envs/lunar_lander.hpp"
#endif

namespace pggpm::python {
namespace {

template <class Env>
nb::object observation_array(const typename Env::Observation& o) {
  auto a = new_array<float>({static_cast<std::size_t>(Env::kObservationDim)});
  for (int i = 0; i < Env::kObservationDim; ++i) a.data[i] = static_cast<float>(o(i));
  return a.array;
}

/// The action from any real array-like (an ndarray of float64 or float32 is read in place,
/// anything else converted by NumPy): TypeError unless it holds real numbers, ValueError
/// unless it has action_dim entries in at most one dimension.
template <class Env>
typename Env::Action action_of(nb::handle h, const char* env_name, bool* float32 = nullptr) {
  PyArrayObject* array = nullptr;
  nb::object converted;
  const auto real = [](int type) {
    return PyTypeNum_ISINTEGER(type) || PyTypeNum_ISFLOAT(type) || PyTypeNum_ISBOOL(type);
  };
  if (PyArray_Check(h.ptr()) && real(PyArray_TYPE(reinterpret_cast<PyArrayObject*>(h.ptr())))) {
    array = reinterpret_cast<PyArrayObject*>(h.ptr());
  } else if (!h.is_none() && !PyUnicode_Check(h.ptr()) && !PyBytes_Check(h.ptr()) && !PyArray_Check(h.ptr())) {
    converted = nb::steal(PyArray_FROMANY(h.ptr(), NPY_FLOAT64, 0, 1, NPY_ARRAY_CARRAY));
    if (!converted.is_valid()) PyErr_Clear();
    else array = reinterpret_cast<PyArrayObject*>(converted.ptr());
  }
  if (array == nullptr)
    throw nb::type_error(
        (std::string(env_name) + ".step: the action must be an array of real numbers, got " + nb::inst_name(h).c_str())
            .c_str());
  if (PyArray_SIZE(array) != Env::kActionDim || PyArray_NDIM(array) > 1)
    value_error(std::string(env_name) + ".step: the action must have shape (" + std::to_string(Env::kActionDim) +
                ",), got " + std::to_string(PyArray_SIZE(array)) + " values in " + std::to_string(PyArray_NDIM(array)) +
                " dimensions");
  typename Env::Action action;
  const int type = PyArray_TYPE(array);
  if (float32 != nullptr) *float32 = type == NPY_FLOAT32;
  for (int i = 0; i < Env::kActionDim; ++i) {
    const void* p = PyArray_NDIM(array) == 0 ? PyArray_DATA(array) : PyArray_GETPTR1(array, i);
    if (type == NPY_FLOAT64) action(i) = *static_cast<const double*>(p);
    else if (type == NPY_FLOAT32) action(i) = static_cast<double>(*static_cast<const float*>(p));
    else {
      nb::object item = nb::steal(PyArray_GETITEM(array, static_cast<const char*>(p)));
      action(i) = PyFloat_AsDouble(item.ptr());
    }
  }
  return action;
}

template <class Env>
nb::tuple step(Env& env, nb::handle action, const char* env_name) {
  typename Env::Result r;
  if constexpr (std::is_same_v<Env, envs::MountainCarContinuous>) {
    // gymnasium's arithmetic differs between float32 and float64 action arrays: step as the
    // array given (anything else is read as float64, as np.asarray reads Python floats).
    bool float32 = false;
    const auto a = action_of<Env>(action, env_name, &float32);
    r = env.step(a, float32 ? envs::MountainCarActionDtype::kFloat32 : envs::MountainCarActionDtype::kFloat64);
  } else {
    r = env.step(action_of<Env>(action, env_name));
  }
  return nb::make_tuple(observation_array<Env>(r.observation), r.reward, r.terminated, r.truncated);
}

/// The methods every environment has; `name` is its gymnasium id.
template <class Env>
nb::class_<Env> bind_env(nb::module_& m, const char* cls, const char* name) {
  nb::class_<Env> c(m, cls);
  c.def_ro_static("observation_dim", &Env::kObservationDim)
      .def_ro_static("action_dim", &Env::kActionDim)
      .def_ro_static("max_episode_steps", &Env::kMaxEpisodeSteps)
      .def(
          "step", [name](Env& e, nb::handle a) { return step(e, a, name); }, nb::arg("action").none())
      .def("observation", [](const Env& e) { return observation_array<Env>(e.observation()); })
      .def_prop_ro("elapsed_steps", &Env::elapsed_steps)
      .def("action_low",
           [](const Env& e) {
             return std::vector<double>(e.action_low().data(), e.action_low().data() + Env::kActionDim);
           })
      .def("action_high",
           [](const Env& e) {
             return std::vector<double>(e.action_high().data(), e.action_high().data() + Env::kActionDim);
           })
      .def("save",
           [](const Env& e) {
             io::BinaryWriter w("ENVS", 1);
             e.save(w);
             const std::string record = w.finish();
             return nb::bytes(record.data(), record.size());
           })
      .def("load", [](Env& e, nb::bytes record) {
        io::BinaryReader r(std::string_view(record.c_str(), record.size()), "ENVS", 1, "environment state");
        e.load(r);
        r.expect_end();
      });
  return c;
}

// ---------------------------------------------------------------------------------------
// N environments stepped in one call. Threads: a pool started once; each step hands
// every worker a contiguous slice of the environments and waits for all of them. The
// environments are independent and each is stepped by exactly one thread, so the
// results do not depend on the number of threads.

class WorkerPool {
 public:
  explicit WorkerPool(int threads) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { loop(t); });
    count_ = threads;
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      ++generation_;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return count_; }

  /// Runs job(t) for t = 0 … threads − 1, job(0) on the calling thread; returns when all are done.
  template <class Job>
  void run(const Job& job) {
    if (count_ == 1) {
      job(0);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = [&job](int t) { job(t); };
      pending_ = count_ - 1;
      ++generation_;
    }
    wake_.notify_all();
    job(0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }

 private:
  void loop(int t) {
    std::uint64_t seen = 0;
    for (;;) {
      std::function<void(int)> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        if (stop_) return;
        job = job_;
      }
      job(t);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --pending_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::function<void(int)> job_;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  int count_ = 1;
  bool stop_ = false;
};

template <class Env>
class VectorEnv {
 public:
  static constexpr int kObs = Env::kObservationDim;
  static constexpr int kAct = Env::kActionDim;

  VectorEnv(int num_envs, int threads) {
    if (num_envs < 1 || num_envs > 1000000)
      value_error("num_envs must be in [1, 1000000], got " + std::to_string(num_envs));
    if (threads < 1 || threads > 256) value_error("threads must be in [1, 256], got " + std::to_string(threads));
    envs_.resize(static_cast<std::size_t>(num_envs));
    needs_reset_.assign(static_cast<std::size_t>(num_envs), 0);
    pool_ = std::make_unique<WorkerPool>(std::min(threads, num_envs));
  }

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int threads() const { return pool_->threads(); }

  /// Resets every environment: environment i with seed + i when a seed is given
  /// (gymnasium's vector convention), else continuing its own stream.
  nb::object reset(std::optional<std::uint64_t> seed) {
    const std::size_t n = envs_.size();
    auto obs = new_array<float>({n, static_cast<std::size_t>(kObs)});
    float* out = obs.data;
    {
      nb::gil_scoped_release release;
      for_slices([&](std::size_t i) {
        const auto o = seed ? envs_[i].reset(*seed + i) : envs_[i].reset();
        write(o, out + i * kObs);
        needs_reset_[i] = 0;
      });
    }
    return obs.array;
  }

  /// One step of every environment (actions: num_envs × action_dim). An environment whose
  /// episode ended at the previous step is reset instead, and reports reward 0 and neither
  /// flag (gymnasium's NEXT_STEP autoreset).
  nb::tuple step(const InF64& actions) {
    const std::size_t n = envs_.size();
    if (actions.ndim() != 2 || actions.shape(0) != n || actions.shape(1) != static_cast<std::size_t>(kAct))
      value_error("step: actions must have shape (" + std::to_string(n) + ", " + std::to_string(kAct) + ")");
    const double* a = actions.data();
    for (std::size_t k = 0; k < n * kAct; ++k)
      if (!std::isfinite(a[k]))
        value_error("step: action " + std::to_string(k / kAct) + " holds a non-finite value (" + std::to_string(a[k]) +
                    ")");
    auto obs = new_array<float>({n, static_cast<std::size_t>(kObs)});
    auto rewards = new_array<double>({n});
    auto terminated = new_array<bool>({n});
    auto truncated = new_array<bool>({n});
    float* o = obs.data;
    double* r = rewards.data;
    bool* te = terminated.data;
    bool* tr = truncated.data;
    {
      nb::gil_scoped_release release;
      for_slices([&](std::size_t i) {
        if (needs_reset_[i]) {
          write(envs_[i].reset(), o + i * kObs);
          r[i] = 0.0;
          te[i] = tr[i] = false;
          needs_reset_[i] = 0;
          return;
        }
        const auto result = envs_[i].step(Eigen::Map<const typename Env::Action>(a + i * kAct));
        write(result.observation, o + i * kObs);
        r[i] = result.reward;
        te[i] = result.terminated;
        tr[i] = result.truncated;
        needs_reset_[i] = (result.terminated || result.truncated) ? 1 : 0;
      });
    }
    return nb::make_tuple(obs.array, rewards.array, terminated.array, truncated.array);
  }

 private:
  static void write(const typename Env::Observation& o, float* out) {
    for (int k = 0; k < kObs; ++k) out[k] = static_cast<float>(o(k));
  }

  template <class F>
  void for_slices(const F& f) {
    const std::size_t n = envs_.size();
    const auto threads = static_cast<std::size_t>(pool_->threads());
    pool_->run([&](int t) {
      const std::size_t begin = n * static_cast<std::size_t>(t) / threads;
      const std::size_t end = n * (static_cast<std::size_t>(t) + 1) / threads;
      for (std::size_t i = begin; i < end; ++i) f(i);
    });
  }

  std::vector<Env> envs_;
  std::vector<unsigned char> needs_reset_;
  std::unique_ptr<WorkerPool> pool_;
};

template <class Env>
void bind_vector_env(nb::module_& m, const char* cls) {
  nb::class_<VectorEnv<Env>>(m, cls)
      .def(nb::init<int, int>(), nb::arg("num_envs"), nb::arg("threads") = 1)
      .def_prop_ro("num_envs", &VectorEnv<Env>::num_envs)
      .def_prop_ro("threads", &VectorEnv<Env>::threads)
      .def("reset", &VectorEnv<Env>::reset, nb::arg("seed") = nb::none())
      .def("step", &VectorEnv<Env>::step, nb::arg("actions"));
}

}  // namespace

void bind_envs(nb::module_& m) {
  bind_env<envs::Pendulum>(m, "Pendulum", "Pendulum-v1")
      .def(nb::init<double>(), nb::arg("g") = envs::Pendulum::kDefaultGravity)
      .def(
          "reset",
          [](envs::Pendulum& e, std::optional<std::uint64_t> seed, std::optional<double> x_init,
             std::optional<double> y_init) {
            envs::PendulumResetOptions options;
            options.x_init = x_init;
            options.y_init = y_init;
            return observation_array<envs::Pendulum>(e.reset(seed, options));
          },
          nb::arg("seed") = nb::none(), nb::arg("x_init") = nb::none(), nb::arg("y_init") = nb::none())
      .def("set_state", &envs::Pendulum::set_state, nb::arg("theta"), nb::arg("theta_dot"))
      .def("state", [](const envs::Pendulum& e) { return nb::make_tuple(e.state()(0), e.state()(1)); });
  bind_env<envs::MountainCarContinuous>(m, "MountainCarContinuous", "MountainCarContinuous-v0")
      .def(nb::init<>())
      .def(
          "reset",
          [](envs::MountainCarContinuous& e, std::optional<std::uint64_t> seed, std::optional<double> low,
             std::optional<double> high) {
            envs::MountainCarResetOptions options;
            options.low = low;
            options.high = high;
            return observation_array<envs::MountainCarContinuous>(e.reset(seed, options));
          },
          nb::arg("seed") = nb::none(), nb::arg("low") = nb::none(), nb::arg("high") = nb::none());
#ifdef PGGPM_HAVE_BOX2D
  bind_env<envs::LunarLander>(m, "LunarLander", "LunarLanderContinuous-v3")
      .def(nb::init<double>(), nb::arg("gravity") = envs::LunarLander::kDefaultGravity)
      .def(
          "reset",
          [](envs::LunarLander& e, std::optional<std::uint64_t> seed) {
            return observation_array<envs::LunarLander>(e.reset(seed));
          },
          nb::arg("seed") = nb::none());
  m.attr("has_box2d") = true;
#else
  m.attr("has_box2d") = false;
#endif
}

void bind_vector_envs(nb::module_& m) {
  bind_vector_env<envs::Pendulum>(m, "PendulumVector");
  bind_vector_env<envs::MountainCarContinuous>(m, "MountainCarVector");
#ifdef PGGPM_HAVE_BOX2D
  bind_vector_env<envs::LunarLander>(m, "LunarLanderVector");
#endif
}

}  // namespace pggpm::python
