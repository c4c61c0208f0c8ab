#include "latentslam/io/model_metadata.h"

#include "latentslam/util/errors.h"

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
      Bad(field, "has the wrong type (" + v.dump() + ")");
    }
  }
  int Int(const Json& parent, const std::string& key) const {
    if (!At(parent, key, key).is_number_integer()) Bad(key, "expected an integer, got " + parent.at(key).dump());
    return parent.at(key).get<int>();
  }
  double Number(const Json& parent, const std::string& key, const std::string& prefix) const {
    if (!At(parent, key, prefix + key).is_number()) Bad(prefix + key, "expected a number, got " + parent.at(key).dump());
    return parent.at(key).get<double>();
  }

 private:
  std::string file_;
};

}  // namespace

Json ToJson(const ModelMetadata& m) {
  const ImageNormalisation& n = m.normalisation;
  return Json{{"format", m.format},
              {"version", m.version},
              {"image_size", m.image_size},
              {"latent_size", m.latent_size},
              {"action_size", m.action_size},
              {"recurrent_size", m.recurrent_size},
              {"action_names", m.action_names},
              {"normalisation",
               {{"scale", n.scale}, {"mean", n.mean}, {"std", n.std}, {"resize", n.resize},
                {"channels", n.channels}, {"layout", n.layout}}},
              {"config", m.config},
              {"flights", m.flights},
              {"step", m.step}};
}

ModelMetadata ModelMetadata::FromJson(const Json& j, const std::string& file) {
  const Reader r(file);
  if (!j.is_object()) r.Bad("(top level)", "expected an object");
  ModelMetadata m;
  m.format = r.Get<std::string>(j, "format");
  if (m.format != kModelFormatName) r.Bad("format", "is not \"" + std::string(kModelFormatName) + "\"");
  m.version = r.Int(j, "version");
  m.image_size = r.Int(j, "image_size");
  m.latent_size = r.Int(j, "latent_size");
  m.action_size = r.Int(j, "action_size");
  m.recurrent_size = r.Int(j, "recurrent_size");
  m.action_names = r.Get<std::vector<std::string>>(j, "action_names");
  const Json& n = r.At(j, "normalisation", "normalisation");
  const std::string in = "normalisation.";
  m.normalisation.scale = r.Number(n, "scale", in);
  m.normalisation.mean = r.Number(n, "mean", in);
  m.normalisation.std = r.Number(n, "std", in);
  m.normalisation.resize = r.Get<std::string>(n, "resize", in);
  m.normalisation.channels = r.Get<std::string>(n, "channels", in);
  m.normalisation.layout = r.Get<std::string>(n, "layout", in);
  m.config = r.At(j, "config", "config");
  m.flights = r.Get<std::vector<std::string>>(j, "flights");
  m.step = r.Get<int64_t>(j, "step");
  return m;
}

ModelMetadata ParseModelMetadata(const std::string& text, const std::string& file) {
  const Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw DataError(file + ": metadata.json: not valid JSON");
  return ModelMetadata::FromJson(j, file);
}

}  // namespace lslam
