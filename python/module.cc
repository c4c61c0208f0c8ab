// The `latentslam` Python module (pybind11): flights in and out as numpy arrays, the runtime
// frame by frame (latentslam.Slam over apps/mapper.h, lslam-run's set-up), the descriptor alone
// (latentslam.Encoder) and the library's errors as Python exceptions with the same one-line
// messages. Images are read in place from numpy's buffer and the GIL is released while C++
// works. Usage: docs/python.md.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "latentslam/infer/posterior_filter.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/flight.h"
#include "latentslam/io/map_file.h"
#include "latentslam/util/errors.h"
#include "mapper.h"

namespace py = pybind11;

namespace lslam::python {
namespace {

using U8Array = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;
using F32Array = py::array_t<float, py::array::c_style | py::array::forcecast>;
using F64Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Throws ConfigError unless `a` has `ndim` dimensions and the given sizes (-1: any).
void CheckShape(const py::array& a, const std::string& name, const std::vector<py::ssize_t>& shape) {
  bool ok = a.ndim() == py::ssize_t(shape.size());
  for (size_t k = 0; ok && k < shape.size(); ++k) ok = shape[k] < 0 || a.shape(py::ssize_t(k)) == shape[k];
  if (ok) return;
  std::string want = "(", got = "(";
  for (size_t k = 0; k < shape.size(); ++k)
    want += (k ? ", " : "") + (shape[k] < 0 ? std::string("n") : std::to_string(shape[k]));
  for (py::ssize_t k = 0; k < a.ndim(); ++k) got += (k ? ", " : "") + std::to_string(a.shape(k));
  throw ConfigError(name + ": shape " + got + "), expected " + want + ")");
}

// An H x W x 3 uint8 RGB image as a cv::Mat over numpy's buffer (no copy when the array is
// already C-contiguous uint8).
cv::Mat ImageView(const U8Array& image, const std::string& name) {
  CheckShape(image, name, {-1, -1, 3});
  if (image.shape(0) == 0 || image.shape(1) == 0) throw ConfigError(name + ": an empty image");
  return cv::Mat(int(image.shape(0)), int(image.shape(1)), CV_8UC3, const_cast<uint8_t*>(image.data()));
}

template <class Vector>
std::optional<Vector> OptionalVector(const py::object& o, const std::string& name, py::ssize_t size) {
  if (o.is_none()) return std::nullopt;
  const F32Array a = F32Array::ensure(o);
  if (!a) throw ConfigError(name + ": not an array of numbers");
  CheckShape(a, name, {size});
  Vector v(size);
  for (py::ssize_t k = 0; k < size; ++k) v[k] = a.data()[k];
  return v;
}

py::array_t<float> Matrix(const RowMatrixXf& m) {
  py::array_t<float> a({py::ssize_t(m.rows()), py::ssize_t(m.cols())});
  std::copy(m.data(), m.data() + m.size(), a.mutable_data());
  return a;
}

py::dict ReadFlight(const std::string& path) {
  std::optional<FlightReader> reader;
  {
    py::gil_scoped_release release;
    reader.emplace(path);
  }
  const FlightTracks& t = reader->tracks();
  const auto n = py::ssize_t(reader->size());
  U8Array images({n, py::ssize_t(reader->height()), py::ssize_t(reader->width()), py::ssize_t(3)});
  uint8_t* pixels = images.mutable_data();
  {
    py::gil_scoped_release release;
    reader->ReadFrames(0, reader->size(), pixels);
  }
  py::dict d;
  d["images"] = images;
  d["timestamps"] = py::array_t<double>(n, t.timestamps.data());
  d["odometry"] = Matrix(t.odometry);
  d["actions"] = Matrix(t.actions);
  d["action_names"] = t.action_names;
  d["has_commands"] = HasCommands(t);
  d["groundtruth"] = t.has_groundtruth() ? py::object(Matrix(t.groundtruth)) : py::none();
  d["groundtruth_columns"] = t.groundtruth_columns;
  return d;
}

void WriteFlight(const std::string& path, const U8Array& images, const F64Array& timestamps, const F32Array& odometry,
                 const py::object& actions, std::vector<std::string> action_names, const py::object& groundtruth,
                 std::vector<std::string> groundtruth_columns, int compression) {
  CheckShape(images, "images", {-1, -1, -1, 3});
  const py::ssize_t n = images.shape(0);
  CheckShape(timestamps, "timestamps", {n});
  CheckShape(odometry, "odometry", {n, 4});
  F32Array a;
  if (actions.is_none()) {  // a recording without commands: one column of zeros
    if (!action_names.empty()) throw ConfigError("action_names: given without actions");
    action_names = {kNoCommandsAction};
    a = F32Array(std::vector<py::ssize_t>{n, 1});
    std::fill(a.mutable_data(), a.mutable_data() + n, 0.0f);
  } else {
    a = F32Array::ensure(actions);
    if (!a) throw ConfigError("actions: not an array of numbers");
    if (action_names.empty()) action_names = DefaultActionNames();
    CheckShape(a, "actions", {n, py::ssize_t(action_names.size())});
  }
  F32Array g;
  if (!groundtruth.is_none()) {
    g = F32Array::ensure(groundtruth);
    if (!g) throw ConfigError("groundtruth: not an array of numbers");
    if (groundtruth_columns.empty()) groundtruth_columns = {"x", "y", "z", "yaw"};
    CheckShape(g, "groundtruth", {n, py::ssize_t(groundtruth_columns.size())});
  } else if (!groundtruth_columns.empty()) {
    throw ConfigError("groundtruth_columns: given without groundtruth");
  }
  FlightWriter::Options o;
  o.height = int(images.shape(1));
  o.width = int(images.shape(2));
  o.action_names = action_names;
  o.groundtruth_columns = groundtruth_columns;
  o.compression_level = compression;
  py::gil_scoped_release release;
  FlightWriter w(path, o);
  const size_t frame = size_t(o.height) * size_t(o.width) * 3, na = action_names.size(),
               ng = groundtruth_columns.size();
  for (py::ssize_t i = 0; i < n; ++i) {
    w.Append(images.data() + size_t(i) * frame, timestamps.data()[i], a.data() + size_t(i) * na,
             odometry.data() + size_t(i) * 4, ng > 0 ? g.data() + size_t(i) * ng : nullptr);
  }
  w.Finish();
}

py::dict StepResult(const FrameResult& r, int64_t frame) {
  py::dict d;
  d["frame"] = frame;
  d["view_cell"] = r.view.cell;
  d["new_view_cell"] = r.view.created;
  d["experience"] = r.experience.experience;
  d["new_experience"] = r.experience.created;
  d["loop_closure"] = r.experience.loop_closure;
  d["pose"] = py::make_tuple(r.map_pose.x, r.map_pose.y, r.map_pose.yaw);
  d["ms"] = r.ms_total;
  return d;
}

// The map as arrays: experiences' poses and view cells, links, view-cell descriptors.
py::dict MapDict(const SlamRuntime& rt) {
  const ExperienceMap& m = rt.experience_map();
  const auto ne = py::ssize_t(m.experiences().size()), nl = py::ssize_t(m.links().size());
  py::array_t<double> poses({ne, py::ssize_t(3)});
  py::array_t<int> view_cells(ne);
  for (py::ssize_t i = 0; i < ne; ++i) {
    const Experience& e = m.experiences()[size_t(i)];
    poses.mutable_at(i, 0) = e.pose.x, poses.mutable_at(i, 1) = e.pose.y, poses.mutable_at(i, 2) = e.pose.yaw;
    view_cells.mutable_at(i) = e.view_cell;
  }
  py::array_t<int> links({nl, py::ssize_t(2)});
  py::array_t<bool> closure(nl);
  for (py::ssize_t i = 0; i < nl; ++i) {
    const ExperienceLink& l = m.links()[size_t(i)];
    links.mutable_at(i, 0) = l.from, links.mutable_at(i, 1) = l.to;
    closure.mutable_at(i) = l.loop_closure;
  }
  const ViewCells& cells = rt.view_cells();
  py::array_t<float> descriptors({py::ssize_t(cells.size()), py::ssize_t(cells.descriptor_size())});
  for (int c = 0; c < cells.size(); ++c) {
    std::copy(cells.descriptor(c), cells.descriptor(c) + cells.descriptor_size(), descriptors.mutable_data(c, 0));
  }
  py::dict d;
  d["experience_poses"] = poses;
  d["experience_view_cells"] = view_cells;
  d["links"] = links;
  d["link_is_closure"] = closure;
  d["view_cell_descriptors"] = descriptors;
  return d;
}

class PySlam {
 public:
  PySlam(const std::string& model, const std::string& config, std::vector<std::string> sets,
         const std::string& view_cells, const std::vector<std::string>& action_names, const std::string& load_map,
         const std::string& out, int64_t frames, int threads) {
    if (!view_cells.empty()) sets.push_back("view_cells.kind=" + view_cells);
    if (threads < 1) throw ConfigError("threads: must be at least 1");
    py::gil_scoped_release release;
    infer::SetTorchThreads(threads);
    mapper_ = std::make_unique<app::Mapper>(
        app::MapperOptions{config, sets, model, action_names, "the frames given to step()", frames, load_map});
    if (!out.empty()) mapper_->StartOutputs(out);
  }

