#pragma once

// Options structs expose their fields once, through a member template
//   template <class V> void visit(V& v) { v("key", key_, "unit and meaning"); }
// and these helpers read them from JSON (rejecting unknown keys and wrong
// types) and write them back, so the key names live in one place.

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace ratvision {

using Json = nlohmann::json;

namespace detail {

/// A JSON value as echoed in a message: compact and abbreviated.
inline std::string shortDump(const Json& j) {
  return abbreviate(j.dump(-1, ' ', false, Json::error_handler_t::replace));
}

class JsonReader {
 public:
  JsonReader(const Json& json, std::string where) : json_(json), where_(std::move(where)) {}

  template <class T>
  void operator()(const char* key, T& value, const char* /*doc*/ = "") {
    valid_.push_back(key);
    auto it = json_.find(key);
    if (it == json_.end()) return;
    read(key, *it, value);
  }

  void finish() const {
    for (const auto& [key, unused] : json_.items()) {
      bool known = false;
      for (const auto& v : valid_) known = known || v == key;
      if (!known) {
        std::string list;
        for (const auto& v : valid_) list += (list.empty() ? "" : ", ") + v;
        throwConfig(where_ + ": unknown key '" + abbreviate(key) + "'; valid keys: " + list);
      }
    }
  }

 private:
  [[noreturn]] void wrongType(const char* key, const Json& j, const char* want) const {
    throwConfig(where_ + ": key '" + key + "' must be " + want + ", got " + shortDump(j));
  }
  void read(const char* key, const Json& j, bool& out) const {
    if (!j.is_boolean()) wrongType(key, j, "true or false");
    out = j.get<bool>();
  }
  void read(const char* key, const Json& j, std::string& out) const {
    if (!j.is_string()) wrongType(key, j, "a string");
    out = j.get<std::string>();
  }
  // JSON integers are int64 or (positive ones) uint64; the value must fit T.
  template <class T>
    requires std::is_integral_v<T>
  void read(const char* key, const Json& j, T& out) const {
    if (!j.is_number_integer()) wrongType(key, j, "an integer");
    const bool fits = j.is_number_unsigned() ? std::in_range<T>(j.get<uint64_t>())
                                             : std::in_range<T>(j.get<int64_t>());
    if (!fits) {
      throwConfig(where_ + ": key '" + key + "' = " + shortDump(j) + " is outside its integer type [" +
                  std::to_string(std::numeric_limits<T>::min()) + ", " +
                  std::to_string(std::numeric_limits<T>::max()) + "]");
    }
    out = j.get<T>();  // exact: the value fits
  }
  void read(const char* key, const Json& j, double& out) const {
    if (!j.is_number()) wrongType(key, j, "a number");
    out = j.get<double>();
    if (!std::isfinite(out)) wrongType(key, j, "a finite number");
  }
  const Json& json_;
  std::string where_;
  std::vector<std::string> valid_;
};

struct JsonWriter {
  Json json = Json::object();
  template <class T>
  void operator()(const char* key, T& value, const char* /*doc*/ = "") {
    json[key] = value;
  }
};

}  // namespace detail

/// Reads an options struct from a JSON object: defaults for absent keys, an
/// error naming `where` and the key for unknown keys, wrong types and values
/// that the struct's check() rejects.
template <class Options>
Options optionsFromJson(const Json& json, const std::string& where) {
  if (!json.is_object()) throwConfig(where + ": expected a JSON object, got " + detail::shortDump(json));
  Options options;
  detail::JsonReader reader(json, where);
  options.visit(reader);
  reader.finish();
  options.check(where);
  return options;
}

/// Every field of an options struct as a JSON object (the resolved config).
template <class Options>
Json optionsToJson(Options options) {
  detail::JsonWriter writer;
  options.visit(writer);
  return writer.json;
}

/// Throws a config error unless lo <= value <= hi (NaN is always rejected).
template <class T>
void checkRange(const std::string& where, const char* key, T value, T lo, T hi) {
  bool ok = value >= lo && value <= hi;
  if constexpr (std::is_floating_point_v<T>) ok = ok && !std::isnan(value);
  if (!ok) {
    throwConfig(where + ": key '" + key + "' = " + detail::shortDump(Json(value)) + " is out of range [" +
                detail::shortDump(Json(lo)) + ", " + detail::shortDump(Json(hi)) + "]");
  }
}

/// Throws a config error listing the valid values unless value is one of them.
inline void checkChoice(const std::string& where, const char* key, const std::string& value,
                        std::initializer_list<const char*> valid) {
  std::string list;
  for (const char* v : valid) {
    if (value == v) return;
    list += std::string(list.empty() ? "" : ", ") + "\"" + v + "\"";
  }
  throwConfig(where + ": key '" + key + "' = \"" + abbreviate(value) + "\" is not one of " + list);
}

}  // namespace ratvision
