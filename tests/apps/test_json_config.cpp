// SPDX-License-Identifier: MIT
#include "cli_config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace pggpm::apps {
namespace {

enum class Mode { kA, kB };

struct Cfg {
  int horizon = 1;
  std::int64_t buffer = 200;
  std::uint64_t base = 7;
  double fraction = 0.5;
  double bound = 1.0;
  bool known = true;
  std::string name = "x";
  std::vector<int> hidden = {400, 300};
  Mode mode = Mode::kA;
};

struct Bound {
  Cfg cfg;
  ConfigBinder binder;
  Bound() {
    binder.bind("horizon", cfg.horizon, "k");
    binder.bind("buffer", cfg.buffer, "|B|");
    binder.bind("base", cfg.base, "seed base");
    binder.bind("fraction", cfg.fraction, "mix");
    binder.bind("bound", cfg.bound, "variance bound", /*allow_infinity=*/true);  // inf: "never", as max_variance
    binder.bind("known", cfg.known, "known reward");
    binder.bind("name", cfg.name, "name");
    binder.bind("hidden", cfg.hidden, "hidden sizes");
    binder.bind_enum("mode", cfg.mode, {{"a", Mode::kA}, {"b", Mode::kB}}, "mode");
  }
};

std::string error_of(const std::string& json) {
  Bound b;
  try {
    b.binder.apply_json_text(json);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(ConfigBinder, AppliesEveryType) {
  Bound b;
  b.binder.apply_json_text(
      R"({"horizon": 3, "buffer": 1000000000000, "base": 2147483648, "fraction": 0.25, "bound": "inf",
          "known": false, "name": "run", "hidden": [64, 32], "mode": "b"})");
  EXPECT_EQ(b.cfg.horizon, 3);
  EXPECT_EQ(b.cfg.buffer, 1000000000000);
  EXPECT_EQ(b.cfg.base, 2147483648u);
  EXPECT_EQ(b.cfg.fraction, 0.25);
  EXPECT_TRUE(std::isinf(b.cfg.bound));
  EXPECT_FALSE(b.cfg.known);
  EXPECT_EQ(b.cfg.name, "run");
  EXPECT_EQ(b.cfg.hidden, (std::vector<int>{64, 32}));
  EXPECT_EQ(b.cfg.mode, Mode::kB);
  // A whole-valued float is accepted for an integer.
  b.binder.apply_json_text(R"({"horizon": 4.0})");
  EXPECT_EQ(b.cfg.horizon, 4);
}

TEST(ConfigBinder, ErrorsNameTheKey) {
  EXPECT_EQ(error_of(R"({"horizn": 3})"), "config: unknown key 'horizn'");
  EXPECT_EQ(error_of(R"({"horizon": "3"})"), "config key 'horizon': expected an integer, got a string");
  EXPECT_EQ(error_of(R"({"horizon": 2.5})"), "config key 'horizon': expected an integer, got 2.5");
  EXPECT_EQ(error_of(R"({"horizon": 3000000000})"), "config key 'horizon': 3000000000 is out of range");
  EXPECT_EQ(error_of(R"({"base": -1})"), "config key 'base': -1 is out of range");
  EXPECT_EQ(error_of(R"({"fraction": true})"), "config key 'fraction': expected a number, got a boolean");
  EXPECT_EQ(error_of(R"({"known": 1})"), "config key 'known': expected a boolean, got an integer");
  EXPECT_EQ(error_of(R"({"name": 1})"), "config key 'name': expected a string, got an integer");
  EXPECT_EQ(error_of(R"({"hidden": [64, "a"]})"), "config key 'hidden[1]': expected an integer, got a string");
  EXPECT_EQ(error_of(R"({"hidden": 64})"), "config key 'hidden': expected an array, got an integer");
  EXPECT_EQ(error_of(R"({"mode": "c"})"), "config key 'mode': unknown value 'c' (expected a|b)");
  EXPECT_EQ(error_of(R"([1, 2])"), "config: the top level must be a JSON object, got an array");
  EXPECT_NE(error_of(R"({"horizon": )").find("not valid JSON"), std::string::npos);
}

TEST(ConfigBinder, DuplicateKeysAndOverflowingNumbersAreRefusedByName) {
  EXPECT_EQ(error_of(R"({"horizon": 3, "fraction": 0.5, "horizon": 4})"), "config: key 'horizon' appears twice");
  const std::string overflow = error_of(R"({"horizon": 3, "bound": 1e999})");
  EXPECT_EQ(overflow.rfind("config: key 'bound': ", 0), 0u) << overflow;
  EXPECT_NE(overflow.find("overflow"), std::string::npos) << overflow;
}

TEST(ConfigBinder, FilesAreReadWithinASizeLimit) {
  Bound b;
  try {
    b.binder.apply_json_file("/dev/zero");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "config file '/dev/zero' is larger than " + std::to_string(ConfigBinder::kMaxFileBytes) + " bytes");
  }
  const std::string path = ::testing::TempDir() + "pggpm_json_config_dup.json";
  std::ofstream(path) << R"({"mode": "a", "mode": "b"})";
  try {
    b.binder.apply_json_file(path);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "config file '" + path + "': key 'mode' appears twice");
  }
  std::remove(path.c_str());
}

