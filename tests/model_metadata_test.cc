#include "latentslam/io/model_metadata.h"

#include <gtest/gtest.h>

#include "latentslam/util/errors.h"

namespace lslam {
namespace {
using Json = nlohmann::json;

ModelMetadata Sample() {
  ModelMetadata m;
  m.image_size = 32;
  m.latent_size = 8;
  m.recurrent_size = 20;
  m.action_size = 4;
  m.action_names = {"yaw", "pitch", "roll", "thrust"};
  m.normalisation.mean = 0.4;
  m.normalisation.std = 0.3;
  m.config = {{"model", {{"image_size", 32}}}, {"train", {{"epochs", 3}}}};
  m.flights = {"a.h5", "b.h5"};
  m.step = 45;
  m.weights_checksum = "0123456789abcdef";
  return m;
}

TEST(ModelMetadataTest, RoundTrips) {
  const ModelMetadata m = Sample();
  const Json j = ToJson(m);
  const ModelMetadata back = ParseModelMetadata(j.dump(2), "model.pt");
  EXPECT_EQ(back.format, "lslam-posterior");
  EXPECT_EQ(back.version, 1);
  EXPECT_EQ(back.image_size, 32);
  EXPECT_EQ(back.latent_size, 8);
  EXPECT_EQ(back.recurrent_size, 20);
  EXPECT_EQ(back.action_size, 4);
  EXPECT_EQ(back.action_names, m.action_names);
  EXPECT_DOUBLE_EQ(back.normalisation.scale, 1.0 / 255.0);
  EXPECT_DOUBLE_EQ(back.normalisation.mean, 0.4);
  EXPECT_DOUBLE_EQ(back.normalisation.std, 0.3);
  EXPECT_EQ(back.normalisation.resize, "adaptive_avg_pool2d");
  EXPECT_EQ(back.config, m.config);
  EXPECT_EQ(back.flights, m.flights);
  EXPECT_EQ(back.step, 45);
  EXPECT_EQ(back.weights_checksum, "0123456789abcdef");
  EXPECT_EQ(ToJson(back), j);
}

// The keys and shapes docs/model-format.md lists.
TEST(ModelMetadataTest, WritesTheDocumentedKeys) {
  const Json j = ToJson(Sample());
  const Json expected = Json::parse(R"({
    "action_names": ["yaw", "pitch", "roll", "thrust"], "action_size": 4,
    "config": {"model": {"image_size": 32}, "train": {"epochs": 3}}, "flights": ["a.h5", "b.h5"],
    "format": "lslam-posterior", "image_size": 32, "latent_size": 8,
    "normalisation": {"channels": "RGB", "layout": "NCHW", "mean": 0.4, "resize": "adaptive_avg_pool2d",
                      "scale": 0.00392156862745098, "std": 0.3},
    "recurrent_size": 20, "step": 45, "version": 1, "weights_checksum": "0123456789abcdef"})");
  EXPECT_EQ(j, expected) << j.dump(2);
}

std::string ErrorOf(const Json& j) {
  try {
    ModelMetadata::FromJson(j, "dir/model.pt");
  } catch (const DataError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ModelMetadataTest, AMissingOrWrongFieldIsNamed) {
  Json j = ToJson(Sample());
  j.erase("latent_size");
  EXPECT_EQ(ErrorOf(j), "dir/model.pt: metadata.json: latent_size: missing");
  j = ToJson(Sample());
  j["normalisation"].erase("std");
  EXPECT_EQ(ErrorOf(j), "dir/model.pt: metadata.json: normalisation.std: missing");
  j = ToJson(Sample());
  j["image_size"] = "64";
  EXPECT_EQ(ErrorOf(j).rfind("dir/model.pt: metadata.json: image_size: expected an integer", 0), 0u) << ErrorOf(j);
  j = ToJson(Sample());
  j["format"] = "something-else";
  EXPECT_EQ(ErrorOf(j), "dir/model.pt: metadata.json: format: is not \"lslam-posterior\"");
  j = ToJson(Sample());
  j["action_names"] = 3;
  EXPECT_EQ(ErrorOf(j).rfind("dir/model.pt: metadata.json: action_names: has the wrong type", 0), 0u) << ErrorOf(j);
  EXPECT_THROW(ParseModelMetadata("{not json", "m.pt"), DataError);
  j = ToJson(Sample());
  j.erase("weights_checksum");
  EXPECT_EQ(ErrorOf(j).rfind("dir/model.pt: metadata.json: weights_checksum: missing (a model exported before", 0), 0u)
      << ErrorOf(j);
}

// The view cells' calibration (lslam-train calibrate) round-trips and is range-checked: a
// threshold is a cosine distance, a limit a positive std.
TEST(ModelMetadataTest, ACalibrationRoundTripsAndIsChecked) {
  ModelMetadata m = Sample();
  m.calibration = ModelCalibration{0.07, 0.15, {{"flights", {"t.h5"}}}};
  const ModelMetadata back = ModelMetadata::FromJson(ToJson(m), "model.pt");
  ASSERT_TRUE(back.calibration);
  EXPECT_DOUBLE_EQ(back.calibration->latent_threshold, 0.07);
  EXPECT_DOUBLE_EQ(back.calibration->latent_max_uncertainty, 0.15);
  EXPECT_EQ(back.calibration->evidence["flights"][0], "t.h5");
  EXPECT_FALSE(ModelMetadata::FromJson(ToJson(Sample()), "model.pt").calibration);
  Json j = ToJson(m);
  j["calibration"]["latent_threshold"] = 2.5;
  EXPECT_EQ(ErrorOf(j),
            "dir/model.pt: metadata.json: calibration.latent_threshold: must be in [0, 2] (a cosine distance)");
  j = ToJson(m);
  j["calibration"]["latent_max_uncertainty"] = 0;
  EXPECT_EQ(ErrorOf(j), "dir/model.pt: metadata.json: calibration.latent_max_uncertainty: must be in (0, 1e6]");
  j = ToJson(m);
  j["calibration"].erase("evidence");
  EXPECT_EQ(ErrorOf(j), "dir/model.pt: metadata.json: calibration.evidence: missing");
}

// Values that would make the filter allocate absurd sizes or read frames another way than the
// contract are refused before the model runs.
TEST(ModelMetadataTest, SizesVersionAndContractAreChecked) {
  const auto with = [](const char* key, const Json& value) {
    Json j = ToJson(Sample());
    j[key] = value;
    return ErrorOf(j);
  };
  for (const Json& v : {Json(0), Json(-64), Json(1e6), Json(65536)}) {
    EXPECT_EQ(with("image_size", v).rfind("dir/model.pt: metadata.json: image_size: ", 0), 0u) << v;
  }
  EXPECT_EQ(with("image_size", 65536), "dir/model.pt: metadata.json: image_size: 65536 is out of range [8, 1024]");
  // As parsed from text, where non-negative integers are unsigned.
  Json parsed = ToJson(Sample());
  parsed["image_size"] = Json::parse("0");
  ASSERT_TRUE(parsed["image_size"].is_number_unsigned());
  EXPECT_EQ(ErrorOf(parsed), "dir/model.pt: metadata.json: image_size: 0 is out of range [8, 1024]");
  EXPECT_EQ(with("action_size", 1000000000),
            "dir/model.pt: metadata.json: action_size: 1000000000 is out of range [1, 64]");
  EXPECT_EQ(with("action_size", 3), "dir/model.pt: metadata.json: action_names: has 4 names for action_size 3");
  EXPECT_EQ(with("version", 2), "dir/model.pt: metadata.json: version: 2 is out of range [1, 1]");
  EXPECT_EQ(with("version", "1"), "dir/model.pt: metadata.json: version: expected an integer, got \"1\"");
  EXPECT_EQ(with("action_names", Json::array({"yaw", "pitch", "", "thrust"})),
            "dir/model.pt: metadata.json: action_names: holds an empty or non-UTF-8 name");
  EXPECT_EQ(with("action_names", Json::array({"yaw", "pitch", "roll", std::string("thr\xffust")})),
            "dir/model.pt: metadata.json: action_names: holds an empty or non-UTF-8 name");
  EXPECT_EQ(with("step", -1), "dir/model.pt: metadata.json: step: -1 is out of range [0, 9223372036854775807]");
  // A float where an integer belongs, beyond any integer type (once undefined behaviour, found by fuzzing).
  EXPECT_EQ(with("step", 4.1e97), "dir/model.pt: metadata.json: step: expected an integer, got 4.1e+97");
  Json j = ToJson(Sample());
  j["normalisation"]["std"] = 0;
  EXPECT_EQ(ErrorOf(j), "dir/model.pt: metadata.json: normalisation.std: must be above 0");
  j = ToJson(Sample());
  j["normalisation"]["layout"] = "NHWC";
  EXPECT_EQ(ErrorOf(j),
            "dir/model.pt: metadata.json: normalisation.layout: \"NHWC\" is not supported (expected \"NCHW\")");
  EXPECT_EQ(ErrorOf(ToJson(Sample())), "(no error)");
}

}  // namespace
}  // namespace lslam
