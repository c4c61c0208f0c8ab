// Typed configs from JSON. Each options struct describes its fields once, in a free function
//
//   template <class V> void VisitFields(V& v, PoseCellOptions& o) {
//     v("dim_xy", o.dim_xy, config::AtLeast(3));
//     v("kernel", o.kernel);              // a nested options struct
//   }
//
// and that one description both reads a JSON object into the struct (defaults are the struct's
// member initialisers; unknown keys and wrong types are errors naming the key path) and writes
// the fully resolved config back out as JSON.
//
// Every number has a finite range: a config value sizes memory, loops and threads, so an absurd
// one must fail while reading, naming its key, before anything is allocated. UnboundedFields<T>()
// lists the numeric fields that lack one; ConfigBoundsTest holds every app's config to an empty
// list.
//
// Checks across fields of one struct go in an optional free function found beside VisitFields,
//
//   inline void CheckFields(const config::Reader& r, const ViewCellConfig& o) {
//     if (2 * o.templates.shift_match >= o.templates.width) r.Fail(r.Child("shift_match"), "...");
//   }
//
// which the Reader runs once the struct's fields are read, so the error names the key's origin.
#pragma once

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/util/errors.h"

namespace lslam::config {

using Json = nlohmann::json;

// Inclusive numeric bounds checked when reading (ignored when writing).
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};
inline Range AtLeast(double min) { return {min, std::numeric_limits<double>::infinity()}; }
inline Range Between(double min, double max) { return {min, max}; }
// The largest seed: 2^53 - 1, so that every seed is exact as a JSON number (a double).
inline constexpr double kMaxSeed = 9007199254740991.0;

// A string field restricted to a fixed set of values.
struct OneOf {
  std::vector<std::string> values;
};

// An enum field's values and their names in JSON, declared once beside the enum:
//
//   enum class Bridge { kStill, kActions };
//   inline const config::Names<Bridge> kBridgeNames = {{Bridge::kStill, "still"}, {Bridge::kActions, "actions"}};
//   v("bridge", o.bridge, kBridgeNames);     // in VisitFields
//   config::NameOf(o.bridge, kBridgeNames)   // "actions", for logs and files
template <class E>
using Names = std::vector<std::pair<E, const char*>>;

template <class E>
const char* NameOf(E value, const Names<E>& names) {
  for (const auto& [e, name] : names) {
    if (e == value) return name;
  }
  throw std::logic_error("config::NameOf: a value with no name");
}
// The value named `name`, or false when no value has that name.
template <class E>
bool FromName(const std::string& name, const Names<E>& names, E& value) {
  for (const auto& [e, n] : names) {
    if (name == n) {
      value = e;
      return true;
    }
  }
  return false;
}

// Where each part of a config came from, for error messages: the file, or the --set override
// that put a key there.
struct Origin {
  std::string file;                         // "" when the config is all defaults
  std::map<std::string, std::string> sets;  // key path -> the --set argument that wrote it
  std::string Where(const std::string& path) const;
};

// JSON type names as users see them ("number", "string", ...).
std::string TypeName(const Json& j);

// Reads fields of one JSON object. Tracks which keys were claimed so Finish() can reject the rest.
class Reader {
 public:
  Reader(const Json& object, std::string path, const Origin& origin);

  template <class T>
  void operator()(const char* key, T& value, Range range = {}) {
    const Json* j = Claim(key);
    if (j != nullptr) Read(*j, Child(key), value, range);
  }
  void operator()(const char* key, std::string& value, const OneOf& allowed);
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void operator()(const char* key, E& value, const Names<E>& names) {
    OneOf allowed;
    for (const auto& entry : names) allowed.values.emplace_back(entry.second);
    std::string name = NameOf(value, names);
    (*this)(key, name, allowed);
    FromName(name, names, value);
  }

  // Rejects every key of the object that no field claimed.
  void Finish() const;

  [[noreturn]] void Fail(const std::string& path, const std::string& problem) const;
  // The key path of this object's field `key`.
  std::string Child(const char* key) const { return path_.empty() ? key : path_ + "." + key; }
  // Where each key came from (for checks that name a key other than this object's fields).
  const Origin& origin() const { return origin_; }
  // This object's key path ("" at the top level).
  const std::string& path() const { return path_; }

  // Runs T's CheckFields (see the top of this file) when it has one.
  template <class T>
  static void RunFieldChecks(const Reader& r, const T& v) {
    RunFieldChecks(r, v, 0);
  }

 private:
  template <class T>
  static auto RunFieldChecks(const Reader& r, const T& v, int) -> decltype(CheckFields(r, v), void()) {
    CheckFields(r, v);
  }
  template <class T>
  static void RunFieldChecks(const Reader&, const T&, long) {}

  const Json* Claim(const char* key);