  py::dict Step(const U8Array& image, const py::object& odometry, const py::object& action, const py::object& timestamp,
                const py::object& velocity, const py::object& groundtruth) {
    if (finished_) throw ConfigError("step(): the session has finished (its outputs are written)");
    Frame f;
    f.index = frames_;
    f.rgb = ImageView(image, "image");  // a header over numpy's pixels, not a copy
    f.timestamp = timestamp.is_none() ? double(frames_) / 10.0 : timestamp.cast<double>();
    f.odometry = OptionalVector<Eigen::Vector4f>(odometry, "odometry", 4);
    f.velocity = OptionalVector<Eigen::Vector3f>(velocity, "velocity", 3);
    if (!action.is_none()) {
      const F32Array a = F32Array::ensure(action);
      if (!a || a.ndim() != 1) throw ConfigError("action: not a 1-d array of numbers");
      f.action.assign(a.data(), a.data() + a.shape(0));
      const infer::PosteriorFilter* posterior = mapper_->posterior();
      if (posterior && int(f.action.size()) != posterior->info().action_size) {
        throw ConfigError("action: " + std::to_string(f.action.size()) + " values, the model takes " +
                          std::to_string(posterior->info().action_size));
      }
    }
    if (!groundtruth.is_none()) {
      const F32Array g = F32Array::ensure(groundtruth);
      if (!g || g.ndim() != 1 || g.shape(0) < 4)
        throw ConfigError("groundtruth: not a 1-d array of at least x, y, z, yaw");
      f.groundtruth = Eigen::Map<const Eigen::VectorXf>(g.data(), g.shape(0));
    }
    FrameResult r;
    {
      py::gil_scoped_release release;
      r = mapper_->Map(f);
    }
    return StepResult(r, frames_++);
  }

