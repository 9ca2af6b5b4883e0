// SPDX-License-Identifier: MIT
#pragma once
// One flat table of named settings shared by a JSON config file, a front end's own syntax
// (train_pendulum's flags, Python's dict) and the resolved-config output:
//
//   ConfigBinder b;
//   b.bind("horizon", cfg.rollout.horizon, "model steps per branch (k)");
//   b.bind_enum("fit_mode", cfg.fit_mode, {{"incremental", kIncremental}, {"rebuild", kRebuild}}, "...");
//   b.apply_json_file(path);          // 1. the file (if any) over the defaults
//   add_cli_options(b, app);           // 2. a front end over the file (apps/common/cli_config.hpp:
//   app.parse(argc, argv);             //    CLI11 parses into the same variables, fields()' targets)
//   b.to_json()                        // 3. the resolved configuration
//
// JSON keys are the flag names without "--". alias() keeps an older name working as a
// documented alias of a setting (a key that config.json files of earlier releases hold, and
// a flag of its own): it sets the same variable, optionally through a value map (a bool
// that became an enum), and naming both is an error. to_json() writes the current names
// only. Unknown keys, wrong types (a string for a number, a fraction for an integer, an
// out-of-range integer, a non-boolean for a bool, an unknown enum name) and malformed
// files are errors naming the key (std::invalid_argument); NaN and infinities (unless bound
// with allow_infinity) are refused, so every value accepted is one config.json repeats.
// The settings of train_pendulum and pggpm.train are bound by experiment/settings.hpp.

#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "pggpm/experiment/json.hpp"

namespace pggpm::experiment {

class ConfigBinder {
 public:
  using Json = nlohmann::json;

  /// Binds a number, bool, string or vector of numbers to `name`. NaN is refused from the
  /// command line and the file alike (config.json writes it as null, which it cannot read
  /// back), and so are infinities unless `allow_infinity` (a field where inf means
  /// "never").
  template <class T>
  void bind(const std::string& name, T& value, const std::string& help, bool allow_infinity = false) {
    Field f;
    f.name = name;
    f.help = help;
    f.from_json = [&value, name, allow_infinity](const Json& j) { value = convert<T>(j, name, allow_infinity); };
    f.to_json = [&value]() {
      if constexpr (std::is_floating_point_v<T>) return json_number(static_cast<double>(value));
      else return Json(value);
    };
    f.target = &value;
    f.allow_infinity = allow_infinity;
    add(std::move(f));
  }

  /// Binds an enum by name: `names` maps the accepted strings to values.
  template <class E>
  void bind_enum(const std::string& name, E& value, const std::vector<std::pair<std::string, E>>& names,
                 const std::string& help) {
    // The name → value and value → name lookups the JSON side and front ends share.
    const auto set_from = [&value, names](const std::string& given) {
      for (const auto& [s, e] : names)
        if (s == given) return value = e, true;
      return false;
    };
    const auto current_name = [&value, names]() -> std::optional<std::string> {
      for (const auto& [s, e] : names)
        if (e == value) return s;
      return std::nullopt;
    };
    Field f;
    f.name = name;
    f.help = help;
    f.from_json = [name, names, set_from](const Json& j) {
      if (!j.is_string()) throw std::invalid_argument("config key '" + name + "': expected a string, got " + kind(j));
      if (!set_from(j.get<std::string>()))
        throw std::invalid_argument("config key '" + name + "': unknown value '" + j.get<std::string>() +
                                    "' (expected " + joined(names) + ")");
    };
    f.to_json = [current_name]() {
      const auto s = current_name();
      return s ? Json(*s) : Json(nullptr);
    };
    std::vector<std::string> accepted;
    for (const auto& n : names) accepted.push_back(n.first);
    f.target = EnumTarget{std::move(accepted), set_from, current_name};
    add(std::move(f));
  }

  /// `old_name` (a flag and a JSON key) sets the bound setting `name`: an older name kept
  /// working. With `values`, an old value is read as the paired new one (JSON values: a
  /// bool that became an enum's name); any other value is an error naming both.
  void alias(const std::string& old_name, const std::string& name, std::vector<std::pair<Json, Json>> values = {}) {
    if (index_.count(old_name) || aliases_.count(old_name))
      throw std::logic_error("config key '" + old_name + "' bound twice");
    if (!index_.count(name)) throw std::logic_error("alias '" + old_name + "' of unbound key '" + name + "'");
    aliases_[old_name] = Alias{name, std::move(values)};
    alias_order_.push_back(old_name);
  }

