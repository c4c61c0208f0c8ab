#include "latentslam/io/map_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <tuple>
#include <vector>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

MapSnapshot TwoCellMap() {
  MapSnapshot m;
  m.kind = ViewCellKind::kLatent;
  m.descriptor_size = 3;
  m.descriptors = {1, 0, 0, 0, 0.6f, 0.8f};
  m.view_cell_poses = {{1, 2, 3}, {4.5, 5, 6}};
  Experience a, b;
  a.view_cell = 0, a.pose = {0, 0, 0}, a.pose_cells = {1, 2, 3};
  b.view_cell = 1, b.pose = {1.5, -2, 0.25}, b.pose_cells = {4.5, 5, 6};
  m.experiences = {a, b};
  ExperienceLink l;
  l.from = 0, l.to = 1, l.distance_m = 2.5, l.heading_rad = -0.9, l.facing_rad = 0.25;
  ExperienceLink back = l;
  back.from = 1, back.to = 0, back.loop_closure = true;
  m.links = {l, back};
  return m;
}

TEST(MapFileTest, RoundTripsEverything) {
  const fs::path p = testing::TestDir("mapfile") / "map.json";
  WriteMapFile(p, TwoCellMap(), {{"view_cells", {{"latent_threshold", 0.05}}}});
  const MapSnapshot m = ReadMapFile(p.string());
  EXPECT_EQ(m.source, p.string());
  EXPECT_EQ(m.kind, ViewCellKind::kLatent);
  EXPECT_EQ(m.descriptors, TwoCellMap().descriptors);
  ASSERT_EQ(m.view_cells(), 2);
  EXPECT_DOUBLE_EQ(m.view_cell_poses[1].x, 4.5);
  ASSERT_EQ(m.experiences.size(), 2u);
  EXPECT_DOUBLE_EQ(m.experiences[1].pose.y, -2);
  EXPECT_EQ(m.experiences[1].view_cell, 1);
  ASSERT_EQ(m.links.size(), 2u);
  EXPECT_DOUBLE_EQ(m.links[0].heading_rad, -0.9);
  EXPECT_FALSE(m.links[0].loop_closure);
  EXPECT_TRUE(m.links[1].loop_closure);
  EXPECT_DOUBLE_EQ(ReadMapParameters(p.string())["view_cells"]["latent_threshold"].get<double>(), 0.05);
}

// A node made on a frame without a view (experience_map.new_experience_m) has view cell -1: it
// is written and read back as such; -2, or a cell past the last, is refused.
TEST(MapFileTest, ANodeWithoutAViewRoundTrips) {
  const fs::path dir = testing::TestDir("mapfile-node");
  for (const int cell : {-1, -2, 2}) {
    MapSnapshot m = TwoCellMap();
    Experience node = m.experiences[1];
    node.view_cell = cell;
    m.experiences.push_back(node);
    const fs::path p = dir / ("map" + std::to_string(cell) + ".json");
    WriteMapFile(p, m, nlohmann::json::object());
    if (cell == -1) {
      ASSERT_EQ(ReadMapFile(p.string()).experiences.at(2).view_cell, -1);
    } else {
      const std::string msg = testing::ErrorOf<DataError>([&] { ReadMapFile(p.string()); });
      EXPECT_NE(msg.find(p.string() + ": experiences[2]"), std::string::npos) << msg;
    }
  }
}

