// SPDX-License-Identifier: MIT
// Every configuration flag of train_pendulum (the options its --help lists in the
// "Configuration" group, bound by include/pggpm/experiment/settings.hpp) through a round trip:
// set to a value other than its default on the command line, written as config.json
// writes it (ConfigBinder::to_json().dump(2)), read back as --config reads it, and the
// same value comes out. NaN, infinities where "inf" means nothing, and integers beyond
// their type are refused with the flag's name.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_config.hpp"
#include "pggpm/experiment/settings.hpp"

#include "pggpm/io/file.hpp"

namespace {

using pggpm::experiment::bind_all;
using pggpm::experiment::ConfigBinder;
using pggpm::experiment::kMountainCarDefaults;
using pggpm::experiment::kPendulumDefaults;
using pggpm::experiment::resumable_config_text;
using pggpm::experiment::Settings;
using Json = nlohmann::json;

struct Bound {
  Settings settings;
  ConfigBinder binder;
  CLI::App app{"train_pendulum"};
  explicit Bound(const pggpm::experiment::EnvDefaults& d = kPendulumDefaults) : settings(d) {
    bind_all(binder, settings);
    pggpm::apps::add_cli_options(binder, app);
  }
  void parse(const std::vector<std::string>& args) {
    std::vector<const char*> argv{"train_pendulum"};
    for (const std::string& a : args) argv.push_back(a.c_str());
    app.parse(static_cast<int>(argv.size()), argv.data());
  }
};

// The enum names listed in a flag's help, "... (a|b|c)".
std::vector<std::string> enum_names(const std::string& help) {
  std::vector<std::string> out;
  const auto open = help.rfind('('), close = help.rfind(')');
  if (open == std::string::npos || close < open || help.find('|', open) == std::string::npos) return out;
  std::string item;
  for (char c : help.substr(open + 1, close - open - 1)) {
    if (c == '|') out.push_back(item), item.clear();
    else item += c;
  }
  out.push_back(item);
  return out;
}

std::string number(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Command-line words giving `flag` a value other than `current` (its default as JSON).
std::vector<std::string> other_value(const std::string& name, const Json& current, const std::string& help) {
  if (current.is_boolean()) return {current.get<bool>() ? "false" : "true"};
  if (current.is_number_integer()) return {std::to_string(current.get<long long>() + 1)};
  if (current.is_number()) return {number(current.get<double>() * 2 + 0.25)};
  if (current.is_string()) {
    const std::string s = current.get<std::string>();
    if (s == "inf" || s == "-inf") return {"0.5"};
    for (const std::string& e : enum_names(help))
      if (e != s) return {e};
    if (name == "env") return {s == "pendulum" ? "lunar_lander" : "pendulum"};
    if (name == "algo") return {s == "ddpg" ? "pggpm" : "ddpg"};
    if (name == "seeds") return {s == "1,4" ? "2" : "1,4"};
    return {};
  }
  if (current.is_array()) {  // one entry more than the default, all fresh values
    std::vector<std::string> out;
    const bool integral = name.find("hidden") != std::string::npos;
    for (std::size_t i = 0; i <= current.size(); ++i) out.push_back(integral ? std::to_string(5 + i) : number(0.5 + i));
    return out;
  }
  return {};
}

TEST(ConfigRoundTrip, EveryConfigurationFlagComesBackFromConfigJson) {
  Bound defaults;
  const Json initial = defaults.binder.to_json();
  const auto options = defaults.app.get_options();
  int flags = 0;
  for (const CLI::Option* o : options) {
    if (o->get_group() != "Configuration") continue;
    const std::string name = o->get_name().substr(2);
    ++flags;
    ASSERT_TRUE(initial.contains(name)) << name;
    const std::vector<std::string> value = other_value(name, initial[name], o->get_description());
    ASSERT_FALSE(value.empty()) << "no other value for --" << name;
    Bound a;
    std::vector<std::string> args{"--" + name};
    args.insert(args.end(), value.begin(), value.end());
    ASSERT_NO_THROW(a.parse(args)) << "--" << name << " " << value.front();
    const Json written = a.binder.to_json();
    EXPECT_NE(written[name], initial[name]) << "--" << name << " did not change its value";
    Bound b;
    ASSERT_NO_THROW(b.binder.apply_json_text(written.dump(2) + "\n")) << name << ": " << written[name].dump();
    EXPECT_EQ(b.binder.to_json(), written) << "--" << name << " " << value.front();
  }
  EXPECT_GT(flags, 90);
}

TEST(ConfigRoundTrip, NonFiniteNumbersAreRefusedWithTheFlagsName) {
  Bound defaults;
  const Json initial = defaults.binder.to_json();
  int floating = 0;
  for (const CLI::Option* o : defaults.app.get_options()) {
    if (o->get_group() != "Configuration") continue;
    const std::string name = o->get_name().substr(2);
    const Json& v = initial[name];
    // Floating-point fields: a fraction or "inf" now, or a list of them (the scaling
    // bounds' lists are empty by default).
    const bool is_float = v.is_number_float() || v == "inf" || v == "-inf" ||
                          (v.is_array() && !v.empty() && v[0].is_number_float()) ||
                          (name.find("model_") == 0 && v.is_array());
    if (!is_float) continue;
    ++floating;
    for (const char* bad : {"nan", "NaN", "inf", "-inf"}) {
      Bound a;
      try {
        a.parse({"--" + name, bad});
      } catch (const CLI::ValidationError& e) {
        EXPECT_NE(std::string(e.what()).find("--" + name), std::string::npos) << e.what();
        continue;
      }
      // Accepted: only an infinity, only where the help gives it a meaning, and it
      // comes back from config.json.
      EXPECT_TRUE(std::string(bad).find("inf") != std::string::npos &&
                  o->get_description().find("(inf:") != std::string::npos)
          << "--" << name << " " << bad << " was accepted";
      Bound b;
      const Json written = a.binder.to_json();
      ASSERT_NO_THROW(b.binder.apply_json_text(written.dump())) << name;
      EXPECT_EQ(b.binder.to_json(), written);
    }
  }
  EXPECT_GT(floating, 30);
}

TEST(ConfigRoundTrip, RefusesWhatConfigJsonCouldNotRepeat) {
  Bound a;
  try {
    a.parse({"--steps", "99999999999999999999"});
    ADD_FAILURE() << "--steps 99999999999999999999 was accepted";
  } catch (const CLI::ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("--steps: 99999999999999999999 is out of range"), std::string::npos)
        << e.what();
  }
  Bound b;
  try {
    b.binder.apply_json_text("{\"threshold\": \"inf\"}");
    ADD_FAILURE() << "threshold \"inf\" was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("config key 'threshold': inf is not a finite number"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(b.binder.apply_json_text("{\"threshold\": null}"), std::invalid_argument);
}

// The older names (experiment/settings.hpp's bind_aliases): each, as a flag and as a JSON key, sets
// what its current name sets, to a value other than the default; config.json is written
// with the current names only.
TEST(ConfigRoundTrip, EveryAliasSetsItsSettingAsFlagAndAsJsonKey) {
  Bound defaults;
  const Json initial = defaults.binder.to_json();
  const auto aliases = defaults.binder.aliases();
  ASSERT_EQ(aliases.size(), 17u);
  for (const auto& [old_name, name] : aliases) {
    EXPECT_FALSE(initial.contains(old_name)) << old_name;
    ASSERT_TRUE(initial.contains(name)) << name;
    const CLI::Option* o = defaults.app.get_option("--" + name);
    // known_reward took true/false; the pendulum's preset learns the reward, so true.
    const std::vector<std::string> value = old_name == "known_reward"
                                               ? std::vector<std::string>{"known"}
                                               : other_value(name, initial[name], o->get_description());
    ASSERT_FALSE(value.empty()) << name;
    const std::vector<std::string> old_value = old_name == "known_reward" ? std::vector<std::string>{"true"} : value;
    Bound by_name, by_alias;
    std::vector<std::string> args{"--" + name}, old_args{"--" + old_name};
    args.insert(args.end(), value.begin(), value.end());
    old_args.insert(old_args.end(), old_value.begin(), old_value.end());
    ASSERT_NO_THROW(by_name.parse(args)) << name;
    ASSERT_NO_THROW(by_alias.parse(old_args)) << old_name;
    const Json expected = by_name.binder.to_json();
    EXPECT_NE(expected[name], initial[name]) << name;
    EXPECT_EQ(by_alias.binder.to_json(), expected) << "--" << old_name;
    // The JSON key: the value as the old release wrote it.
    Json old_json = Json::object();
    old_json[old_name] = old_name == "known_reward" ? Json(true) : expected[name];
    Bound from_json;
    ASSERT_NO_THROW(from_json.binder.apply_json_text(old_json.dump())) << old_json.dump();
    EXPECT_EQ(from_json.binder.to_json(), expected) << old_json.dump();
  }
  // known_reward false is the learned reward.
  Bound learned;
  learned.parse({"--reward_source", "known", "--episodes", "3"});
  learned.binder.apply_json_text("{\"known_reward\": false}");
  EXPECT_EQ(learned.binder.to_json()["reward_source"], "learned");
}

// config.json files written by the release before the configuration was split by concern
// (data/reference/README.md: how they were made) read as the same configuration the
// current defaults give, and --resume of such a run compares its stored bytes.
TEST(ConfigRoundTrip, OldReleasesConfigJsonReadsAsTheCurrentDefaults) {
  const std::string dir = std::string(PGGPM_DATA_DIR) + "/reference/";
  const struct {
    const char* file;
    const pggpm::experiment::EnvDefaults& defaults;
  } cases[] = {{"config_before_split_pendulum.json", kPendulumDefaults},
               {"config_before_split_mountain_car.json", kMountainCarDefaults}};
  for (const auto& c : cases) {
    const std::string old_text = pggpm::io::read_file(dir + c.file);
    ASSERT_NE(old_text.find("\"model_updates_per_step\""), std::string::npos) << c.file << ": not the old names";
    Bound current(c.defaults), read(c.defaults);
    ASSERT_NO_THROW(read.binder.apply_json_text(old_text)) << c.file;
    const std::string text = current.binder.to_json().dump(2) + "\n";
    EXPECT_EQ(read.binder.to_json().dump(2) + "\n", text) << c.file;
    // A run directory holding the old file: --resume compares the stored bytes.
    const std::string run = ::testing::TempDir() + "pggpm_old_run_" + c.defaults.name;
    std::filesystem::remove_all(run);
    std::filesystem::create_directories(run);
    pggpm::io::write_file_atomic(run + "/config.json", old_text);
    EXPECT_EQ(resumable_config_text(c.defaults, run, text), old_text) << c.file;
    // Another configuration is not taken for it.
    Bound other(c.defaults);
    other.parse({"--exploration.sigma", "0.37"});
    const std::string other_text = other.binder.to_json().dump(2) + "\n";
    EXPECT_EQ(resumable_config_text(c.defaults, run, other_text), other_text) << c.file;
    // No run there: the current text.
    EXPECT_EQ(resumable_config_text(c.defaults, run + "/none", text), text);
  }
}

}  // namespace