  py::dict Map() const { return MapDict(mapper_->runtime()); }
  void SaveMap(const std::string& path) const {
    py::gil_scoped_release release;
    WriteMapFile(path, mapper_->runtime().Snapshot(), mapper_->resolved());
  }
  py::object Finish() {
    if (!mapper_->has_outputs()) throw ConfigError("finish(): the session has no out folder (Slam(out=...))");
    if (finished_) throw ConfigError("finish(): the outputs are written already");
    nlohmann::json s;
    {
      py::gil_scoped_release release;
      s = mapper_->Finish({{"source", "Python latentslam.Slam"}, {"interrupted", false}});
    }
    finished_ = true;
    return Json(s);
  }
  int64_t frames() const { return frames_; }
  py::object config() const { return Json(mapper_->resolved()); }
  std::string model() const { return mapper_->model(); }

 private:
  // A JSON document as Python objects.
  static py::object Json(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

  std::unique_ptr<app::Mapper> mapper_;
  int64_t frames_ = 0;
  bool finished_ = false;
};

class PyEncoder {
 public:
  PyEncoder(const std::string& model, int threads) {
    if (threads < 1) throw ConfigError("threads: must be at least 1");
    py::gil_scoped_release release;
    infer::SetTorchThreads(threads);
    filter_ = std::make_unique<infer::PosteriorFilter>(model.empty() ? infer::DefaultModelPath() : model);
  }

  // Latent means and stds of a frame sequence [T, H, W, 3] from the initial state; `actions`
  // [T, A] are the commands at each frame (the posterior sees the previous one), or none.
  py::tuple Encode(const U8Array& images, const py::object& actions) {
    CheckShape(images, "images", {-1, -1, -1, 3});
    const py::ssize_t n = images.shape(0), h = images.shape(1), w = images.shape(2);
    const int a_size = filter_->info().action_size;
    F32Array a;
    if (!actions.is_none()) {
      a = F32Array::ensure(actions);
      if (!a) throw ConfigError("actions: not an array of numbers");
      CheckShape(a, "actions", {n, py::ssize_t(a_size)});
    }
    const int size = filter_->size();
    py::array_t<float> means({n, py::ssize_t(size)}), stds({n, py::ssize_t(size)});
    float* mp = means.mutable_data();
    float* sp = stds.mutable_data();
    {
      py::gil_scoped_release release;
      filter_->Reset();
      for (py::ssize_t i = 0; i < n; ++i) {
        FrameView v{images.data() + size_t(i * h * w * 3), int(w), int(h), nullptr, 0};
        if (a && i > 0) v.prev_action = a.data() + size_t(i - 1) * size_t(a_size), v.action_size = a_size;
        const float* mean = filter_->Encode(v);
        std::copy(mean, mean + size, mp + size_t(i) * size_t(size));
        std::copy(filter_->uncertainty(), filter_->uncertainty() + size, sp + size_t(i) * size_t(size));
      }
    }
    return py::make_tuple(means, stds);
  }