TEST(MapFileTest, BadMapsNameTheFileAndTheField) {
  const fs::path dir = testing::TestDir("mapfile-bad");
  const fs::path p = dir / "map.json";
  MapSnapshot m = TwoCellMap();
  m.links[0].to = 7;
  WriteMapFile(p, m, nlohmann::json::object());
  std::string msg = testing::ErrorOf<DataError>([&] { ReadMapFile(p.string()); });
  EXPECT_NE(msg.find(p.string() + ": links[0]: refers to no experience"), std::string::npos) << msg;
  std::ofstream(dir / "other.json") << R"({"format": "something-else"})";
  msg = testing::ErrorOf<DataError>([&] { ReadMapFile((dir / "other.json").string()); });
  EXPECT_NE(msg.find("other.json: format: expected \"lslam-map\""), std::string::npos) << msg;
  msg = testing::ErrorOf<DataError>([&] { ReadMapFile((dir / "absent.json").string()); });
  EXPECT_NE(msg.find("absent.json: cannot open map file"), std::string::npos) << msg;
  // Not an object at all: one line naming the file, not a library exception.
  std::ofstream(dir / "array.json") << "[]";
  EXPECT_EQ(testing::ErrorOf<DataError>([&] { ReadMapFile((dir / "array.json").string()); }),
            (dir / "array.json").string() + ": expected a JSON object (an lslam-run map.json), got array");
  // Two experiences with the same id (an edited file): links could point at either.
  WriteMapFile(p, TwoCellMap(), nlohmann::json::object());
  nlohmann::json j = nlohmann::json::parse(std::ifstream(p));
  j["experiences"][1]["id"] = 0;
  std::ofstream(dir / "duplicate.json") << j.dump();
  testing::ExpectOneLineWith(
      testing::ErrorOf<DataError>([&] { ReadMapFile((dir / "duplicate.json").string()); }),
      {(dir / "duplicate.json").string() + ": experiences[1]: id 0 at position 1", "a duplicate or a gap"});
  // A float where an integer belongs, beyond any integer type; a version of another type.
  j["experiences"][1]["id"] = 1;
  j["links"][0]["to"] = 4.1e97;
  std::ofstream(dir / "float.json") << j.dump();
  EXPECT_EQ(testing::ErrorOf<DataError>([&] { ReadMapFile((dir / "float.json").string()); }),
            (dir / "float.json").string() + ": links[0]: expected an integer, got 4.1e+97");
  // A map saved before links said whether they close a loop reads as all odometry; a value of
  // another type is an error naming the link.
  j["links"][0]["to"] = 1;
  j["links"][1].erase("loop_closure");
  std::ofstream(dir / "old.json") << j.dump();
  EXPECT_FALSE(ReadMapFile((dir / "old.json").string()).links[1].loop_closure);
  j["links"][1]["loop_closure"] = "yes";
  std::ofstream(dir / "closure.json") << j.dump();
  msg = testing::ErrorOf<DataError>([&] { ReadMapFile((dir / "closure.json").string()); });
  EXPECT_NE(msg.find((dir / "closure.json").string() + ": links[1]: "), std::string::npos) << msg;
  j["links"][1]["loop_closure"] = true;
  j["version"] = "1";
  std::ofstream(dir / "version.json") << j.dump();
  EXPECT_EQ(testing::ErrorOf<DataError>([&] { ReadMapFile((dir / "version.json").string()); }),
            (dir / "version.json").string() + ": version: unsupported (this build reads 1)");
}

