// SPDX-License-Identifier: MIT
#pragma once
// A minimal reader for the CSV fixtures in data/reference/ (written by
// tools/record_gymnasium_fixtures.py): '#' comment lines, one header line, comma-separated
// fields, no quoting. Numbers are parsed with strtod/strtof/strtoull, which recover the
// exact values the script wrote.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace pggpm::test {

class CsvTable {
 public:
  explicit CsvTable(const std::string& file_name) : path_(std::string(PGGPM_DATA_DIR) + "/reference/" + file_name) {
    std::ifstream in(path_);
    if (!in) throw std::runtime_error("cannot open fixture " + path_);
    std::string line;
    bool have_header = false;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> fields = split(line);
      if (!have_header) {
        for (std::size_t i = 0; i < fields.size(); ++i) columns_[fields[i]] = i;
        width_ = fields.size();
        have_header = true;
        continue;
      }
      if (fields.size() != width_) throw std::runtime_error("ragged row in " + path_ + ": " + line);
      rows_.push_back(std::move(fields));
    }
    if (!have_header) throw std::runtime_error("no header in " + path_);
  }

  std::size_t size() const { return rows_.size(); }
  bool has(const std::string& column) const { return columns_.count(column) != 0; }

  const std::string& text(std::size_t row, const std::string& column) const {
    auto it = columns_.find(column);
    if (it == columns_.end()) throw std::runtime_error("no column " + column + " in " + path_);
    return rows_.at(row)[it->second];
  }
  bool empty(std::size_t row, const std::string& column) const { return text(row, column).empty(); }

  double f64(std::size_t row, const std::string& column) const { return parse_f64(text(row, column)); }
  float f32(std::size_t row, const std::string& column) const {
    const std::string& s = text(row, column);
    char* end = nullptr;
    const float v = std::strtof(s.c_str(), &end);
    if (s.empty() || *end != '\0') throw std::runtime_error("not a float: '" + s + "' in " + path_);
    return v;
  }
  /// Decimal or 0x-prefixed unsigned integer.
  std::uint64_t u64(std::size_t row, const std::string& column) const {
    const std::string& s = text(row, column);
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 0);
    if (s.empty() || *end != '\0') throw std::runtime_error("not an integer: '" + s + "' in " + path_);
    return static_cast<std::uint64_t>(v);
  }
  /// The high and low 64-bit halves of a 0x-prefixed 128-bit hexadecimal number.
  void u128(std::size_t row, const std::string& column, std::uint64_t& hi, std::uint64_t& lo) const {
    std::string s = text(row, column);
    if (s.rfind("0x", 0) != 0) throw std::runtime_error("not a hex number: '" + s + "' in " + path_);
    s = s.substr(2);
    if (s.size() > 32 || s.empty()) throw std::runtime_error("not a 128-bit hex number: " + s);
    s = std::string(32 - s.size(), '0') + s;
    hi = std::strtoull(s.substr(0, 16).c_str(), nullptr, 16);
    lo = std::strtoull(s.substr(16).c_str(), nullptr, 16);
  }

  static double parse_f64(const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0') throw std::runtime_error("not a double: '" + s + "'");
    return v;
  }

 private:
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::string field;
    std::istringstream in(line);
    while (std::getline(in, field, ',')) out.push_back(field);
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
  }

  std::string path_;
  std::map<std::string, std::size_t> columns_;
  std::vector<std::vector<std::string>> rows_;
  std::size_t width_ = 0;
};

}  // namespace pggpm::test
