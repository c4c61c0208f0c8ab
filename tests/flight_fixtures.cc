#include "flight_fixtures.h"

#include <H5Cpp.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <stdexcept>

namespace lslam::testing {
namespace fs = std::filesystem;

SampleFlight MakeSampleFlight(size_t frames, int height, int width, bool groundtruth) {
  SampleFlight f;
  f.height = height;
  f.width = width;
  f.rgb.resize(frames * size_t(height) * size_t(width) * 3);
  for (size_t i = 0; i < f.rgb.size(); ++i) {
    f.rgb[i] = static_cast<uint8_t>((i * 2654435761u) >> 13);
  }
  auto& t = f.tracks;
  t.action_names = DefaultActionNames();
  t.actions.resize(static_cast<Eigen::Index>(frames), 4);
  t.odometry.resize(static_cast<Eigen::Index>(frames), 4);
  if (groundtruth) {
    t.groundtruth_columns = DefaultGroundTruthColumns();
    t.groundtruth.resize(static_cast<Eigen::Index>(frames), 6);
  }
  for (size_t n = 0; n < frames; ++n) {
    const auto r = static_cast<Eigen::Index>(n);
    const float x = static_cast<float>(n);
    t.timestamps.push_back(0.1 * double(n) + 1e-3);
    t.actions.row(r) << 0.01f * x, -0.5f, 0.25f, 1.0f / (1.0f + x);
    t.odometry.row(r) << 0.5f * x, 0.1f * x, 1.2f, 0.003f * x;
    if (groundtruth) t.groundtruth.row(r) << 0.49f * x, 0.11f * x, 1.25f, 0.0031f * x, 0.01f, -0.02f;
  }
  return f;
}

void WriteSampleFlight(const fs::path& path, const SampleFlight& f, int compression_level) {
  FlightWriter::Options o;
  o.height = f.height;
  o.width = f.width;
  o.action_names = f.tracks.action_names;
  o.groundtruth_columns = f.tracks.groundtruth_columns;
  o.compression_level = compression_level;
  FlightWriter w(path, o);
  const size_t bytes = size_t(f.height) * size_t(f.width) * 3;
  for (size_t n = 0; n < f.size(); ++n) {
    const auto r = static_cast<Eigen::Index>(n);
    w.Append(f.rgb.data() + n * bytes, f.tracks.timestamps[n], f.tracks.actions.row(r).data(),
             f.tracks.odometry.row(r).data(),
             f.tracks.has_groundtruth() ? f.tracks.groundtruth.row(r).data() : nullptr);
  }
  w.Finish();
}

fs::path TestDir(const std::string& name) {
  // Per process too: CTest runs the tests of one binary in parallel processes.
  const fs::path dir = fs::temp_directory_path() / ("lslam-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void DeleteLink(const fs::path& file, const std::string& name) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  f.unlink(name);
}

void ReplaceDataset(const fs::path& file, const std::string& name, long long type,
                    const std::vector<unsigned long long>& dims, const std::vector<double>& data) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  f.unlink(name);
  std::vector<hsize_t> d(dims.begin(), dims.end());
  const H5::DataSpace space(static_cast<int>(d.size()), d.data());
  const H5::DataType t(static_cast<hid_t>(type));
  H5::DataSet ds = f.createDataSet(name, t, space);
  if (!data.empty()) ds.write(data.data(), H5::PredType::NATIVE_DOUBLE);
}

void SetStringAttribute(const fs::path& file, const std::string& object, const std::string& attr,
                        const std::vector<std::string>& values) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  if (H5Aexists_by_name(f.getId(), object.c_str(), attr.c_str(), H5P_DEFAULT) > 0) {
    H5Adelete_by_name(f.getId(), object.c_str(), attr.c_str(), H5P_DEFAULT);
  }
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  const hsize_t n = values.size();
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  const hid_t obj = H5Oopen(f.getId(), object.c_str(), H5P_DEFAULT);
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(obj, attr.c_str(), t.getId(), space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, t.getId(), ptrs.data());
  H5Aclose(a);
  H5Sclose(space);
  H5Oclose(obj);
}

void SetIntAttribute(const fs::path& file, const std::string& object, const std::string& attr, int value) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  if (H5Aexists_by_name(f.getId(), object.c_str(), attr.c_str(), H5P_DEFAULT) > 0) {
    H5Adelete_by_name(f.getId(), object.c_str(), attr.c_str(), H5P_DEFAULT);
  }
  const hid_t obj = H5Oopen(f.getId(), object.c_str(), H5P_DEFAULT);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, attr.c_str(), H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT, &value);
  H5Aclose(a);
  H5Sclose(space);
  H5Oclose(obj);
}

void DeleteAttribute(const fs::path& file, const std::string& object, const std::string& attr) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  H5Adelete_by_name(f.getId(), object.c_str(), attr.c_str(), H5P_DEFAULT);
}

void Truncate(const fs::path& file, double keep_fraction) {
  const auto size = fs::file_size(file);
  fs::resize_file(file, static_cast<uintmax_t>(double(size) * keep_fraction));
}

CommandResult RunCommand(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("popen failed: " + command);
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

int FreeTcpPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  close(fd);
  if (!ok) throw std::runtime_error("no free TCP port");
  return ntohs(addr.sin_port);
}

std::string PythonWithH5py() {
  // Debian's interpreter, not whatever python3 comes first on PATH (PLATFORM-NOTES.md).
  const std::string python = "/usr/bin/python3";
  if (!fs::exists(python)) return "";
  return RunCommand(python + " -c 'import h5py, numpy'").status == 0 ? python : "";
}

std::string PythonWithProtobuf() {
  const std::string python = "/usr/bin/python3";
  if (!fs::exists(python)) return "";
  return RunCommand(python + " -c 'import google.protobuf'").status == 0 ? python : "";
}

std::string RealDataDir() { return std::string(LSLAM_SOURCE_DIR) + "/../shared/data/real"; }

}  // namespace lslam::testing