  void Read(const Json& j, const std::string& path, bool& v, Range) const;
  void Read(const Json& j, const std::string& path, std::string& v, Range) const;
  void Read(const Json& j, const std::string& path, double& v, Range r) const;
  void Read(const Json& j, const std::string& path, float& v, Range r) const;
  void Read(const Json& j, const std::string& path, long long& v, Range r) const;
  template <class T, std::enable_if_t<
                         std::is_integral_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, long long>, int> = 0>
  void Read(const Json& j, const std::string& path, T& v, Range r) const {
    long long wide = 0;
    Read(j, path, wide, r);
    if (wide < static_cast<long long>(std::numeric_limits<T>::min()) ||
        (wide > 0 && static_cast<unsigned long long>(wide) > std::numeric_limits<T>::max())) {
      Fail(path, std::to_string(wide) + " does not fit this field's integer type");
    }
    v = static_cast<T>(wide);
  }
  template <class T>
  void Read(const Json& j, const std::string& path, std::vector<T>& v, Range r) const {
    if (!j.is_array()) Fail(path, "expected array, got " + TypeName(j));
    std::vector<T> out(j.size());
    for (size_t i = 0; i < j.size(); ++i) Read(j[i], path + "[" + std::to_string(i) + "]", out[i], r);
    v = std::move(out);
  }
  // Nested options struct: anything with a VisitFields() overload.
  template <class T, class = decltype(VisitFields(std::declval<Reader&>(), std::declval<T&>()))>
  void Read(const Json& j, const std::string& path, T& v, Range) const {
    if (!j.is_object()) Fail(path, "expected object, got " + TypeName(j));
    Reader nested(j, path, origin_);
    VisitFields(nested, v);
    nested.Finish();
    RunFieldChecks(nested, v);
  }

  const Json& object_;
  std::string path_;
  const Origin& origin_;
  std::set<std::string> claimed_;
};

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

// Collects the key paths of numeric fields whose Range is not finite at both ends.
class RangeAudit {
 public:
  RangeAudit(std::string path, std::vector<std::string>& unbounded) : path_(std::move(path)), unbounded_(unbounded) {}

  template <class T>
  void operator()(const char* key, T& value, Range range = {}) {
    Check(path_.empty() ? key : path_ + "." + key, value, range);
  }
  void operator()(const char*, std::string&, const OneOf&) {}
  template <class E>
  void operator()(const char*, E&, const Names<E>&) {}

 private:
  template <class T>
  void Check(const std::string& path, T& value, Range range) {
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
      return;
    } else if constexpr (std::is_arithmetic_v<T>) {
      if (!std::isfinite(range.min) || !std::isfinite(range.max)) unbounded_.push_back(path);
    } else if constexpr (IsVector<T>::value) {
      typename T::value_type element{};
      Check(path + "[]", element, range);
    } else {
      RangeAudit nested(path, unbounded_);
      VisitFields(nested, value);
    }
  }
  std::string path_;
  std::vector<std::string>& unbounded_;
};

template <class T>
std::vector<std::string> UnboundedFields() {
  T value{};
  std::vector<std::string> unbounded;
  RangeAudit audit("", unbounded);
  VisitFields(audit, value);
  return unbounded;
}

// Writes fields into a JSON object (the resolved config).
class Writer {
 public:
  explicit Writer(Json& object) : object_(object) {}

  template <class T>
  void operator()(const char* key, const T& value, Range = {}) {
    object_[key] = ToJson(value);
  }
  void operator()(const char* key, const std::string& value, const OneOf&) { object_[key] = value; }
  template <class E>
  void operator()(const char* key, const E& value, const Names<E>& names) {
    object_[key] = NameOf(value, names);
  }

 private:
  template <class T>
  static Json ToJson(const T& v) {
    if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
      return Json(v);
    } else if constexpr (IsVector<T>::value) {
      Json a = Json::array();
      for (const auto& x : v) a.push_back(ToJson(x));
      return a;
    } else {
      Json o = Json::object();
      Writer w(o);
      VisitFields(w, const_cast<T&>(v));  // VisitFields takes non-const; the Writer only reads.
      return o;
    }
  }
  Json& object_;
};

// The JSON of a config file with `--set key.path=value` overrides applied. A value is parsed as
// JSON when it parses (numbers, true/false, arrays, objects, quoted strings), else taken as a
// plain string. `file` may be empty (start from an empty object, i.e. all defaults).
struct Document {
  Json json = Json::object();
  Origin origin;
};
Document LoadDocument(const std::string& file, const std::vector<std::string>& sets);

// Reads `T` out of a document; throws ConfigError naming the origin and key path.
template <class T>
T Parse(const Document& doc) {
  T value{};
  Reader reader(doc.json, "", doc.origin);
  if (!doc.json.is_object()) reader.Fail("", "expected a JSON object at the top level, got " + TypeName(doc.json));
  VisitFields(reader, value);
  reader.Finish();
  Reader::RunFieldChecks(reader, value);
  return value;
}

// How every app reads its config: LoadDocument, then Parse (which runs the cross-field checks).
// `doc` (may be null) receives the document, for later checks that name where a key came from or
// depend on whether the file gave it.
template <class T>
T Load(const std::string& file, const std::vector<std::string>& sets = {}, Document* doc = nullptr) {
  Document loaded = LoadDocument(file, sets);
  T value = Parse<T>(loaded);
  if (doc != nullptr) *doc = std::move(loaded);
  return value;
}

// The resolved config, every field present.
template <class T>
Json ToJson(const T& value) {
  Json o = Json::object();
  Writer w(o);
  VisitFields(w, const_cast<T&>(value));
  return o;
}

}  // namespace lslam::config

namespace lslam::config {

// Writes `resolved` as `dir/config.json` (atomically), creating `dir` if needed.
void WriteResolved(const std::string& dir, const Json& resolved);

}  // namespace lslam::config
