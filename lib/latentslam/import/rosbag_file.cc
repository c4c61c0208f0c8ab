#include "latentslam/import/rosbag_file.h"

#include <bzlib.h>
#include <fmt/format.h>
#include <lz4frame.h>

#include <cstring>

#include "latentslam/util/errors.h"
#include "latentslam/util/utf8.h"

namespace lslam {

namespace {

constexpr char kVersionLine[] = "#ROSBAG V2.0\n";
constexpr size_t kVersionBytes = sizeof(kVersionLine) - 1;
constexpr uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpChunk = 0x05, kOpChunkInfo = 0x06, kOpConnection = 0x07;
constexpr uint32_t kMaxRecordPart = 1u << 30;  // a header or data part of at most 1 GiB

using Fields = std::map<std::string, std::string>;

template <class T>
T Get(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// A record's header fields (length-prefixed "name=value"), or false when malformed.
bool ParseFields(const uint8_t* p, size_t n, Fields& out) {
  out.clear();
  size_t pos = 0;
  while (pos < n) {
    if (n - pos < 4) return false;
    const uint32_t len = Get<uint32_t>(p + pos);
    pos += 4;
    if (len > n - pos) return false;
    const std::string field(reinterpret_cast<const char*>(p + pos), len);
    pos += len;
    const size_t eq = field.find('=');
    if (eq == std::string::npos) return false;
    out[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return true;
}

template <class T>
T Field(const Fields& f, const char* name, const std::string& where) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != sizeof(T)) {
    throw DataError(fmt::format("{}: field '{}' missing or not {} bytes", where, name, sizeof(T)));
  }
  return Get<T>(reinterpret_cast<const uint8_t*>(it->second.data()));
}

uint8_t Op(const Fields& f, const std::string& where) { return Field<uint8_t>(f, "op", where); }

// One record of the file at `offset`: its header fields and data. Throws naming the offset.
uint64_t ReadRecord(std::ifstream& in, const std::string& file, uint64_t offset, uint64_t size, Fields& header,
                    std::vector<uint8_t>& data) {
  const auto fail = [&](const std::string& problem) {
    throw DataError(fmt::format("{}: record at byte {}: {}", file, offset, problem));
  };
  uint64_t pos = offset;
  const auto part = [&](std::vector<uint8_t>& out) {
    if (size - pos < 4) fail(fmt::format("truncated: the file ends {} bytes after it", size - offset));
    uint8_t len_bytes[4];
    in.seekg(std::streamoff(pos));
    in.read(reinterpret_cast<char*>(len_bytes), 4);
    const uint32_t len = Get<uint32_t>(len_bytes);
    pos += 4;
    if (len > kMaxRecordPart || len > size - pos)
      fail(fmt::format("truncated: a part of {} bytes runs past the end", len));
    out.resize(len);
    in.read(reinterpret_cast<char*>(out.data()), std::streamsize(len));
    if (!in) fail("cannot be read");
    pos += len;
  };
  std::vector<uint8_t> header_bytes;
  part(header_bytes);
  if (!ParseFields(header_bytes.data(), header_bytes.size(), header)) fail("malformed header fields");
  part(data);
  return pos;
}

// Records inside a decompressed chunk.
bool ParseRecordIn(const std::vector<uint8_t>& buf, size_t& pos, Fields& header, const uint8_t*& data, size_t& n,
                   const std::string& where) {
  if (pos == buf.size()) return false;
  const auto part = [&](const uint8_t*& p, size_t& len) {
    if (buf.size() - pos < 4) return false;
    len = Get<uint32_t>(&buf[pos]);
    pos += 4;
    if (len > buf.size() - pos) return false;
    p = &buf[pos];
    pos += len;
    return true;
  };
  const uint8_t* h = nullptr;
  size_t hn = 0;
  if (!part(h, hn) || !ParseFields(h, hn, header) || !part(data, n)) {
    throw DataError(fmt::format("{}: record at byte {} of the chunk is malformed", where, pos));
  }
  return true;
}

void Decompress(const std::string& compression, const std::vector<uint8_t>& in, uint32_t size,
                std::vector<uint8_t>& out, const std::string& where) {
  if (size > kMaxRecordPart)
    throw DataError(fmt::format("{}: {} bytes uncompressed, over the 1 GiB limit of a chunk", where, size));
  if (compression == "none" && in.size() != size) {
    throw DataError(where + ": uncompressed chunk of " + std::to_string(in.size()) + " bytes, its header says " +
                    std::to_string(size));
  }
  out.resize(size);
  if (compression == "none") {
    std::memcpy(out.data(), in.data(), size);
    return;
  }
  if (compression == "bz2") {
    unsigned int n = size;
    const int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &n,
                                              const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                              unsigned(in.size()), 0, 0);
    if (rc != BZ_OK || n != size)
      throw DataError(fmt::format("{}: bz2 chunk does not decompress (bzip2 error {})", where, rc));
    return;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw std::runtime_error("lz4: no context");
    size_t out_n = size, in_n = in.size();
    const size_t rc = LZ4F_decompress(ctx, out.data(), &out_n, in.data(), &in_n, nullptr);
    LZ4F_freeDecompressionContext(ctx);
    if (LZ4F_isError(rc) || out_n != size) {
      throw DataError(fmt::format("{}: lz4 chunk does not decompress ({})", where,
                                  LZ4F_isError(rc) ? LZ4F_getErrorName(rc) : "short"));
    }
    return;
  }
  throw DataError(where + ": chunk compression '" + Printable(compression) + "' is not none, bz2 or lz4");
}

}  // namespace

RosBagFile::RosBagFile(const std::filesystem::path& path) : path_(path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(file + ": cannot be opened");
  std::error_code ec;
  size_ = std::filesystem::file_size(path, ec);
  char line[kVersionBytes] = {};
  in.read(line, kVersionBytes);
  if (!in || std::string(line, kVersionBytes) != kVersionLine) {
    if (in && std::string(line, 9) == "#ROSBAG V") {
      throw DataError(file + ": a ROS bag of version " + Printable(std::string(line + 9, 3)) + "; only 2.0 is read");
    }
    throw DataError(file + ": not a ROS bag (no '#ROSBAG V2.0' line)");
  }
  Fields header;
  std::vector<uint8_t> data;
  ReadRecord(in, file, kVersionBytes, size_, header, data);
  const std::string where = file + ": bag header";
  if (Op(header, where) != kOpBagHeader) throw DataError(where + ": the first record is not the bag header");
  index_pos_ = Field<uint64_t>(header, "index_pos", where);
  if (index_pos_ == 0 || index_pos_ > size_) {
    throw DataError(file + ": not indexed (its recording was not closed; `rosbag reindex` repairs it)");
  }
  for (uint64_t pos = index_pos_; pos < size_;) {
    const std::string at = fmt::format("{}: index record at byte {}", file, pos);
    pos = ReadRecord(in, file, pos, size_, header, data);
    const uint8_t op = Op(header, at);
    if (op == kOpConnection) {
      Connection c;
      c.id = Field<uint32_t>(header, "conn", at);
      c.topic = header.count("topic") ? header.at("topic") : "";
      Fields ch;
      if (!ParseFields(data.data(), data.size(), ch)) throw DataError(at + ": malformed connection header");
      c.type = ch.count("type") ? ch.at("type") : "";
      c.md5sum = ch.count("md5sum") ? ch.at("md5sum") : "";
      const uint64_t seen = connections_.count(c.id) ? connections_[c.id].messages : 0;
      connections_[c.id] = c;
      connections_[c.id].messages = seen;
    } else if (op == kOpChunkInfo) {
      const uint32_t count = Field<uint32_t>(header, "count", at);
      if (data.size() < size_t(count) * 8) throw DataError(at + ": chunk info shorter than its count");
      for (uint32_t i = 0; i < count; ++i) {
        connections_[Get<uint32_t>(&data[8 * i])].messages += Get<uint32_t>(&data[8 * i + 4]);
      }
    }
  }
}

RosBagFile::Cursor::Cursor(const RosBagFile& bag) : bag_(bag), in_(bag.path_, std::ios::binary) {
  if (!in_) throw DataError(bag.path_.string() + ": cannot be opened");
  Fields header;
  std::vector<uint8_t> data;
  offset_ = ReadRecord(in_, bag.path_.string(), kVersionBytes, bag.size_, header, data);  // past the bag header
}

bool RosBagFile::Cursor::Next(uint32_t& connection, uint64_t& time_ns, const uint8_t*& data, size_t& size) {
  const std::string file = bag_.path_.string();
  Fields header;
  for (;;) {
    while (ParseRecordIn(chunk_, in_chunk_, header, data, size, chunk_where_)) {
      if (Op(header, file + ": chunk record") != kOpMessage) continue;
      const std::string where = file + ": message record";
      connection = Field<uint32_t>(header, "conn", where);
      const uint64_t t = Field<uint64_t>(header, "time", where);  // sec, then nsec (two uint32)
      time_ns = (t & 0xffffffffull) * 1'000'000'000ull + (t >> 32);
      return true;
    }
    if (offset_ >= bag_.index_pos_) return false;
    std::vector<uint8_t> raw;
    const uint64_t at = offset_;
    offset_ = ReadRecord(in_, file, offset_, bag_.size_, header, raw);
    const std::string where = fmt::format("{}: chunk at byte {}", file, at);
    if (Op(header, where) != kOpChunk) continue;  // index data between chunks
    const auto c = header.find("compression");
    Decompress(c == header.end() ? "none" : c->second, raw, Field<uint32_t>(header, "size", where), chunk_, where);
    in_chunk_ = 0;
    chunk_where_ = where;
  }
}

}  // namespace lslam