  /// The aliases, (old name, current name), in the order given.
  std::vector<std::pair<std::string, std::string>> aliases() const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const std::string& a : alias_order_) out.emplace_back(a, aliases_.at(a).name);
    return out;
  }

  /// Sets every key of a JSON object (a subset of the bound names and their aliases).
  void apply_json(const Json& j) {
    if (!j.is_object()) throw std::invalid_argument("config: the top level must be a JSON object, got " + kind(j));
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (const auto a = aliases_.find(it.key()); a != aliases_.end()) {
        if (j.contains(a->second.name))
          throw std::invalid_argument("config: keys '" + it.key() + "' and '" + a->second.name +
                                      "' are one setting ('" + it.key() + "' is its older name): give one");
        fields_[index_.at(a->second.name)].from_json(translate(a->first, a->second, it.value()));
        continue;
      }
      auto f = index_.find(it.key());
      if (f == index_.end()) throw std::invalid_argument("config: unknown key '" + it.key() + "'");
      fields_[f->second].from_json(it.value());
    }
  }

  /// Parses `text` (a duplicate key is an error; a number too large for a double names
  /// its key) and applies it.
  void apply_json_text(const std::string& text, const std::string& what = "config") {
    std::vector<std::set<std::string>> open_objects;
    std::string last_key;
    std::string duplicate;
    const Json::parser_callback_t track = [&](int, Json::parse_event_t event, Json& parsed) {
      if (event == Json::parse_event_t::object_start) {
        open_objects.emplace_back();
      } else if (event == Json::parse_event_t::object_end) {
        if (!open_objects.empty()) open_objects.pop_back();
      } else if (event == Json::parse_event_t::key) {
        last_key = parsed.get<std::string>();
        if (!open_objects.empty() && !open_objects.back().insert(last_key).second && duplicate.empty())
          duplicate = last_key;
      }
      return true;
    };
    Json j;
    try {
      j = Json::parse(text, track);
    } catch (const Json::parse_error& e) {
      throw std::invalid_argument(what + ": not valid JSON: " + e.what());
    } catch (const Json::exception& e) {  // e.g. out_of_range: a number that overflows a double
      throw std::invalid_argument(what + ": " + (last_key.empty() ? std::string() : "key '" + last_key + "': ") +
                                  e.what());
    }
    if (!duplicate.empty()) throw std::invalid_argument(what + ": key '" + duplicate + "' appears twice");
    apply_json(j);
  }

  /// Config files larger than this are refused (read at most this much + 1 byte, so a
  /// device or FIFO cannot fill memory).
  static constexpr std::size_t kMaxFileBytes = std::size_t{1} << 20;

  void apply_json_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::invalid_argument("config file '" + path + "' cannot be opened");
    std::string text(kMaxFileBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes)
      throw std::invalid_argument("config file '" + path + "' is larger than " + std::to_string(kMaxFileBytes) +
                                  " bytes");
    try {
      apply_json_text(text, "config file '" + path + "'");
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      if (m.rfind("config file", 0) == 0) throw;
      throw std::invalid_argument("config file '" + path + "': " + m);
    }
  }

  /// The current values, in binding order (nlohmann's object sorts keys on output).
  Json to_json() const {
    Json j = Json::object();
    for (const Field& f : fields_) j[f.name] = f.to_json();
    return j;
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const Field& f : fields_) out.push_back(f.name);
    return out;
  }

  /// A bound enum as a front end sees it: the accepted names, and the setter and getter
  /// by name that the JSON side uses too.
  struct EnumTarget {
    std::vector<std::string> names;
    std::function<bool(const std::string&)> set;  ///< false: not one of `names`
    std::function<std::optional<std::string>()> current;
  };
  /// The variable a setting writes, typed, for front ends that parse their own syntax
  /// (train_pendulum's flags: apps/common/cli_config.hpp).
  using Target = std::variant<bool*, int*, unsigned*, long*, long long*, unsigned long*, unsigned long long*, double*,
                              std::string*, std::vector<int>*, std::vector<double>*, EnumTarget>;

  struct Field {
    std::string name, help;
    Target target;
    bool allow_infinity = false;  ///< a floating-point target accepts ±inf
    std::function<void(const Json&)> from_json;
    std::function<Json()> to_json;
  };

  struct Alias {
    std::string name;                           ///< the setting's current name
    std::vector<std::pair<Json, Json>> values;  ///< old value → new value (empty: the same values)
  };

  /// Every setting, in binding order.
  const std::vector<Field>& fields() const { return fields_; }
  /// The setting bound as `name` (std::out_of_range if none).
  const Field& field(const std::string& name) const { return fields_.at(index_.at(name)); }
  /// The alias `old_name` (std::out_of_range if none).
  const Alias& alias_of(const std::string& old_name) const { return aliases_.at(old_name); }

  /// A JSON scalar as a command line gives it: true, 3, name (strings unquoted).
  static std::string scalar_text(const Json& j) { return j.is_string() ? j.get<std::string>() : j.dump(); }

 private:
  /// An alias's value as its setting reads it.
  static Json translate(const std::string& old_name, const Alias& a, const Json& given) {
    if (a.values.empty()) return given;
    for (const auto& [from, to] : a.values)
      if (from == given) return to;
    std::string accepted;
    for (const auto& [from, to] : a.values) accepted += (accepted.empty() ? "" : " or ") + from.dump();
    throw std::invalid_argument("config key '" + old_name + "' (an older name of '" + a.name + "'): expected " +
                                accepted + ", got " + given.dump());
  }

  void add(Field f) {
    if (index_.count(f.name)) throw std::logic_error("config key '" + f.name + "' bound twice");
    index_[f.name] = fields_.size();
    fields_.push_back(std::move(f));
  }

  static std::string kind(const Json& j) {
    if (j.is_null()) return "null";
    if (j.is_boolean()) return "a boolean";
    if (j.is_number_integer()) return "an integer";
    if (j.is_number()) return "a number";
    if (j.is_string()) return "a string";
    if (j.is_array()) return "an array";
    return "an object";
  }

  template <class E>
  static std::string joined(const std::vector<std::pair<std::string, E>>& names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : "|") + n.first;
    return s;
  }

  template <class T>
  static T convert(const Json& j, const std::string& name, bool allow_infinity = false) {
    if constexpr (std::is_same_v<T, bool>) {
      if (!j.is_boolean()) throw std::invalid_argument("config key '" + name + "': expected a boolean, got " + kind(j));
      return j.get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (j.is_number_float()) {
        const double d = j.get<double>();
        if (!(std::floor(d) == d))
          throw std::invalid_argument("config key '" + name + "': expected an integer, got " + j.dump());
      }
      if (!j.is_number()) throw std::invalid_argument("config key '" + name + "': expected an integer, got " + kind(j));
      if (j.is_number_unsigned()) {
        const auto u = j.get<std::uint64_t>();
        if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max()))
          throw std::invalid_argument("config key '" + name + "': " + j.dump() + " is out of range");
        return static_cast<T>(u);
      }
      if (j.is_number_integer()) {
        const auto i = j.get<std::int64_t>();
        if (i < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
            (i > 0 && static_cast<std::uint64_t>(i) > static_cast<std::uint64_t>(std::numeric_limits<T>::max())))
          throw std::invalid_argument("config key '" + name + "': " + j.dump() + " is out of range");
        return static_cast<T>(i);
      }
      const double d = j.get<double>();
      if (d < static_cast<double>(std::numeric_limits<T>::min()) ||
          d > static_cast<double>(std::numeric_limits<T>::max()))
        throw std::invalid_argument("config key '" + name + "': " + j.dump() + " is out of range");
      return static_cast<T>(d);
    } else if constexpr (std::is_floating_point_v<T>) {
      if (j.is_string()) {  // JSON has no infinity: accept the strings "inf" / "-inf"
        const std::string s = j.get<std::string>();
        const bool inf = s == "inf" || s == "infinity", minus_inf = s == "-inf" || s == "-infinity";
        if ((inf || minus_inf) && !allow_infinity)
          throw std::invalid_argument("config key '" + name + "': " + s + " is not a finite number");
        if (inf) return std::numeric_limits<T>::infinity();
        if (minus_inf) return -std::numeric_limits<T>::infinity();
      }
      if (!j.is_number()) throw std::invalid_argument("config key '" + name + "': expected a number, got " + kind(j));
      return j.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!j.is_string()) throw std::invalid_argument("config key '" + name + "': expected a string, got " + kind(j));
      return j.get<std::string>();
    } else {
      // std::vector<number>
      if (!j.is_array()) throw std::invalid_argument("config key '" + name + "': expected an array, got " + kind(j));
      T out;
      for (std::size_t i = 0; i < j.size(); ++i)
        out.push_back(convert<typename T::value_type>(j[i], name + "[" + std::to_string(i) + "]", allow_infinity));
      return out;
    }
  }

  std::vector<Field> fields_;
  std::map<std::string, std::size_t> index_;
  std::map<std::string, Alias> aliases_;
  std::vector<std::string> alias_order_;
};

}  // namespace pggpm::experiment
