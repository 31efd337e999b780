// The key=value pairs of one configuration element, with the helpers that validate and convert
// them: the <config key value/> pairs of a plugin instance (config.cc), or the "key=value ..." text
// of a <custom><text> element (the controller's, controller/mujoco/controller_settings.cc). Every
// failure throws ConfigError with a message that names the element, the field and the value, and
// the model file when it is known (ConfigMessage).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "plugin/mujoco/config.h"

namespace biomorph {

// Splits s at every separator (empty parts kept).
std::vector<std::string> SplitList(const std::string& s, char separator);

class ConfigElement {
 public:
  // From given pairs (keys unique; empty values are left out: MuJoCo reports an absent key as "").
  ConfigElement(std::string model_path, std::string element,
                const std::vector<std::pair<std::string, std::string>>& pairs)
      : model_path_(std::move(model_path)), element_(std::move(element)) {
    for (const auto& [key, value] : pairs) {
      if (!value.empty()) values_.emplace(key, value);
    }
  }
  // From white-space separated key=value tokens.
  ConfigElement(std::string model_path, std::string element, const std::string& data)
      : model_path_(std::move(model_path)), element_(std::move(element)) {
    std::istringstream in(data);
    std::string token;
    while (in >> token) {
      const auto eq = token.find('=');
      if (eq == std::string::npos || eq == 0) {
        Fail("", token, "is not a key=value pair");
      }
      const std::string key = token.substr(0, eq);
      const std::string value = token.substr(eq + 1);
      if (value.empty()) Fail(key, value, "is empty");
      if (!values_.emplace(key, value).second) Fail(key, value, "is given twice");
    }
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& value,
                         const std::string& problem) const {
    throw ConfigError(ConfigMessage(model_path_, element_, field, value, problem));
  }
  [[noreturn]] void Missing(const std::string& field, const std::string& expected) const {
    throw ConfigError(ConfigLocation(model_path_, element_, field) + ": missing (required: " + expected + ")");
  }

  bool Has(const std::string& key) const { return values_.count(key) != 0; }
  const std::string& Raw(const std::string& key) const {
    used_.insert(key);
    return values_.at(key);
  }

  // Every key must be one of `known`.
  void CheckKeys(const std::set<std::string>& known) const {
    for (const auto& [key, value] : values_) {
      if (!known.count(key)) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        Fail(key, value, "is not a known key (" + list + ")");
      }
    }
  }

  // Parses one number of the value of `key` (token `text`). Rejects NaN always, and infinity
  // unless allow_infinite.
  double Number(const std::string& key, const std::string& text, bool allow_infinite) const {
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(begin, &end);
    if (text.empty() || end != begin + text.size() || std::isnan(x)) {
      Fail(key, Raw(key), "is not a number");
    }
    if (errno == ERANGE && std::isinf(x)) Fail(key, Raw(key), "is out of range (beyond a double's largest value)");
    if (!allow_infinite && !std::isfinite(x)) Fail(key, Raw(key), "must be finite");
    return x;
  }

  std::vector<double> Numbers(const std::string& key, bool allow_infinite = false) const {
    std::vector<double> out;
    for (const auto& part : SplitList(Raw(key), ',')) out.push_back(Number(key, part, allow_infinite));
    return out;
  }

  std::vector<double> Vector(const std::string& key, size_t n, const std::string& what) const {
    std::vector<double> v = Numbers(key);
    if (v.size() != n) Fail(key, Raw(key), "must be " + what);
    return v;
  }

  double Scalar(const std::string& key, bool allow_infinite = false) const {
    const std::vector<double> v = Numbers(key, allow_infinite);
    if (v.size() != 1) Fail(key, Raw(key), "must be one number");
    return v[0];
  }

  // The number of `key` (fallback when absent) within [lo, hi], each end closed or open as
  // lo_closed / hi_closed say; `unit` follows the interval in the message ("must be in (0, 5000] Hz").
  double InRange(const std::string& key, double fallback, double lo, bool lo_closed, double hi, bool hi_closed,
                 const std::string& unit) const {
    if (!Has(key)) return fallback;
    const double x = Scalar(key);
    const bool above = lo_closed ? x >= lo : x > lo;
    const bool below = hi_closed ? x <= hi : x < hi;
    if (!above || !below) Fail(key, Raw(key), "must be in " + Interval(lo, lo_closed, hi, hi_closed, unit));
    return x;
  }
  static std::string Interval(double lo, bool lo_closed, double hi, bool hi_closed, const std::string& unit) {
    return std::string(lo_closed ? "[" : "(") + FormatNumber(lo) + ", " + FormatNumber(hi) + (hi_closed ? "]" : ")") +
           (unit.empty() ? "" : " " + unit);
  }

  double NonNegative(const std::string& key, double fallback, bool allow_infinite = false) const {
    if (!Has(key)) return fallback;
    const double x = Scalar(key, allow_infinite);
    if (x < 0.0) Fail(key, Raw(key), "must be non-negative");
    return x;
  }

  // The value of `key` as one of the named `choices` (fallback when absent); any other value fails
  // with "must be a, b or c".
  template <typename T>
  T Choice(const std::string& key, T fallback, std::initializer_list<std::pair<const char*, T>> choices) const {
    if (!Has(key)) return fallback;
    const std::string& v = Raw(key);
    std::string list;
    size_t i = 0;
    for (const auto& [name, value] : choices) {
      if (v == name) return value;
      list += (i == 0 ? "" : (i + 1 == choices.size() ? " or " : ", ")) + std::string(name);
      ++i;
    }
    Fail(key, v, "must be " + list);
  }

  bool Bool(const std::string& key, bool fallback) const {
    if (!Has(key)) return fallback;
    const std::string& v = Raw(key);
    if (v == "true") return true;
    if (v == "false") return false;
    Fail(key, v, "must be true or false");
  }

  const std::string& element() const { return element_; }

 private:
  std::string model_path_;
  std::string element_;
  std::map<std::string, std::string> values_;
  mutable std::set<std::string> used_;
};

}  // namespace biomorph
