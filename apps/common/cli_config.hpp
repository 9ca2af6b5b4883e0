// SPDX-License-Identifier: MIT
#pragma once
// train_pendulum's and fit_pendulum_model's flags over the library's table of settings
// (experiment/config_binder.hpp): one CLI11 option per bound setting and per alias,
// writing into the same variables, so that only the flags given override the JSON file:
//
//   experiment::ConfigBinder b;  bind_all(b, settings);
//   b.apply_json_file(path);          // 1. the file (if any) over the defaults
//   add_cli_options(b, app);           // 2. flags --horizon ... over the file
//   app.parse(argc, argv);
//
// NaN, infinities (unless bound with allow_infinity) and integers beyond their type are
// refused on the command line as in the file (CLI11's ValidationError naming the flag),
// which CLI11 2.1's own conversion would let through.
// find_config_path() extracts "--config FILE" / "--config=FILE" before CLI11 runs.

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "pggpm/experiment/config_binder.hpp"

namespace pggpm::apps {

/// The library's table of settings, which the apps' flags are added from.
using experiment::ConfigBinder;

/// A CLI11 check for what CLI11 2.1's own conversion lets through: an integer beyond
/// the range of T (which it saturates: 99999999999999999999 became INT64_MAX), and NaN
/// or, unless `allow_infinity`, an infinity for a floating-point T (which config.json
/// could not repeat). T may be a vector: each element is checked.
namespace detail {
template <class T>
struct element {
  using type = T;
};
template <class T>
struct element<std::vector<T>> {
  using type = T;
};
}  // namespace detail

template <class T>
CLI::Validator strict_number(bool allow_infinity = false) {
  using E = typename detail::element<T>::type;
  return CLI::Validator(
      [allow_infinity](std::string& given) -> std::string {
        (void)allow_infinity;  // read only when E is a floating-point type
        const char* text = given.c_str();
        char* end = nullptr;
        errno = 0;
        if constexpr (std::is_integral_v<E> && !std::is_same_v<E, bool>) {
          if constexpr (std::is_signed_v<E>) (void)std::strtoll(text, &end, 10);
          else (void)std::strtoull(text, &end, 10);
          if (end != text && errno == ERANGE) return given + " is out of range";
        } else if constexpr (std::is_floating_point_v<E>) {
          const double v = std::strtod(text, &end);
          if (end != text && std::isnan(v)) return "NaN is not a value";
          if (end != text && std::isinf(v) && !allow_infinity) return given + " is not a finite number";
        }
        return std::string();
      },
      "", "strict_number");
}

/// Adds one CLI11 option per setting of `b` ("--name", in the setting's group `group`),
/// writing into the same variable, and one per alias (group `alias_group`; giving an alias
/// and its setting is an error). `b` must outlive `app`'s parse.
inline void add_cli_options(const experiment::ConfigBinder& b, CLI::App& app,
                            const std::string& group = "Configuration",
                            const std::string& alias_group = "Aliases (older names, still accepted)") {
  using Field = experiment::ConfigBinder::Field;
  using EnumTarget = experiment::ConfigBinder::EnumTarget;
  // "--<flag>" with help `text`, writing into the field's variable.
  const auto add = [&app](const Field& f, const std::string& flag, const std::string& text) -> CLI::Option* {
    return std::visit(
        [&](auto target) -> CLI::Option* {
          using P = decltype(target);
          if constexpr (std::is_same_v<P, EnumTarget>) {
            std::string accepted;
            for (const std::string& n : target.names) accepted += (accepted.empty() ? "" : "|") + n;
            return app
                .add_option_function<std::string>(
                    "--" + flag,
                    [flag, target, accepted](const std::string& given) {
                      if (!target.set(given))
                        throw CLI::ValidationError("--" + flag,
                                                   "unknown value '" + given + "' (expected " + accepted + ")");
                    },
                    text + " (" + accepted + ")")
                ->type_name("NAME")
                ->default_str(target.current().value_or(""));
          } else {
            using T = std::remove_pointer_t<P>;
            if constexpr (std::is_same_v<T, bool>)
              return app.add_option("--" + flag, *target, text + " (true/false)")->capture_default_str();
            else
              return app.add_option("--" + flag, *target, text)
                  ->capture_default_str()
                  ->check(strict_number<T>(f.allow_infinity));
          }
        },
        f.target);
  };
  for (const Field& f : b.fields()) add(f, f.name, f.help)->group(group);
  for (const auto& [old_name, name] : b.aliases()) {
    const experiment::ConfigBinder::Alias& a = b.alias_of(old_name);
    const Field& f = b.field(name);
    CLI::Option* o = nullptr;
    if (a.values.empty()) {
      o = add(f, old_name, "alias of --" + name);
    } else {
      std::string accepted;
      for (const auto& [from, to] : a.values)
        accepted += (accepted.empty() ? "" : ", ") + experiment::ConfigBinder::scalar_text(from) + " = " +
                    experiment::ConfigBinder::scalar_text(to);
      const std::string old = old_name, current = name;
      o = app.add_option_function<std::string>(
                 "--" + old_name,
                 [old, current, &a, &f](const std::string& given) {
                   for (const auto& [from, to] : a.values)
                     if (experiment::ConfigBinder::scalar_text(from) == given) return f.from_json(to);
                   throw CLI::ValidationError("--" + old, "unknown value '" + given + "' (" + old +
                                                              " is an older name of --" + current + ")");
                 },
                 "alias of --" + name + " (" + accepted + ")")
              ->type_name("VALUE");
    }
    o->group(alias_group)->excludes(app.get_option("--" + name));
  }
}

/// "--config FILE" or "--config=FILE" in argv (the last one wins), if present.
inline std::optional<std::string> find_config_path(int argc, const char* const* argv,
                                                   const std::string& flag = "--config",
                                                   const std::string& what = "a file name") {
  std::optional<std::string> path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == flag) {
      if (i + 1 >= argc) throw std::invalid_argument(flag + " needs " + what);
      path = argv[++i];
    } else if (a.rfind(flag + "=", 0) == 0) {
      path = a.substr(flag.size() + 1);
    } else if (a == "--") {
      break;
    }
  }
  return path;
}

}  // namespace pggpm::apps
