#include "latentslam/io/event_file.h"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "latentslam/util/checksum.h"

namespace lslam {
namespace {

// Protobuf's wire format, the few parts an Event needs.
void Varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(char((v & 0x7F) | 0x80));
    v >>= 7;
  }
  out.push_back(char(v));
}
void Key(std::string& out, int field, int wire_type) { Varint(out, uint64_t(field) << 3 | uint64_t(wire_type)); }
template <class T>
void Fixed(std::string& out, T v) {  // little-endian, as x86-64 stores it
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  out.append(bytes, sizeof(T));
}
void IntField(std::string& out, int field, int64_t v) { Key(out, field, 0), Varint(out, uint64_t(v)); }
void BytesField(std::string& out, int field, const std::string& bytes) {
  Key(out, field, 2);
  Varint(out, bytes.size());
  out += bytes;
}

uint32_t MaskedCrc(const void* data, size_t bytes) {
  const uint32_t crc = Crc32c(data, bytes);
  return ((crc >> 15) | (crc << 17)) + 0xa282ead8u;
}

std::string HostName() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0 || host[0] == '\0') return "localhost";
  return host;
}

uint32_t BigEndian32(const std::string& s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 | uint32_t(uint8_t(s[at + 2])) << 8 |
         uint32_t(uint8_t(s[at + 3]));
}

}  // namespace

EventFileWriter::EventFileWriter(const std::filesystem::path& dir, int64_t start_step) {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  path_ =
      dir / ("events.out.tfevents." + std::to_string(std::chrono::duration_cast<std::chrono::seconds>(now).count()) +
             "." + HostName() + "." + std::to_string(getpid()));
  out_.open(path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error(path_.string() + ": cannot be written: " + std::strerror(errno));
  std::string version;
  BytesField(version, 3, "brain.Event:2");
  WriteEvent(version, 0);
  std::string log, start;
  IntField(start, 1, 1);  // SessionLog.status = START
  BytesField(log, 6, start);
  WriteEvent(log, start_step);
}

void EventFileWriter::AddScalar(const std::string& tag, double value, int64_t step) {
  std::string v, summary;
  BytesField(v, 1, tag);
  Key(v, 2, 5);
  Fixed(v, float(value));
  BytesField(summary, 1, v);
  std::string event;
  BytesField(event, 5, summary);
  WriteEvent(event, step);
}

void EventFileWriter::AddPngImage(const std::string& tag, const std::string& png, int64_t step) {
  static const char kSignature[] = "\x89PNG\r\n\x1a\n";
  if (png.size() < 33 || png.compare(0, 8, kSignature, 8) != 0 || png.compare(12, 4, "IHDR") != 0) {
    throw std::invalid_argument(tag + ": not a PNG image");
  }
  std::string image, v, summary, event;
  IntField(image, 1, BigEndian32(png, 20));                     // height
  IntField(image, 2, BigEndian32(png, 16));                     // width
  IntField(image, 3, png[25] == 6 ? 4 : png[25] == 2 ? 3 : 1);  // colorspace: RGBA, RGB, grey
  BytesField(image, 4, png);
  BytesField(v, 1, tag);
  BytesField(v, 4, image);
  BytesField(summary, 1, v);
  BytesField(event, 5, summary);
  WriteEvent(event, step);
}

void EventFileWriter::WriteEvent(const std::string& fields_after_time, int64_t step) {
  const double wall_time = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  std::string data;
  Key(data, 1, 1);
  Fixed(data, wall_time);
  IntField(data, 2, step);
  data += fields_after_time;
  std::string record;
  Fixed(record, uint64_t(data.size()));
  Fixed(record, MaskedCrc(record.data(), 8));
  record += data;
  Fixed(record, MaskedCrc(data.data(), data.size()));
  errno = 0;
  out_.write(record.data(), std::streamsize(record.size()));
  out_.flush();
  if (!out_) throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno != 0 ? errno : EIO));
}

}  // namespace lslam
