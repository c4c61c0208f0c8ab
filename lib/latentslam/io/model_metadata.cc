#include "latentslam/io/model_metadata.h"

#include <cmath>
#include <limits>

#include "latentslam/util/errors.h"
#include "latentslam/util/json_integer.h"
#include "latentslam/util/utf8.h"

namespace lslam {
namespace {
using Json = nlohmann::json;

class Reader {
 public:
  explicit Reader(const std::string& file) : file_(file) {}

  [[noreturn]] void Bad(const std::string& field, const std::string& problem) const {
    throw DataError(file_ + ": metadata.json: " + field + ": " + problem);
  }
  const Json& At(const Json& parent, const std::string& key, const std::string& field) const {
    if (!parent.is_object() || !parent.contains(key)) Bad(field, "missing");
    return parent.at(key);
  }
  template <class T>
  T Get(const Json& parent, const std::string& key, const std::string& prefix = "") const {
    const std::string field = prefix + key;
    const Json& v = At(parent, key, field);
    try {
      return v.get<T>();
    } catch (const Json::exception&) {
      Bad(field, "has the wrong type (" + Printable(v.dump(), 60) + ")");
    }
  }
  // An integer in [min, max].
  long long Int(const Json& parent, const std::string& key, long long min, long long max) const {
    const Json& v = At(parent, key, key);
    try {
      return JsonInteger(v, min, max);
    } catch (const std::runtime_error& e) {
      Bad(key, e.what());
    }
  }
  // A finite number.
  double Number(const Json& parent, const std::string& key, const std::string& prefix) const {
    const Json& v = At(parent, key, prefix + key);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      Bad(prefix + key, "expected a finite number, got " + Printable(v.dump(), 60));
    return v.get<double>();
  }
  // A string that must be exactly `wanted` (a contract this build follows).
  void Expect(const Json& parent, const std::string& key, const std::string& prefix, const std::string& wanted) const {
    const auto got = Get<std::string>(parent, key, prefix);
    if (got != wanted) Bad(prefix + key, "\"" + Printable(got) + "\" is not supported (expected \"" + wanted + "\")");
  }

 private:
  std::string file_;
};

}  // namespace

Json ToJson(const ModelMetadata& m) {
  const ImageNormalisation& n = m.normalisation;
  Json j{{"format", m.format},
         {"version", m.version},
         {"image_size", m.image_size},
         {"latent_size", m.latent_size},
         {"action_size", m.action_size},
         {"recurrent_size", m.recurrent_size},
         {"action_names", m.action_names},
         {"normalisation",
          {{"scale", n.scale},
           {"mean", n.mean},
           {"std", n.std},
           {"resize", n.resize},
           {"channels", n.channels},
           {"layout", n.layout}}},
         {"config", m.config},
         {"flights", m.flights},
         {"step", m.step},
         {"weights_checksum", m.weights_checksum}};
  if (m.calibration) {
    j["calibration"] = {{"latent_threshold", m.calibration->latent_threshold},
                        {"latent_max_uncertainty", m.calibration->latent_max_uncertainty},
                        {"evidence", m.calibration->evidence}};
  }
  return j;
}

ModelMetadata ModelMetadata::FromJson(const Json& j, const std::string& file) {
  const Reader r(file);
  if (!j.is_object()) r.Bad("(top level)", "expected an object");
  ModelMetadata m;
  m.format = r.Get<std::string>(j, "format");
  if (m.format != kModelFormatName) r.Bad("format", "is not \"" + std::string(kModelFormatName) + "\"");
  m.version = int(r.Int(j, "version", kModelFormatVersion, kModelFormatVersion));
  // The sizes bound what the filter allocates before its dry run (see kMaxModelSide).
  m.image_size = int(r.Int(j, "image_size", 8, kMaxModelSide));
  m.latent_size = int(r.Int(j, "latent_size", 1, kMaxModelWidth));
  m.action_size = int(r.Int(j, "action_size", 1, kMaxModelActions));
  m.recurrent_size = int(r.Int(j, "recurrent_size", 1, kMaxModelWidth));
  m.action_names = r.Get<std::vector<std::string>>(j, "action_names");
  if (int(m.action_names.size()) != m.action_size) {
    r.Bad("action_names",
          "has " + std::to_string(m.action_names.size()) + " names for action_size " + std::to_string(m.action_size));
  }
  for (const auto& name : m.action_names) {
    if (name.empty() || !IsValidUtf8(name)) r.Bad("action_names", "holds an empty or non-UTF-8 name");
  }
  const Json& n = r.At(j, "normalisation", "normalisation");
  const std::string in = "normalisation.";
  m.normalisation.scale = r.Number(n, "scale", in);
  m.normalisation.mean = r.Number(n, "mean", in);
  m.normalisation.std = r.Number(n, "std", in);
  if (!(m.normalisation.std > 0)) r.Bad("normalisation.std", "must be above 0");
  r.Expect(n, "resize", in, m.normalisation.resize);
  r.Expect(n, "channels", in, m.normalisation.channels);
  r.Expect(n, "layout", in, m.normalisation.layout);
  m.config = r.At(j, "config", "config");
  m.flights = r.Get<std::vector<std::string>>(j, "flights");
  m.step = r.Int(j, "step", 0, std::numeric_limits<int64_t>::max());
  if (!j.contains("weights_checksum")) {
    r.Bad("weights_checksum",
          "missing (a model exported before checksums: lslam-train export --checkpoint OLD.pt "
          "--out NEW.pt stamps one)");
  }
  m.weights_checksum = r.Get<std::string>(j, "weights_checksum");
  if (j.contains("calibration")) {
    const Json& c = j["calibration"];
    const std::string calibration_at = "calibration.";
    ModelCalibration cal;
    cal.latent_threshold = r.Number(c, "latent_threshold", calibration_at);
    if (!(cal.latent_threshold >= 0 && cal.latent_threshold <= 2)) {
      r.Bad(calibration_at + "latent_threshold", "must be in [0, 2] (a cosine distance)");
    }
    cal.latent_max_uncertainty = r.Number(c, "latent_max_uncertainty", calibration_at);
    if (!(cal.latent_max_uncertainty > 0 && cal.latent_max_uncertainty <= 1e6)) {
      r.Bad(calibration_at + "latent_max_uncertainty", "must be in (0, 1e6]");
    }
    cal.evidence = r.At(c, "evidence", calibration_at + "evidence");
    m.calibration = cal;
  }
  return m;
}

std::string CanonicalMetadataText(const Json& metadata) {
  Json covered = metadata;
  if (covered.is_object()) covered.erase("weights_checksum");
  return covered.dump(-1, ' ', /*ensure_ascii=*/false, Json::error_handler_t::replace);
}

ModelMetadata ParseModelMetadata(const std::string& text, const std::string& file) {
  const Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw DataError(file + ": metadata.json: not valid JSON");
  return ModelMetadata::FromJson(j, file);
}

}  // namespace lslam
