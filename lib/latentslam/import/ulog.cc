#include "latentslam/import/ulog.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>

#include "latentslam/util/errors.h"
#include "latentslam/util/utf8.h"

namespace lslam {

namespace {

constexpr uint8_t kMagic[7] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
constexpr size_t kHeaderBytes = 16;
constexpr size_t kMessageHeaderBytes = 3;  // uint16 size, uint8 type
constexpr uint8_t kIncompatDataAppended = 1;
constexpr int kMaxNesting = 16;

struct Field {
  std::string type;  // a base type or another format's name
  std::string name;
  int count = 1;  // array length (1 for a scalar)
};

struct Format {
  std::string name;
  std::vector<Field> fields;
};

struct Subscription {
  std::string format;
  int multi_id = 0;
  std::vector<std::pair<size_t, size_t>> messages;  // (offset, bytes) of each data payload
};

size_t BaseSize(const std::string& type) {
  static const std::map<std::string, size_t> sizes = {{"int8_t", 1},  {"uint8_t", 1},  {"int16_t", 2}, {"uint16_t", 2},
                                                      {"int32_t", 4}, {"uint32_t", 4}, {"int64_t", 8}, {"uint64_t", 8},
                                                      {"float", 4},   {"double", 8},   {"bool", 1},    {"char", 1}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

double Decode(const std::string& type, const uint8_t* p) {
  const auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return double(v);
  };
  if (type == "float") return get(float{});
  if (type == "double") return get(double{});
  if (type == "int8_t") return get(int8_t{});
  if (type == "uint8_t" || type == "bool" || type == "char") return get(uint8_t{});
  if (type == "int16_t") return get(int16_t{});
  if (type == "uint16_t") return get(uint16_t{});
  if (type == "int32_t") return get(int32_t{});
  if (type == "uint32_t") return get(uint32_t{});
  if (type == "int64_t") return get(int64_t{});
  return get(uint64_t{});
}

template <class T>
T Get(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

struct ULogFile::Impl {
  std::filesystem::path path;
  std::vector<uint8_t> bytes;
  int version = 0;
  uint64_t start_us = 0;
  int dropouts = 0;
  double dropout_ms = 0;
  std::map<std::string, std::string> info;
  std::map<std::string, Format> formats;
  std::map<uint16_t, Subscription> subscriptions;

  [[noreturn]] void Bad(const std::string& problem) const { throw DataError(path.string() + ": " + problem); }

  Format ParseFormat(const std::string& text, size_t at) const {
    const size_t colon = text.find(':');
    if (colon == std::string::npos || colon == 0) {
      Bad(fmt::format("format message at byte {}: no 'name:' before its fields ('{}')", at, Printable(text)));
    }
    Format f;
    f.name = text.substr(0, colon);
    size_t pos = colon + 1;
    while (pos < text.size()) {
      const size_t semi = text.find(';', pos);
      const std::string item = text.substr(pos, semi == std::string::npos ? std::string::npos : semi - pos);
      pos = semi == std::string::npos ? text.size() : semi + 1;
      if (item.empty()) continue;
      const size_t space = item.find(' ');
      if (space == std::string::npos || space == 0 || space + 1 == item.size()) {
        Bad(fmt::format("format '{}' at byte {}: field '{}' is not 'type name'", Printable(f.name), at,
                        Printable(item)));
      }
      Field field;
      field.type = item.substr(0, space);
      field.name = item.substr(space + 1);
      if (const size_t bracket = field.type.find('['); bracket != std::string::npos) {
        const std::string n = field.type.substr(bracket + 1, field.type.size() - bracket - 2);
        if (field.type.back() != ']' || n.empty() || n.size() > 6 ||
            n.find_first_not_of("0123456789") != std::string::npos || std::stoi(n) < 1) {
          Bad(fmt::format("format '{}' at byte {}: bad array type '{}'", Printable(f.name), at, Printable(field.type)));
        }
        field.count = std::stoi(n);
        field.type = field.type.substr(0, bracket);
      }
      f.fields.push_back(field);
    }
    return f;
  }

  // The serialised size of a type: a base type's, or a nested format's fields' sum.
  size_t TypeSize(const std::string& type, int depth = 0) const {
    if (const size_t s = BaseSize(type); s > 0) return s;
    const auto it = formats.find(type);
    if (it == formats.end()) Bad(fmt::format("type '{}' is neither a base type nor a defined format", Printable(type)));
    if (depth > kMaxNesting) Bad(fmt::format("format '{}' nests itself", Printable(type)));
    size_t total = 0;
    for (const auto& f : it->second.fields) total += TypeSize(f.type, depth + 1) * size_t(f.count);
    return total;
  }

  // Checks the flag-bits message (the first after the header, where present) and returns where
  // the log's parts end: with appended data the main part ends at the first appended offset and
  // each appended part at the next one; the last part ends with the file.
  std::vector<size_t> Parts() const {
    std::vector<size_t> cuts;
    const size_t pos = kHeaderBytes;
    if (bytes.size() >= pos + kMessageHeaderBytes && bytes[pos + 2] == 'B') {
      const size_t size = Get<uint16_t>(&bytes[pos]);
      const size_t body = pos + kMessageHeaderBytes;
      if (size < 40 || body + size > bytes.size()) {
        Bad(fmt::format("flag-bits message at byte {}: {} bytes, needs 40 within the file", pos, size));
      }
      const uint8_t* incompat = &bytes[body + 8];
      if ((incompat[0] & ~kIncompatDataAppended) != 0 ||
          std::any_of(incompat + 1, incompat + 8, [](uint8_t b) { return b != 0; })) {
        Bad(fmt::format(
            "uses incompatible ULog flags this reader does not know (incompat_flags "
            "{:02x}{:02x}{:02x}{:02x}{:02x}{:02x}{:02x}{:02x})",
            incompat[0], incompat[1], incompat[2], incompat[3], incompat[4], incompat[5], incompat[6], incompat[7]));
      }
      if ((incompat[0] & kIncompatDataAppended) != 0) {
        for (int i = 0; i < 3; ++i) {
          const uint64_t offset = Get<uint64_t>(&bytes[body + 16 + 8 * size_t(i)]);
          if (offset == 0) continue;
          if (offset < body + size || offset > bytes.size() || (!cuts.empty() && offset <= cuts.back())) {
            Bad(fmt::format("appended data offset {} is outside the file or out of order", offset));
          }
          cuts.push_back(size_t(offset));
        }
      }
    }
    cuts.push_back(bytes.size());
    return cuts;
  }

  // Parses the messages in [begin, end). A part that appended data follows may end in a message
  // the logger had not finished (the PX4 specification allows it): `partial_tail` skips it.
  void ParseMessages(size_t begin, size_t end, bool partial_tail) {
    size_t pos = begin;
    while (pos < end) {
      if (partial_tail &&
          (pos + kMessageHeaderBytes > end || pos + kMessageHeaderBytes + Get<uint16_t>(&bytes[pos]) > end)) {
        return;
      }
      if (pos + kMessageHeaderBytes > end) {
        Bad(fmt::format("truncated: {} bytes left at byte {}, less than a message header", end - pos, pos));
      }
      const size_t size = Get<uint16_t>(&bytes[pos]);
      const char type = char(bytes[pos + 2]);
      const size_t body = pos + kMessageHeaderBytes;
      if (body + size > end) {
        Bad(fmt::format("truncated: the '{}' message at byte {} holds {} bytes but the file ends after {}",
                        Printable(std::string(1, type)), pos, size, end - body));
      }
      const uint8_t* p = &bytes[body];
      const auto need = [&](size_t n, const char* what) {
        if (size < n) Bad(fmt::format("{} message at byte {}: {} bytes, needs at least {}", what, pos, size, n));
      };
      switch (type) {
        case 'B':  // flag bits: checked by Parts(), and only valid as the first message
          if (pos != kHeaderBytes) Bad(fmt::format("flag-bits message at byte {} is not the first message", pos));
          break;
        case 'F': {
          Format f = ParseFormat(std::string(reinterpret_cast<const char*>(p), size), pos);
          formats[f.name] = std::move(f);
          break;
        }
        case 'I': {
          need(1, "info");
          const size_t key_len = p[0];
          need(1 + key_len, "info");
          const std::string key(reinterpret_cast<const char*>(p + 1), key_len);
          const size_t space = key.find(' ');
          if (space != std::string::npos && key.rfind("char[", 0) == 0) {
            info[key.substr(space + 1)] =
                std::string(reinterpret_cast<const char*>(p + 1 + key_len), size - 1 - key_len);
          }
          break;
        }
        case 'A': {
          need(4, "add-logged");
          Subscription s;
          s.multi_id = p[0];
          s.format = std::string(reinterpret_cast<const char*>(p + 3), size - 3);
          if (formats.find(s.format) == formats.end()) {
            Bad(fmt::format("add-logged message at byte {}: topic '{}' has no format", pos, Printable(s.format)));
          }
          subscriptions[Get<uint16_t>(p + 1)] = std::move(s);
          break;
        }
        case 'D': {
          need(2, "data");
          const uint16_t id = Get<uint16_t>(p);
          const auto it = subscriptions.find(id);
          if (it == subscriptions.end()) {
            Bad(fmt::format("data message at byte {} for id {}, which no add-logged message defined", pos, id));
          }
          it->second.messages.emplace_back(body + 2, size - 2);
          break;
        }
        case 'O':
          need(2, "dropout");
          ++dropouts;
          dropout_ms += Get<uint16_t>(p);
          break;
        default:  // parameters, multi info, logged strings, sync, remove-logged, and types added later
          break;
      }
      pos = body + size;
    }
  }

  void Parse() {
    if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
      Bad("not a ULog file (no 'ULog' magic in its first bytes)");
    }
    version = bytes[7];
    start_us = Get<uint64_t>(&bytes[8]);
    size_t begin = kHeaderBytes;
    const std::vector<size_t> parts = Parts();
    for (size_t i = 0; i < parts.size(); ++i) {
      ParseMessages(begin, parts[i], i + 1 < parts.size());
      begin = parts[i];
    }
    for (const auto& [name, format] : formats) TypeSize(name);  // every format resolves
  }

  const Subscription& Find(const std::string& topic) const {
    for (const auto& [id, s] : subscriptions) {
      if (!s.messages.empty() && Name(s) == topic) return s;
    }
    Bad(fmt::format("topic '{}' is not in the log", Printable(topic)));
  }

  static std::string Name(const Subscription& s) {
    return s.multi_id == 0 ? s.format : s.format + "/" + std::to_string(s.multi_id);
  }

  // The byte offset and base type of a top-level field "name" or "name[i]".
  std::optional<std::pair<size_t, std::string>> Locate(const Format& f, const std::string& spec) const {
    std::string name = spec;
    int index = 0;
    if (const size_t b = spec.find('['); b != std::string::npos && spec.back() == ']') {
      name = spec.substr(0, b);
      const std::string n = spec.substr(b + 1, spec.size() - b - 2);
      if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos || n.size() > 6) return std::nullopt;
      index = std::stoi(n);
    }
    size_t offset = 0;
    for (const auto& field : f.fields) {
      const size_t element = TypeSize(field.type);
      if (field.name == name) {
        if (index >= field.count || BaseSize(field.type) == 0) return std::nullopt;
        if (field.count > 1 && spec == name) return std::nullopt;  // an array needs its index
        return std::make_pair(offset + element * size_t(index), field.type);
      }
      offset += element * size_t(field.count);
    }
    return std::nullopt;
  }
};

ULogFile::ULogFile(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.path = path;
  std::ifstream in(path, std::ios::binary);
  if (!in) d.Bad("cannot open it");
  d.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  d.Parse();
}

ULogFile::~ULogFile() = default;
ULogFile::ULogFile(ULogFile&&) noexcept = default;
ULogFile& ULogFile::operator=(ULogFile&&) noexcept = default;

const std::filesystem::path& ULogFile::path() const { return impl_->path; }
int ULogFile::version() const { return impl_->version; }
uint64_t ULogFile::start_us() const { return impl_->start_us; }
int ULogFile::dropouts() const { return impl_->dropouts; }
double ULogFile::dropout_ms() const { return impl_->dropout_ms; }
const std::map<std::string, std::string>& ULogFile::info() const { return impl_->info; }

std::vector<std::string> ULogFile::topics() const {
  std::vector<std::string> out;
  for (const auto& [id, s] : impl_->subscriptions) {
    if (!s.messages.empty()) out.push_back(Impl::Name(s));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool ULogFile::has(const std::string& topic) const {
  return std::any_of(impl_->subscriptions.begin(), impl_->subscriptions.end(),
                     [&](const auto& s) { return !s.second.messages.empty() && Impl::Name(s.second) == topic; });
}

size_t ULogFile::count(const std::string& topic) const { return has(topic) ? impl_->Find(topic).messages.size() : 0; }

bool ULogFile::has_field(const std::string& topic, const std::string& field) const {
  return has(topic) && impl_->Locate(impl_->formats.at(impl_->Find(topic).format), field).has_value();
}

ULogFile::Series ULogFile::Read(const std::string& topic, const std::vector<std::string>& fields) const {
  const Impl& d = *impl_;
  const Subscription& s = d.Find(topic);
  const Format& f = d.formats.at(s.format);
  std::vector<std::pair<size_t, std::string>> where;  // the timestamp, then the fields
  std::vector<std::string> specs = {"timestamp"};
  specs.insert(specs.end(), fields.begin(), fields.end());
  for (const auto& spec : specs) {
    const auto w = d.Locate(f, spec);
    if (!w) d.Bad(fmt::format("topic '{}': no field '{}'", topic, Printable(spec)));
    where.push_back(*w);
  }
  Series out;
  out.columns.assign(fields.size(), {});
  for (size_t m = 0; m < s.messages.size(); ++m) {
    const auto [offset, bytes] = s.messages[m];
    for (size_t i = 0; i < where.size(); ++i) {
      const size_t need = where[i].first + BaseSize(where[i].second);
      if (need > bytes) {
        d.Bad(fmt::format("topic '{}': message {} (byte {}) holds {} bytes, too few for its fields", topic, m, offset,
                          bytes));
      }
      const uint8_t* p = &d.bytes[offset + where[i].first];
      if (i == 0) {
        out.timestamp_us.push_back(Get<uint64_t>(p));
      } else {
        out.columns[i - 1].push_back(Decode(where[i].second, p));
      }
    }
  }
  return out;
}

}  // namespace lslam
