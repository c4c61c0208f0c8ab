#include "latentslam/io/flight.h"

#include <H5Cpp.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <system_error>

#include "latentslam/io/flight_trial_read.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/utf8.h"

namespace lslam {
namespace fs = std::filesystem;

std::vector<std::string> DefaultActionNames() { return {"yaw", "pitch", "roll", "thrust"}; }
std::vector<std::string> OdometryColumns() { return {"x", "y", "z", "yaw"}; }
std::vector<std::string> DefaultGroundTruthColumns() { return {"x", "y", "z", "yaw", "roll", "pitch"}; }

namespace {

constexpr const char* kRgb = "/camera/rgb";
constexpr const char* kTimestamp = "/camera/timestamp";
constexpr const char* kAction = "/action";
constexpr const char* kOdometry = "/odometry/pose";
constexpr const char* kGroundTruth = "/groundtruth/pose";

// HDF5 prints its error stack to stderr by default, per thread; our messages replace it.
void SilenceHdf5() {
  thread_local bool silenced = false;
  if (!silenced) {
    H5::Exception::dontPrint();
    silenced = true;
  }
}

[[noreturn]] void Fail(const fs::path& file, const std::string& where, const std::string& problem) {
  throw DataError(file.string() + ": " + (where.empty() ? "" : where + ": ") + problem);
}

std::string Shape(const std::vector<hsize_t>& dims) {
  std::ostringstream s;
  s << "[";
  for (size_t i = 0; i < dims.size(); ++i) s << (i ? ", " : "") << dims[i];
  s << "]";
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// Reading helpers

bool LinkExists(const H5::H5File& f, const std::string& path) {
  // H5Lexists needs every parent to exist, so walk the path one component at a time.
  size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, pos);
    if (H5Lexists(f.getId(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

std::vector<hsize_t> Dims(const H5::DataSet& ds) {
  const H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(static_cast<size_t>(space.getSimpleExtentNdims()));
  if (!dims.empty()) space.getSimpleExtentDims(dims.data());
  return dims;
}

enum class Kind { kUint8, kFloat32, kFloat64 };

const char* KindName(Kind k) {
  switch (k) {
    case Kind::kUint8:
      return "uint8";
    case Kind::kFloat32:
      return "float32";
    case Kind::kFloat64:
      return "float64";
  }
  return "?";
}

std::string TypeDescription(const H5::DataSet& ds) {
  const H5::DataType t = ds.getDataType();
  const size_t bits = t.getSize() * 8;
  switch (ds.getTypeClass()) {
    case H5T_INTEGER:
      return (H5Tget_sign(t.getId()) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
    case H5T_FLOAT:
      return "float" + std::to_string(bits);
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    default:
      return "a non-numeric type";
  }
}

bool HasKind(const H5::DataSet& ds, Kind k) {
  const H5::DataType t = ds.getDataType();
  switch (k) {
    case Kind::kUint8:
      return ds.getTypeClass() == H5T_INTEGER && t.getSize() == 1 && H5Tget_sign(t.getId()) == H5T_SGN_NONE;
    case Kind::kFloat32:
      return ds.getTypeClass() == H5T_FLOAT && t.getSize() == 4;
    case Kind::kFloat64:
      return ds.getTypeClass() == H5T_FLOAT && t.getSize() == 8;
  }
  return false;
}

// Opens a dataset and checks its element type and rank.
H5::DataSet OpenChecked(const H5::H5File& f, const fs::path& file, const char* name, Kind kind, int rank,
                        std::vector<hsize_t>& dims) {
  if (!LinkExists(f, name)) Fail(file, name, "missing dataset");
  H5::DataSet ds;
  try {
    ds = f.openDataSet(name);
  } catch (const H5::Exception&) {
    Fail(file, name, "is not a dataset");
  }
  if (!HasKind(ds, kind)) {
    Fail(file, name, std::string("expected ") + KindName(kind) + ", got " + TypeDescription(ds));
  }
  dims = Dims(ds);
  if (static_cast<int>(dims.size()) != rank) {
    Fail(file, name,
         "expected rank " + std::to_string(rank) + ", got rank " + std::to_string(dims.size()) + " " + Shape(dims));
  }
  return ds;
}

void CheckRows(const fs::path& file, const char* name, const std::vector<hsize_t>& dims, hsize_t frames) {
  if (dims[0] != frames) {
    Fail(file, name,
         "has " + std::to_string(dims[0]) + " rows but " + kRgb + " has " + std::to_string(frames) + " frames");
  }
}

template <class T>
void ReadAll(const fs::path& file, const char* name, const H5::DataSet& ds, const H5::PredType& type, T* dst) {
  try {
    ds.read(dst, type);
  } catch (const H5::Exception& e) {
    Fail(file, name, "cannot read data (" + std::string(e.getCDetailMsg()) + ")");
  }
}

RowMatrixXf ReadMatrix(const fs::path& file, const char* name, const H5::DataSet& ds,
                       const std::vector<hsize_t>& dims) {
  RowMatrixXf m(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  if (m.size() > 0) ReadAll(file, name, ds, H5::PredType::NATIVE_FLOAT, m.data());
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!std::isfinite(m(r, c))) {
        Fail(file, name,
             "non-finite value (" + std::to_string(m(r, c)) + ") at row " + std::to_string(r) + ", column " +
                 std::to_string(c));
      }
    }
  }
  return m;
}

// Reads a string attribute holding one string or an array of strings, variable or fixed length.
std::vector<std::string> ReadStrings(const H5::Attribute& attr) {
  const H5::DataType type = attr.getDataType();
  if (type.getClass() != H5T_STRING) throw std::runtime_error("not a string attribute");
  const H5::DataSpace space = attr.getSpace();
  const hssize_t n = space.getSimpleExtentNpoints();
  std::vector<std::string> out;
  if (H5Tis_variable_str(type.getId()) > 0) {
    std::vector<char*> ptrs(static_cast<size_t>(n), nullptr);
    try {
      attr.read(type, ptrs.data());
    } catch (const H5::Exception&) {  // a read that failed midway may have allocated some strings
      H5Dvlen_reclaim(type.getId(), space.getId(), H5P_DEFAULT, ptrs.data());
      throw;
    }
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    H5Dvlen_reclaim(type.getId(), space.getId(), H5P_DEFAULT, ptrs.data());
  } else {
    const size_t len = type.getSize();
    std::vector<char> buf(len * static_cast<size_t>(n));
    attr.read(type, buf.data());
    for (hssize_t i = 0; i < n; ++i) {
      const char* p = buf.data() + static_cast<size_t>(i) * len;
      out.emplace_back(p, strnlen(p, len));
    }
  }
  return out;
}

std::vector<std::string> ReadNames(const fs::path& file, const H5::DataSet& ds, const char* where,
                                   const char* attr_name) {
  if (!ds.attrExists(attr_name)) {
    Fail(file, std::string(where) + " attribute '" + attr_name + "'", "missing");
  }
  try {
    return ReadStrings(ds.openAttribute(attr_name));
  } catch (...) {  // std::exception or H5::Exception
    Fail(file, std::string(where) + " attribute '" + attr_name + "'", "expected an array of strings");
  }
}

// ---------------------------------------------------------------------------------------------
// Writing helpers

// Strings are fixed-length UTF-8, NUL-padded: variable-length ones live in HDF5's global heap,
// the one part of the file format without a checksum (a damaged one hangs Debian's libhdf5).
// Attributes sit in the checksummed object headers.
void WriteStringsAttr(H5::H5Object& obj, const char* name, const std::vector<std::string>& v, bool scalar = false) {
  size_t longest = 1;
  for (const auto& s : v) longest = std::max(longest, s.size());
  H5::StrType t(H5::PredType::C_S1, longest);
  t.setCset(H5T_CSET_UTF8);
  t.setStrpad(H5T_STR_NULLPAD);
  std::string packed(longest * v.size(), '\0');
  for (size_t i = 0; i < v.size(); ++i) packed.replace(i * longest, v[i].size(), v[i]);
  const hsize_t n = v.size();
  H5::Attribute a = obj.createAttribute(name, t, scalar ? H5::DataSpace(H5S_SCALAR) : H5::DataSpace(1, &n));
  a.write(t, packed.data());
}

void WriteStringAttr(H5::H5Object& obj, const char* name, const std::string& value) {
  WriteStringsAttr(obj, name, {value}, /*scalar=*/true);
}

// Why a write HDF5 reports as failed failed: the system's reason (a full disk, say) when the
// library left it in errno, which its own message ("H5Dwrite failed") does not give.
std::string WriteFailure(const H5::Exception& e) {
  const int err = errno;
  return (err != 0 ? std::string(std::strerror(err)) + " (" : std::string("(")) + e.getDetailMsg() + ")";
}

// Creation properties without modification times, so the same flight gives the same bytes.
H5::DSetCreatPropList UntimedDatasetProps() {
  H5::DSetCreatPropList props;
  H5Pset_obj_track_times(props.getId(), false);
  return props;
}

H5::Group CreateGroup(H5::H5File& file, const char* name) {
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, false);
  const hid_t id = H5Gcreate2(file.getId(), name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (id < 0) throw H5::GroupIException("CreateGroup", std::string("cannot create ") + name);
  H5::Group group(id);
  H5Gclose(id);  // the C++ object holds its own reference
  return group;
}

// Chunked (filters need chunks) with the Fletcher-32 checksum filter: a damaged chunk is an
// HDF5 read error ("checksum verification failed") instead of wrong numbers.
H5::DSetCreatPropList ChecksummedProps(int rank, const hsize_t* dims) {
  H5::DSetCreatPropList props = UntimedDatasetProps();
  std::vector<hsize_t> chunk(dims, dims + rank);
  chunk[0] = std::min<hsize_t>(chunk[0], 4096);
  props.setChunk(rank, chunk.data());
  props.setFletcher32();
  return props;
}

void WriteFloatMatrix(H5::Group& group, const char* name, const std::vector<float>& data, hsize_t rows, hsize_t cols,
                      const std::vector<std::string>& columns, const char* columns_attr) {
  const hsize_t dims[2] = {rows, cols};
  H5::DataSet ds =
      group.createDataSet(name, H5::PredType::IEEE_F32LE, H5::DataSpace(2, dims), ChecksummedProps(2, dims));
  ds.write(data.data(), H5::PredType::NATIVE_FLOAT);
  WriteStringsAttr(ds, columns_attr, columns);
}

}  // namespace

// =============================================================================================
// FlightReader

struct FlightReader::Impl {
  fs::path path;
  H5::H5File file;
  H5::DataSet rgb;
  int height = 0;
  int width = 0;
  size_t frames = 0;
  FlightTracks tracks;
};

// A function-try-block: whatever HDF5 call trips on damaged metadata (H5::Exception is not a
// std::exception) becomes the same one-line DataError as the checks below.
namespace {

// The root attributes: format name and version.
void CheckFormatAttributes(const H5::H5File& file, const fs::path& path) {
  const H5::Group root = file.openGroup("/");
  if (!root.attrExists("format")) {
    Fail(path, "attribute /format",
         std::string("missing (expected \"") + kFlightFormatName + "\"; is this a flight file?)");
  }
  std::vector<std::string> format;
  try {
    format = ReadStrings(root.openAttribute("format"));
  } catch (...) {  // std::exception or H5::Exception
    Fail(path, "attribute /format", "expected a string");
  }
  if (format.size() != 1 || format[0] != kFlightFormatName) {
    Fail(path, "attribute /format",
         std::string("expected \"") + kFlightFormatName + "\", got \"" + (format.empty() ? "" : Printable(format[0])) +
             "\"");
  }
  if (!root.attrExists("version")) Fail(path, "attribute /version", "missing");
  {
    const H5::Attribute v = root.openAttribute("version");
    if (v.getTypeClass() != H5T_INTEGER || v.getSpace().getSimpleExtentNpoints() != 1) {
      Fail(path, "attribute /version", "expected an integer");
    }
    long long version = 0;
    v.read(H5::PredType::NATIVE_LLONG, &version);
    if (version != kFlightFormatVersion) {
      Fail(path, "attribute /version",
           "unsupported version " + std::to_string(version) + " (this build reads version " +
               std::to_string(kFlightFormatVersion) + ")");
    }
  }
}

// camera/timestamp: finite and strictly increasing, one per frame.
void ReadTimestamps(const H5::H5File& file, const fs::path& path, hsize_t n, std::vector<double>& timestamps) {
  std::vector<hsize_t> dims;
  const H5::DataSet ts = OpenChecked(file, path, kTimestamp, Kind::kFloat64, 1, dims);
  CheckRows(path, kTimestamp, dims, n);
  timestamps.resize(n);
  ReadAll(path, kTimestamp, ts, H5::PredType::NATIVE_DOUBLE, timestamps.data());
  for (size_t i = 0; i < n; ++i) {
    const double t = timestamps[i];
    if (!std::isfinite(t)) Fail(path, kTimestamp, "non-finite value at frame " + std::to_string(i));
    if (i > 0 && !(t > timestamps[i - 1])) {
      std::ostringstream s;
      s.precision(17);
      s << "not strictly increasing at frame " << i << " (" << t << " after " << timestamps[i - 1] << ")";
      Fail(path, kTimestamp, s.str());
    }
  }
}

// action, with its column names.
void ReadActions(const H5::H5File& file, const fs::path& path, hsize_t n, FlightTracks& tracks) {
  std::vector<hsize_t> dims;
  const H5::DataSet act = OpenChecked(file, path, kAction, Kind::kFloat32, 2, dims);
  CheckRows(path, kAction, dims, n);
  if (dims[1] == 0) Fail(path, kAction, "has zero columns");
  if (dims[1] > kMaxActions)
    Fail(path, kAction,
         "has " + std::to_string(dims[1]) + " columns, over the " + std::to_string(kMaxActions) + " a flight may have");
  tracks.action_names = ReadNames(path, act, kAction, "names");
  if (tracks.action_names.size() != dims[1]) {
    Fail(path, std::string(kAction) + " attribute 'names'",
         "names " + std::to_string(tracks.action_names.size()) + " columns but the dataset has " +
             std::to_string(dims[1]));
  }
  for (const auto& name : tracks.action_names) {
    if (name.empty() || !IsValidUtf8(name))
      Fail(path, std::string(kAction) + " attribute 'names'", "holds an empty or non-UTF-8 name");
  }
  tracks.actions = ReadMatrix(path, kAction, act, dims);
}

// groundtruth/pose when there is one, with its column names.
void ReadGroundTruth(const H5::H5File& file, const fs::path& path, hsize_t n, FlightTracks& tracks) {
  std::vector<hsize_t> dims;
  if (LinkExists(file, "/groundtruth")) {
    const H5::DataSet gt = OpenChecked(file, path, kGroundTruth, Kind::kFloat32, 2, dims);
    CheckRows(path, kGroundTruth, dims, n);
    if (dims[1] < 4) {
      Fail(path, kGroundTruth, "expected at least 4 columns (x, y, z, yaw), got shape " + Shape(dims));
    }
    tracks.groundtruth = ReadMatrix(path, kGroundTruth, gt, dims);
    if (gt.attrExists("columns")) {
      tracks.groundtruth_columns = ReadNames(path, gt, kGroundTruth, "columns");
      if (tracks.groundtruth_columns.size() != dims[1]) {
        Fail(path, std::string(kGroundTruth) + " attribute 'columns'",
             "names " + std::to_string(tracks.groundtruth_columns.size()) + " columns but the dataset has " +
                 std::to_string(dims[1]));
      }
    } else {
      const auto defaults = DefaultGroundTruthColumns();
      for (hsize_t c = 0; c < dims[1]; ++c) {
        tracks.groundtruth_columns.push_back(c < defaults.size() ? defaults[c] : "c" + std::to_string(c));
      }
    }
  }
}

}  // namespace

FlightReader::FlightReader(const fs::path& path, TrialRead trial_read) try : impl_(std::make_unique<Impl>()) {
  SilenceHdf5();
  Impl& d = *impl_;
  d.path = path;
  std::error_code ec;
  if (!fs::exists(path, ec)) Fail(path, "", "does not exist");
  if (!fs::is_regular_file(path, ec)) Fail(path, "", "is not a regular file");
  if (H5Fis_hdf5(path.c_str()) <= 0) Fail(path, "", "not an HDF5 file");
  if (trial_read == TrialRead::kIfUnchecksummed && !HasChecksummedSuperblock(path)) {
    TrialReadInChildProcess(path, TrialReadSeconds(double(fs::file_size(path, ec))));
  }
  try {
    // No chunk cache: every read takes whole frames (one chunk each) that the next read does not
    // take again, and a cache of 1 MiB per open flight is what data.stream paid per flight.
    H5::FileAccPropList access;
    access.setCache(0, 0, 0, 1.0);
    d.file.openFile(path.string(), H5F_ACC_RDONLY, access);
  } catch (const H5::Exception& e) {
    Fail(path, "", "cannot open as HDF5, truncated or damaged (" + std::string(e.getCDetailMsg()) + ")");
  }

  CheckFormatAttributes(d.file, path);

  // Frames.
  std::vector<hsize_t> dims;
  d.rgb = OpenChecked(d.file, path, kRgb, Kind::kUint8, 4, dims);
  if (dims[3] != 3) Fail(path, kRgb, "expected 3 colour channels, got shape " + Shape(dims));
  if (dims[0] == 0) Fail(path, kRgb, "zero frames");
  if (dims[1] == 0 || dims[2] == 0) Fail(path, kRgb, "empty image size " + Shape(dims));
  if (dims[1] > kMaxFrameSide || dims[2] > kMaxFrameSide) {
    Fail(path, kRgb,
         "image size " + Shape(dims) + " is over the " + std::to_string(kMaxFrameSide) +
             " pixels per side a flight may have");
  }
  if (dims[0] > kMaxFrames) {
    Fail(path, kRgb,
         std::to_string(dims[0]) + " frames is over the " + std::to_string(kMaxFrames) + " a flight may have");
  }
  d.frames = dims[0];
  d.height = static_cast<int>(dims[1]);
  d.width = static_cast<int>(dims[2]);
  const hsize_t n = dims[0];

  ReadTimestamps(d.file, path, n, d.tracks.timestamps);
  ReadActions(d.file, path, n, d.tracks);

  // Odometry.
  const H5::DataSet odo = OpenChecked(d.file, path, kOdometry, Kind::kFloat32, 2, dims);
  CheckRows(path, kOdometry, dims, n);
  if (dims[1] != 4) Fail(path, kOdometry, "expected 4 columns (x, y, z, yaw), got shape " + Shape(dims));
  d.tracks.odometry = ReadMatrix(path, kOdometry, odo, dims);
  ReadGroundTruth(d.file, path, n, d.tracks);
} catch (const H5::Exception& e) {
  Fail(path, "", "damaged HDF5 metadata (" + std::string(e.getCDetailMsg()) + ")");
}

FlightReader::~FlightReader() = default;
FlightReader::FlightReader(FlightReader&&) noexcept = default;
FlightReader& FlightReader::operator=(FlightReader&&) noexcept = default;

const fs::path& FlightReader::path() const { return impl_->path; }
size_t FlightReader::size() const { return impl_->frames; }
int FlightReader::height() const { return impl_->height; }
int FlightReader::width() const { return impl_->width; }
const FlightTracks& FlightReader::tracks() const { return impl_->tracks; }

void FlightReader::ReadFrames(size_t first, size_t count, uint8_t* rgb) const {
  SilenceHdf5();
  const Impl& d = *impl_;
  if (count == 0) return;
  if (first >= d.frames || count > d.frames - first) {
    Fail(d.path, kRgb,
         "frames [" + std::to_string(first) + ", " + std::to_string(first + count) + ") outside the flight's " +
             std::to_string(d.frames) + " frames");
  }
  const hsize_t start[4] = {first, 0, 0, 0};
  const hsize_t extent[4] = {count, hsize_t(d.height), hsize_t(d.width), 3};
  try {
    H5::DataSpace file_space = d.rgb.getSpace();
    file_space.selectHyperslab(H5S_SELECT_SET, extent, start);
    const H5::DataSpace memory_space(4, extent);
    d.rgb.read(rgb, H5::PredType::NATIVE_UINT8, memory_space, file_space);
  } catch (const H5::Exception& e) {
    Fail(d.path, kRgb,
         "cannot read frames [" + std::to_string(first) + ", " + std::to_string(first + count) + ") (" +
             e.getCDetailMsg() + ")");
  }
}

std::string Summarize(const FlightReader& flight) {
  const FlightTracks& t = flight.tracks();
  std::ostringstream s;
  s << flight.path().string() << ": " << flight.size() << " frames " << flight.width() << "x" << flight.height()
    << ", actions (";
  for (size_t i = 0; i < t.action_names.size(); ++i) s << (i ? ", " : "") << t.action_names[i];
  s << "), " << (t.has_groundtruth() ? "with" : "no") << " ground truth, "
    << (t.timestamps.back() - t.timestamps.front()) << " s";
  return s.str();
}

// =============================================================================================
// FlightWriter

struct FlightWriter::Impl {
  fs::path path;
  fs::path temporary;
  Options options;
  H5::H5File file;
  H5::DataSet rgb;
  size_t frames = 0;
  std::vector<double> timestamps;
  std::vector<float> actions, odometry, groundtruth;
  bool open = false;

  void Discard() {
    if (!open) return;
    open = false;
    try {
      rgb.close();
      file.close();
    } catch (const H5::Exception&) {}
    std::error_code ec;
    fs::remove(temporary, ec);
  }
};

FlightWriter::FlightWriter(const fs::path& path, Options options) : impl_(std::make_unique<Impl>()) {
  SilenceHdf5();
  Impl& d = *impl_;
  if (options.height <= 0 || options.width <= 0) {
    throw std::invalid_argument(path.string() + ": flight writer needs a positive image size");
  }
  if (options.action_names.empty()) {
    throw std::invalid_argument(path.string() + ": flight writer needs at least one action column");
  }
  if (!options.groundtruth_columns.empty() && options.groundtruth_columns.size() < 4) {
    throw std::invalid_argument(path.string() + ": ground truth needs at least x, y, z, yaw");
  }
  d.path = path;
  d.temporary = TemporaryPathFor(path);
  d.options = std::move(options);
  errno = 0;
  try {
    // HDF5 1.10's file format: superblock v3 and v2 object headers, both checksummed, so that
    // damaged metadata is refused on open rather than tripping the library later.
    H5::FileAccPropList access;
    H5Pset_libver_bounds(access.getId(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    H5::FileCreatPropList create;  // the root group's too: no times, so the same flight is the same bytes
    H5Pset_obj_track_times(create.getId(), false);
    d.file = H5::H5File(d.temporary.string(), H5F_ACC_TRUNC, create, access);
    d.open = true;
    H5::Group root = d.file.openGroup("/");
    WriteStringAttr(root, "format", kFlightFormatName);
    {
      const int version = kFlightFormatVersion;
      H5::Attribute a = root.createAttribute("version", H5::PredType::STD_I32LE, H5::DataSpace(H5S_SCALAR));
      a.write(H5::PredType::NATIVE_INT, &version);
    }
    H5::Group camera = CreateGroup(d.file, "/camera");
    const hsize_t h = hsize_t(d.options.height), w = hsize_t(d.options.width);
    const hsize_t dims[4] = {0, h, w, 3};
    const hsize_t max_dims[4] = {H5S_UNLIMITED, h, w, 3};
    const hsize_t chunk[4] = {1, h, w, 3};
    H5::DSetCreatPropList props = UntimedDatasetProps();
    props.setChunk(4, chunk);
    if (d.options.compression_level > 0) props.setDeflate(d.options.compression_level);
    props.setFletcher32();  // after deflate: the checksum covers the stored bytes
    d.rgb = camera.createDataSet("rgb", H5::PredType::STD_U8LE, H5::DataSpace(4, dims, max_dims), props);
    WriteStringAttr(d.rgb, "channels", "RGB");
  } catch (const H5::Exception& e) {
    const std::string why = WriteFailure(e);
    d.Discard();
    throw std::runtime_error(path.string() + ": cannot create flight file: " + why);
  }
}

FlightWriter::~FlightWriter() { impl_->Discard(); }

size_t FlightWriter::size() const { return impl_->frames; }

void FlightWriter::Append(const uint8_t* rgb, double timestamp, const float* action, const float* odometry,
                          const float* groundtruth) {
  Impl& d = *impl_;
  if (!d.open) throw std::logic_error(d.path.string() + ": Append after Finish");
  if (!d.options.groundtruth_columns.empty() && groundtruth == nullptr) {
    throw std::invalid_argument(d.path.string() + ": this flight has ground truth; pass it");
  }
  SilenceHdf5();
  const hsize_t h = hsize_t(d.options.height), w = hsize_t(d.options.width);
  errno = 0;
  try {
    const hsize_t new_dims[4] = {d.frames + 1, h, w, 3};
    d.rgb.extend(new_dims);
    H5::DataSpace file_space = d.rgb.getSpace();
    const hsize_t start[4] = {d.frames, 0, 0, 0};
    const hsize_t extent[4] = {1, h, w, 3};
    file_space.selectHyperslab(H5S_SELECT_SET, extent, start);
    d.rgb.write(rgb, H5::PredType::NATIVE_UINT8, H5::DataSpace(4, extent), file_space);
  } catch (const H5::Exception& e) {
    throw std::runtime_error(d.path.string() + ": cannot write frame " + std::to_string(d.frames) + ": " +
                             WriteFailure(e));
  }
  d.timestamps.push_back(timestamp);
  d.actions.insert(d.actions.end(), action, action + d.options.action_names.size());
  d.odometry.insert(d.odometry.end(), odometry, odometry + 4);
  if (groundtruth != nullptr && !d.options.groundtruth_columns.empty()) {
    d.groundtruth.insert(d.groundtruth.end(), groundtruth, groundtruth + d.options.groundtruth_columns.size());
  }
  ++d.frames;
}

void FlightWriter::Finish() {
  Impl& d = *impl_;
  if (!d.open) throw std::logic_error(d.path.string() + ": Finish called twice");
  if (d.frames == 0) {
    d.Discard();
    throw std::runtime_error(d.path.string() + ": refusing to write a flight with zero frames");
  }
  SilenceHdf5();
  errno = 0;
  try {
    const hsize_t n = d.frames;
    H5::Group camera = d.file.openGroup("/camera");
    H5::DataSet ts =
        camera.createDataSet("timestamp", H5::PredType::IEEE_F64LE, H5::DataSpace(1, &n), ChecksummedProps(1, &n));
    ts.write(d.timestamps.data(), H5::PredType::NATIVE_DOUBLE);
    WriteStringAttr(ts, "units", "s");
    H5::Group root = d.file.openGroup("/");
    WriteFloatMatrix(root, "action", d.actions, n, d.options.action_names.size(), d.options.action_names, "names");
    H5::Group odometry = CreateGroup(d.file, "/odometry");
    WriteFloatMatrix(odometry, "pose", d.odometry, n, 4, OdometryColumns(), "columns");
    if (!d.options.groundtruth_columns.empty()) {
      H5::Group gt = CreateGroup(d.file, "/groundtruth");
      WriteFloatMatrix(gt, "pose", d.groundtruth, n, d.options.groundtruth_columns.size(),
                       d.options.groundtruth_columns, "columns");
    }
    d.rgb.close();
    d.file.close();
  } catch (const H5::Exception& e) {
    const std::string why = WriteFailure(e);
    d.Discard();
    throw std::runtime_error(d.path.string() + ": cannot write flight: " + why);
  }
  d.open = false;
  CommitFile(d.temporary, d.path);
}

}  // namespace lslam