TEST(ConfigBinder, FlagsOverrideTheFileAndResolvedConfigRoundTrips) {
  const std::string path = ::testing::TempDir() + "pggpm_json_config_test.json";
  {
    std::ofstream f(path);
    f << R"({"horizon": 3, "fraction": 0.25, "mode": "b", "bound": "inf"})";
  }
  const char* argv[] = {"app", "--config", path.c_str(), "--horizon", "5", "--known", "false", "--mode", "a"};
  const int argc = 9;
  Bound b;
  const auto config_path = find_config_path(argc, argv);
  ASSERT_TRUE(config_path.has_value());
  EXPECT_EQ(*config_path, path);
  b.binder.apply_json_file(*config_path);
  CLI::App app;
  std::string unused;
  app.add_option("--config", unused);
  add_cli_options(b.binder, app);
  app.parse(argc, argv);
  EXPECT_EQ(b.cfg.horizon, 5);      // flag over file
  EXPECT_EQ(b.cfg.fraction, 0.25);  // file over default
  EXPECT_FALSE(b.cfg.known);        // flag over default
  EXPECT_EQ(b.cfg.mode, Mode::kA);  // flag over file
  EXPECT_EQ(b.cfg.buffer, 200);     // default
  const nlohmann::json resolved = b.binder.to_json();
  EXPECT_EQ(resolved["horizon"], 5);
  EXPECT_EQ(resolved["mode"], "a");
  EXPECT_EQ(resolved["bound"], "inf");
  Bound c;
  c.binder.apply_json(resolved);
  EXPECT_EQ(c.binder.to_json(), resolved);
  std::remove(path.c_str());

  Bound d;
  EXPECT_THROW(d.binder.apply_json_file(path + ".missing"), std::invalid_argument);
  const char* bad[] = {"app", "--config"};
  EXPECT_THROW(find_config_path(2, bad), std::invalid_argument);
  const char* eq[] = {"app", "--config=x.json"};
  EXPECT_EQ(find_config_path(2, eq).value(), "x.json");
}

TEST(ConfigBinder, CliRejectsBadValuesNamingTheFlag) {
  Bound b;
  CLI::App app;
  add_cli_options(b.binder, app);
  const char* argv[] = {"app", "--mode", "z"};
  try {
    app.parse(3, argv);
    FAIL() << "no error";
  } catch (const CLI::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("mode"), std::string::npos) << e.what();
  }
  EXPECT_THROW(b.binder.bind("horizon", b.cfg.horizon, "again"), std::logic_error);
}

}  // namespace
}  // namespace pggpm::apps