// Values no run writes (issue 25): each is refused with the file, the field and the problem,
// with limits from the map itself (its pose-cell grid) or stated in map_file.h.
TEST(MapFileTest, AbsurdValuesAreRefusedNamingTheFileAndTheField) {
  const fs::path dir = testing::TestDir("mapfile-absurd");
  const fs::path p = dir / "map.json";
  WriteMapFile(p, TwoCellMap(), {{"pose_cells", {{"dim_xy", 21}, {"dim_th", 36}}}});
  const nlohmann::json good = nlohmann::json::parse(std::ifstream(p));
  ASSERT_NO_THROW(ReadMapFile(p.string()));
  using Json = nlohmann::json;
  const std::vector<std::tuple<std::string, Json::json_pointer, Json, std::string>> cases = {
      {"pose-cell", Json::json_pointer("/experiences/1/pose_cell"), Json{1e300, 1e300, 1e300},
       "experiences[1]: pose_cell: 1e+300 is outside the grid [0, 21)"},
      {"heading-cell", Json::json_pointer("/view_cells/cells/0/pose_cell/2"), 36.0,
       "view_cells.cells[0]: pose_cell: 36.0 is outside the grid [0, 36)"},
      {"negative-cell", Json::json_pointer("/view_cells/cells/1/pose_cell/0"), -0.5,
       "view_cells.cells[1]: pose_cell: -0.5 is outside the grid [0, 21)"},
      {"yaw", Json::json_pointer("/experiences/0/yaw"), 1e308, "experiences[0]: yaw (radians): 1e+308 is out of range"},
      {"x", Json::json_pointer("/experiences/1/x"), 1e308,
       "experiences[1]: x (m): 1e+308 is out of range [-1000000.0, 1000000.0]"},
      {"y-string", Json::json_pointer("/experiences/1/y"), "2", "experiences[1]: y (m): expected a number, got \"2\""},
      {"huge-descriptor", Json::json_pointer("/view_cells/cells/0/descriptor"), Json{1e30, 0, 0},
       "view_cells.cells[0]: descriptor: length 1e+30, not 1"},
      {"zero-descriptor", Json::json_pointer("/view_cells/cells/1/descriptor"), Json{0, 0, 0},
       "view_cells.cells[1]: descriptor: length 0, not 1"},
      {"far-link", Json::json_pointer("/links/0/distance_m"), 1e308,
       "links[0]: distance_m: 1e+308 is out of range [0.0, 2000000.0]"},
      {"negative-link", Json::json_pointer("/links/1/distance_m"), -5, "links[1]: distance_m: -5 is out of range"},
      {"heading", Json::json_pointer("/links/0/heading_rad"), 7.0,
       "links[0]: heading_rad (radians): 7.0 is out of range"},
      {"grid", Json::json_pointer("/parameters/pose_cells/dim_xy"), 5000,
       "parameters.pose_cells: 5000 is out of range [3, 256]"},
      // The map's own, smaller grid: the same place is outside it.
      {"small-grid", Json::json_pointer("/parameters/pose_cells/dim_xy"), 4,
       "view_cells.cells[1]: pose_cell: 4.5 is outside the grid [0, 4)"},
  };
  for (const auto& [name, where, value, expected] : cases) {
    Json j = good;
    j[where] = value;
    const fs::path bad = dir / (name + ".json");
    std::ofstream(bad) << j.dump();
    const std::string msg = testing::ErrorOf<DataError>([&] { ReadMapFile(bad.string()); });
    testing::ExpectOneLineWith(msg, {bad.string() + ": " + expected});
  }
  // A run on another grid would put the map's places elsewhere.
  const PoseCellGrid other{30, 36};
  testing::ExpectOneLineWith(
      testing::ErrorOf<DataError>([&] { ReadMapFile(p.string(), &other); }),
      {p.string() + ": parameters.pose_cells: the map's pose-cell grid is 21 x 21 x 36", "this run's 30 x 30 x 36"});
  const PoseCellGrid same{21, 36};
  EXPECT_NO_THROW(ReadMapFile(p.string(), &same));
  // Templates are intensities in [0, 1]; a latent descriptor's length may round a little.
  MapSnapshot t = TwoCellMap();
  t.kind = ViewCellKind::kTemplate;
  t.descriptors[0] = 1.5f;
  WriteMapFile(dir / "template.json", t, Json::object());
  testing::ExpectOneLineWith(
      testing::ErrorOf<DataError>([&] { ReadMapFile((dir / "template.json").string()); }),
      {"template.json: view_cells.cells[0]: descriptor[0]: 1.5 is not a template intensity in [0, 1]"});
  MapSnapshot rounded = TwoCellMap();
  rounded.descriptors[0] = 1.0002f;
  WriteMapFile(dir / "rounded.json", rounded, Json::object());
  EXPECT_NO_THROW(ReadMapFile((dir / "rounded.json").string()));
}

}  // namespace
}  // namespace lslam
