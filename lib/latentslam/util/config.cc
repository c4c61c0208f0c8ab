#include "latentslam/util/config.h"

#include <fstream>
#include <sstream>

#include "latentslam/util/utf8.h"

namespace lslam::config {
namespace {
// How much of a --set argument a message quotes.
constexpr size_t kSetQuote = 200;
}  // namespace

std::string Origin::Where(const std::string& path) const {
  // The --set that wrote this key, one of its parents, or (for an object) one of its children.
  const auto within = [](const std::string& inner, const std::string& outer) {
    return outer.empty() || inner == outer ||
           (inner.size() > outer.size() && inner.compare(0, outer.size(), outer) == 0 &&
            (inner[outer.size()] == '.' || inner[outer.size()] == '['));
  };
  for (const auto& [key, arg] : sets) {
    if (within(path, key) || (!path.empty() && within(key, path))) return "--set " + Printable(arg, kSetQuote);
  }
  return file.empty() ? std::string("config") : file;
}

std::string TypeName(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "number";
    case Json::value_t::string:
      return "string";
    case Json::value_t::array:
      return "array";
    case Json::value_t::object:
      return "object";
    default:
      return "unsupported value";
  }
}

Reader::Reader(const Json& object, std::string path, const Origin& origin)
    : object_(object), path_(std::move(path)), origin_(origin) {}

const Json* Reader::Claim(const char* key) {
  claimed_.insert(key);
  if (!object_.is_object()) return nullptr;
  auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

void Reader::Finish() const {
  if (!object_.is_object()) return;
  for (auto it = object_.begin(); it != object_.end(); ++it) {
    if (claimed_.count(it.key()) == 0) {
      std::string known;
      for (const auto& k : claimed_) known += (known.empty() ? "" : ", ") + k;
      Fail(path_.empty() ? it.key() : path_ + "." + it.key(), "unknown key (known here: " + known + ")");
    }
  }
}

void Reader::Fail(const std::string& path, const std::string& problem) const {
  // Keys and values come from the file: quoted as printable text (a key may hold a newline).
  throw ConfigError(origin_.Where(path) + ": " + (path.empty() ? "" : Printable(path, 200) + ": ") +
                    Printable(problem, 400));
}

void Reader::operator()(const char* key, std::string& value, const OneOf& allowed) {
  const Json* j = Claim(key);
  if (j == nullptr) return;
  std::string v;
  Read(*j, Child(key), v, {});
  for (const auto& a : allowed.values) {
    if (a == v) {
      value = v;
      return;
    }
  }
  std::string list;
  for (const auto& a : allowed.values) list += (list.empty() ? "" : ", ") + a;
  Fail(Child(key), "expected one of " + list + ", got \"" + v + "\"");
}

void Reader::Read(const Json& j, const std::string& path, bool& v, Range) const {
  if (!j.is_boolean()) Fail(path, "expected boolean, got " + TypeName(j));
  v = j.get<bool>();
}

void Reader::Read(const Json& j, const std::string& path, std::string& v, Range) const {
  if (!j.is_string()) Fail(path, "expected string, got " + TypeName(j));
  v = j.get<std::string>();
}

namespace {
std::string FormatNumber(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}
}  // namespace

void Reader::Read(const Json& j, const std::string& path, double& v, Range r) const {
  if (!j.is_number()) Fail(path, "expected number, got " + TypeName(j));
  const double x = j.get<double>();
  if (!std::isfinite(x)) Fail(path, "expected a finite number");
  if (x < r.min || x > r.max) {
    Fail(path, FormatNumber(x) + " is out of range [" + FormatNumber(r.min) + ", " + FormatNumber(r.max) + "]");
  }
  v = x;
}

void Reader::Read(const Json& j, const std::string& path, float& v, Range r) const {
  double wide = 0;
  Read(j, path, wide, r);
  v = static_cast<float>(wide);
}

void Reader::Read(const Json& j, const std::string& path, long long& v, Range r) const {
  if (!j.is_number()) Fail(path, "expected integer, got " + TypeName(j));
  if (!j.is_number_integer()) {
    const double x = j.get<double>();
    if (std::floor(x) != x) Fail(path, "expected integer, got " + FormatNumber(x));
  }
  const double x = j.get<double>();
  if (x < r.min || x > r.max) {
    Fail(path, FormatNumber(x) + " is out of range [" + FormatNumber(r.min) + ", " + FormatNumber(r.max) + "]");
  }
  v = j.is_number_integer() ? j.get<long long>() : static_cast<long long>(x);
}

namespace {

Json ParseOverrideValue(const std::string& text) {
  Json v = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (v.is_discarded()) return Json(text);  // a bare word: a string
  return v;
}

void ApplySet(Json& root, const std::string& arg, Origin& origin) {
  // The argument is quoted printably in every message (it may hold a newline or any byte).
  const std::string quoted = "--set " + Printable(arg, kSetQuote);
  // A JSON document holds UTF-8 only: config.json could not be written.
  if (!IsValidUtf8(arg)) throw ConfigError(quoted + ": not valid UTF-8");
  const size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(quoted + ": expected key.path=value");
  }
  const std::string path = arg.substr(0, eq);
  Json* node = &root;
  size_t start = 0;
  while (true) {
    const size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? dot : dot - start);
    if (key.empty()) throw ConfigError(quoted + ": empty key in path \"" + Printable(path, kSetQuote) + "\"");
    if (!node->is_object()) {
      throw ConfigError(quoted + ": " + Printable(path.substr(0, start ? start - 1 : 0), kSetQuote) + " is a " +
                        TypeName(*node) + ", not an object");
    }
    if (dot == std::string::npos) {
      (*node)[key] = ParseOverrideValue(arg.substr(eq + 1));
      break;
    }
    Json& child = (*node)[key];
    if (child.is_null()) child = Json::object();
    node = &child;
    start = dot + 1;
  }
  origin.sets[path] = arg;
}

}  // namespace

Document LoadDocument(const std::string& file, const std::vector<std::string>& sets) {
  Document doc;
  doc.origin.file = file;
  if (!file.empty()) {
    std::ifstream in(file);
    if (!in) throw ConfigError(file + ": cannot open config file");
    std::stringstream buffer;
    buffer << in.rdbuf();
    try {
      doc.json = Json::parse(buffer.str());
    } catch (const Json::parse_error& e) {
      // nlohmann's message ends with the byte offset; keep that part, drop its error id.
      std::string what = e.what();
      const size_t colon = what.find(": ");
      throw ConfigError(
          file + ": not valid JSON: " + Printable(colon == std::string::npos ? what : what.substr(colon + 2), 300));
    } catch (const Json::exception& e) {  // a number JSON cannot hold, such as 1e400
      const std::string what = e.what();
      const size_t id_end = what.find("] ");
      throw ConfigError(
          file + ": not valid JSON: " + Printable(id_end == std::string::npos ? what : what.substr(id_end + 2), 300));
    }
    // Checked before the overrides, so that a file of the wrong shape is blamed on the file.
    if (!doc.json.is_object()) {
      throw ConfigError(file + ": expected a JSON object at the top level, got " + TypeName(doc.json));
    }
  }
  for (const auto& s : sets) ApplySet(doc.json, s, doc.origin);
  return doc;
}

}  // namespace lslam::config

#include <filesystem>

#include "latentslam/util/atomic_file.h"

namespace lslam::config {

void WriteResolved(const std::string& dir, const Json& resolved) {
  std::filesystem::create_directories(dir);
  WriteFileAtomically(std::filesystem::path(dir) / "config.json", resolved.dump(2) + "\n");
}

}  // namespace lslam::config