  std::string backend() const { return filter_->info().backend; }
  std::string model() const { return filter_->info().path; }
  int latent_size() const { return filter_->size(); }
  std::vector<std::string> action_names() const { return filter_->info().action_names; }

 private:
  std::unique_ptr<infer::PosteriorFilter> filter_;
};

}  // namespace
}  // namespace lslam::python

PYBIND11_MODULE(latentslam, m) {
  using namespace lslam::python;
  m.doc() = "latentslam: bio-inspired SLAM with learned place descriptors (docs/python.md)";
  static py::exception<lslam::ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  static py::exception<lslam::DataError> data_error(m, "DataError", PyExc_ValueError);
  // One line, as the apps print them (libtorch's messages carry backtraces).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const lslam::ConfigError& e) {
      config_error(lslam::FirstLine(e.what()).c_str());
    } catch (const lslam::DataError& e) {
      data_error(lslam::FirstLine(e.what()).c_str());
    }
  });
  m.def(
      "set_log_level",
      [](const std::string& level) {
        const auto l = spdlog::level::from_str(level);
        if (l == spdlog::level::off && level != "off") {
          throw lslam::ConfigError("level: " + level + ", expected trace, debug, info, warn, error or off");
        }
        spdlog::set_level(l);
      },
      py::arg("level"), "What the library logs to stderr: trace, debug, info (the default), warn, error, off.");
  m.def("read_flight", &ReadFlight, py::arg("path"),
        "A flight file's frames and tracks: images [N, H, W, 3] uint8 RGB, timestamps [N], odometry [N, 4] "
        "(x, y, z, yaw), actions [N, A] with action_names, groundtruth [N, G] or None with groundtruth_columns.");
  m.def("write_flight", &WriteFlight, py::arg("path"), py::arg("images"), py::arg("timestamps"), py::arg("odometry"),
        py::arg("actions") = py::none(), py::arg("action_names") = std::vector<std::string>{},
        py::arg("groundtruth") = py::none(), py::arg("groundtruth_columns") = std::vector<std::string>{},
        py::arg("compression") = 4,
        "Writes a flight file (format v1) atomically. Without actions the flight has no commands (one "
        "'none' column of zeros); action_names default to yaw, pitch, roll, thrust and groundtruth_columns "
        "to x, y, z, yaw.");
  py::class_<PySlam>(m, "Slam", "The onboard runtime, one frame per step(), as lslam-run runs it.")
      .def(py::init<const std::string&, const std::string&, std::vector<std::string>, const std::string&,
                    const std::vector<std::string>&, const std::string&, const std::string&, int64_t, int>(),
           py::arg("model") = "", py::arg("config") = "", py::arg("set") = std::vector<std::string>{},
           py::arg("view_cells") = "", py::arg("action_names") = std::vector<std::string>{}, py::arg("load_map") = "",
           py::arg("out") = "", py::arg("frames") = 0, py::arg("threads") = 1)
      .def("step", &PySlam::Step, py::arg("image"), py::arg("odometry") = py::none(), py::arg("action") = py::none(),
           py::arg("timestamp") = py::none(), py::arg("velocity") = py::none(), py::arg("groundtruth") = py::none(),
           "Maps one H x W x 3 uint8 RGB frame; returns its view cell, experience, closure flag and map pose.")
      .def("map", &PySlam::Map, "The map as arrays (experiences, links, view-cell descriptors).")
      .def("save_map", &PySlam::SaveMap, py::arg("path"), "Writes map.json (what load_map= continues from).")
      .def("finish", &PySlam::Finish, "Writes lslam-run's outputs into out= and returns summary.json as a dict.")
      .def_property_readonly("frames", &PySlam::frames)
      .def_property_readonly("model", &PySlam::model)
      .def_property_readonly("config", &PySlam::config);
  py::class_<PyEncoder>(m, "Encoder", "The exported posterior alone: frames to latent means (the place descriptors).")
      .def(py::init<const std::string&, int>(), py::arg("model") = "", py::arg("threads") = 1)
      .def("encode", &PyEncoder::Encode, py::arg("images"), py::arg("actions") = py::none(),
           "(means, stds) [T, latent] of a frame sequence [T, H, W, 3] from the initial state.")
      .def_property_readonly("model", &PyEncoder::model)
      .def_property_readonly("backend", &PyEncoder::backend)
      .def_property_readonly("latent_size", &PyEncoder::latent_size)
      .def_property_readonly("action_names", &PyEncoder::action_names);
}
