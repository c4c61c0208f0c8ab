// map.html's page (io/map_viewer.h) read back as a browser would read its data: the JSON in
// #lslam-data, which must parse and say what the map holds. The page in a real browser:
// tests/browser/map_viewer_test.py.
#include "latentslam/io/map_viewer.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace lslam {
namespace {

using Json = nlohmann::json;

// The JSON between the data element's tags, as the page's script reads it.
Json PageData(const std::string& page) {
  const std::string open = "<script id=\"lslam-data\" type=\"application/json\">";
  const size_t from = page.find(open);
  EXPECT_NE(from, std::string::npos);
  const size_t begin = from + open.size(), end = page.find("</script>", begin);
  EXPECT_NE(end, std::string::npos);
  return Json::parse(page.substr(begin, end - begin));
}

std::string Base64Decode(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  uint32_t v = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=') break;
    v = v << 6 | uint32_t(alphabet.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += char((v >> bits) & 0xff);
    }
  }
  return out;
}

TEST(MapViewerTest, ThePagesDataIsTheMap) {
  MapViewerData d;
  d.title = "a </script> in a title";  // must not end the data element
  d.experiences = {{0, 0}, {1.23456, -2}, {2, 0.5}};
  d.experience_view_cell = {0, 1, 0};
  d.links = {{0, 1}, {1, 2}, {2, 0}};
  d.link_is_closure = {false, false, true};
  d.tracks.push_back({"ground truth", "#2e7d32", true, {{0, 0}, {1, 1}}, {1}});
  d.platform = {{0, 0}, {1, 1}};
  d.frame_experience = {0, 2};
  d.frame_view_cell = {0, 0};
  d.closure_frames = {1};
  cv::Mat rgb(48, 64, CV_8UC3, cv::Scalar(200, 40, 10));  // red in RGB order
  d.thumbnails[0] = ViewerThumbnail(rgb, 32);
  const Json j = PageData(MapViewerPage(d));
  EXPECT_EQ(j["title"], d.title);
  EXPECT_EQ(j["experiences"], Json({0.0, 0.0, 1.235, -2.0, 2.0, 0.5})) << "millimetres";
  EXPECT_EQ(j["links"], Json({0, 1, 1, 2, 2, 0}));
  EXPECT_EQ(j["link_is_closure"], Json({0, 0, 1}));
  EXPECT_EQ(j["tracks"][0]["breaks"], Json({1}));
  EXPECT_EQ(j["closure_frames"], Json({1}));
  ASSERT_EQ(j["thumbnails"].size(), 1u);
  const std::string jpeg = Base64Decode(j["thumbnails"]["0"].get<std::string>());
  const cv::Mat back = cv::imdecode(std::vector<uint8_t>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(back.cols, 32);
  ASSERT_EQ(back.rows, 24);
  const cv::Vec3b bgr = back.at<cv::Vec3b>(12, 16);  // JPEG is lossy: a few levels off
  EXPECT_NEAR(bgr[2], 200, 8);
  EXPECT_NEAR(bgr[1], 40, 8);
  EXPECT_NEAR(bgr[0], 10, 8);
}

TEST(MapViewerTest, AFrameThatIsNotRgbHasNoThumbnail) {
  EXPECT_TRUE(ViewerThumbnail(cv::Mat()).empty());
  EXPECT_TRUE(ViewerThumbnail(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0))).empty());
}

}  // namespace
}  // namespace lslam
