// Unit tests of the map loader core: map_server semantics and every bad-file case.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "trolley_map_server/map_loader.h"

namespace fs = std::filesystem;

namespace
{

const char* const kGoodYaml = "image: m.pgm\nresolution: 0.1\norigin: [1.5, -2.0, 0.25]\nnegate: 0\n"
                              "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

class MapLoaderTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    std::string templ = (fs::temp_directory_path() / "trolley_map_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(templ.data()), nullptr);
    dir_ = templ;
  }
  void TearDown() override
  {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string write(const std::string& name, const std::string& content) const
  {
    const std::string path = (dir_ / name).string();
    std::ofstream out(path, std::ios::binary);
    out << content;
    return path;
  }

  /// Binary 8-bit PGM, rows given from the top.
  std::string writePgm(const std::string& name, int w, int h, const std::vector<int>& px) const
  {
    std::string s = "P5\n# test image\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
    for (int v : px)
      s.push_back(static_cast<char>(static_cast<unsigned char>(v)));
    return write(name, s);
  }

  /// A 1-row image of the given gray values with the YAML's extra lines appended.
  trolley::Grid loadRow(const std::vector<int>& px, const std::string& extra_yaml)
  {
    writePgm("m.pgm", static_cast<int>(px.size()), 1, px);
    return trolley::loadMap(write("m.yaml", std::string(kGoodYaml) + extra_yaml));
  }

  /// Expects loadMap(yaml) to throw a MapLoadError for `field` that names the YAML file.
  void expectError(const std::string& yaml_text, const std::string& field, const std::string& must_mention = "")
  {
    const std::string path = write("bad.yaml", yaml_text);
    try
    {
      trolley::loadMap(path);
      ADD_FAILURE() << "no error for:\n" << yaml_text;
    }
    catch (const trolley::MapLoadError& e)
    {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_EQ(e.file(), path);
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("'" + field + "'"), std::string::npos) << what;
      if (!must_mention.empty())
      {
        EXPECT_NE(what.find(must_mention), std::string::npos) << what;
      }
    }
  }

  fs::path dir_;
};

// ------------------------------------------------------------------------------------------
// Semantics
// ------------------------------------------------------------------------------------------
TEST_F(MapLoaderTest, MetadataAndOrigin)
{
  writePgm("m.pgm", 3, 2, { 254, 254, 254, 254, 254, 254 });
  const trolley::Grid g = trolley::loadMap(write("m.yaml", kGoodYaml));
  EXPECT_EQ(g.width, 3);
  EXPECT_EQ(g.height, 2);
  EXPECT_DOUBLE_EQ(g.resolution, 0.1);
  EXPECT_DOUBLE_EQ(g.origin_x, 1.5);
  EXPECT_DOUBLE_EQ(g.origin_y, -2.0);
  EXPECT_DOUBLE_EQ(g.origin_yaw, 0.25);
  ASSERT_EQ(g.data.size(), 6u);
  for (int8_t v : g.data)
    EXPECT_EQ(v, 0);
}

TEST_F(MapLoaderTest, FirstImageRowIsTopOfMap)
{
  // 2 x 3 image: top row black, middle gray-unknown, bottom row white.
  writePgm("m.pgm", 2, 3, { 0, 0, 205, 205, 254, 254 });
  const trolley::Grid g = trolley::loadMap(write("m.yaml", kGoodYaml));
  EXPECT_EQ(g.at(0, 0), 0);  // grid row 0 = bottom = last image row
  EXPECT_EQ(g.at(1, 0), 0);
  EXPECT_EQ(g.at(0, 1), -1);
  EXPECT_EQ(g.at(0, 2), 100);  // top grid row = first image row
  EXPECT_EQ(g.at(1, 2), 100);
  // and the columns are not mirrored
  writePgm("m.pgm", 2, 1, { 0, 254 });
  const trolley::Grid h = trolley::loadMap(write("m.yaml", kGoodYaml));
  EXPECT_EQ(h.at(0, 0), 100);
  EXPECT_EQ(h.at(1, 0), 0);
}

TEST_F(MapLoaderTest, TrinaryThresholds)
{
  // p = (255 - g) / 255: 0 -> 1.0, 89 -> 0.651, 90 -> 0.647, 205 -> 0.19608, 206 -> 0.192, 255 -> 0
  const trolley::Grid g = loadRow({ 0, 89, 90, 205, 206, 255 }, "mode: trinary\n");
  const std::vector<int8_t> expected{ 100, 100, -1, -1, 0, 0 };
  EXPECT_EQ(g.data, expected);
}

TEST_F(MapLoaderTest, DefaultModeIsTrinary)
{
  const trolley::Grid g = loadRow({ 0, 150, 254 }, "");
  const std::vector<int8_t> expected{ 100, -1, 0 };
  EXPECT_EQ(g.data, expected);
}

TEST_F(MapLoaderTest, ThresholdsAreHonoured)
{
  writePgm("m.pgm", 3, 1, { 0, 150, 254 });
  // p(150) = 0.412: occupied above 0.4, free below 0.45
  const std::string base = "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n";
  trolley::Grid g = trolley::loadMap(write("m.yaml", base + "occupied_thresh: 0.4\nfree_thresh: 0.1\n"));
  EXPECT_EQ(g.data[1], 100);
  g = trolley::loadMap(write("m.yaml", base + "occupied_thresh: 0.9\nfree_thresh: 0.45\n"));
  EXPECT_EQ(g.data[1], 0);
}

TEST_F(MapLoaderTest, NegateSwapsBlackAndWhite)
{
  const trolley::Grid g = loadRow({ 0, 205, 255 }, "");
  const std::vector<int8_t> plain{ 100, -1, 0 };
  EXPECT_EQ(g.data, plain);
  writePgm("m.pgm", 3, 1, { 0, 205, 255 });
  std::string yaml = kGoodYaml;
  yaml.replace(yaml.find("negate: 0"), 9, "negate: 1");
  const trolley::Grid n = trolley::loadMap(write("m.yaml", yaml));
  // negated: 0 -> 255 (free), 205 -> 50 (p 0.804: occupied), 255 -> 0 (occupied)
  const std::vector<int8_t> negated{ 0, 100, 100 };
  EXPECT_EQ(n.data, negated);
  yaml.replace(yaml.find("negate: 1"), 9, "negate: true");
  EXPECT_EQ(trolley::loadMap(write("m.yaml", yaml)).data, negated);
}

TEST_F(MapLoaderTest, ScaleModeInterpolatesBetweenThresholds)
{
  // p(100) = 0.6078: ratio (0.6078 - 0.196) / 0.454 = 0.9071 -> 1 + 88 = 89
  // p(150) = 0.4118: ratio 0.4752 -> 1 + 46 = 47
  const trolley::Grid g = loadRow({ 0, 100, 150, 205, 254 }, "mode: scale\n");
  const std::vector<int8_t> expected{ 100, 89, 47, 1, 0 };
  EXPECT_EQ(g.data, expected);
}

TEST_F(MapLoaderTest, RawModeKeepsGrayValues)
{
  const trolley::Grid g = loadRow({ 0, 42, 100, 127, 205, 255 }, "mode: raw\n");
  // int8 cells: values above 127 wrap as in map_server (205 -> -51, 255 -> -1)
  const std::vector<int8_t> expected{ 0, 42, 100, 127, -51, -1 };
  EXPECT_EQ(g.data, expected);
  std::string yaml = std::string(kGoodYaml) + "mode: raw\n";
  yaml.replace(yaml.find("negate: 0"), 9, "negate: 1");
  writePgm("m.pgm", 2, 1, { 0, 255 });
  const std::vector<int8_t> negated{ -1, 0 };
  EXPECT_EQ(trolley::loadMap(write("m.yaml", yaml)).data, negated);
}

TEST_F(MapLoaderTest, AsciiPgmWithCommentsEqualsBinary)
{
  write("m.pgm", "P2\n# a comment\n3 # width\n2\n# maxval next\n255\n0 205 254\n254\n100 0\n");
  const trolley::Grid a = trolley::loadMap(write("m.yaml", kGoodYaml));
  writePgm("m.pgm", 3, 2, { 0, 205, 254, 254, 100, 0 });
  const trolley::Grid b = trolley::loadMap(write("m.yaml", kGoodYaml));
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.width, 3);
}

TEST_F(MapLoaderTest, PpmIsAveragedToGray)
{
  // (255, 0, 0) -> 85 (p 0.667, occupied), (255, 255, 0) -> 170 (p 0.333, unknown), white free
  std::string s = "P6\n3 1\n255\n";
  for (int v : { 255, 0, 0, 255, 255, 0, 255, 255, 255 })
    s.push_back(static_cast<char>(v));
  std::string yaml = kGoodYaml;
  yaml.replace(yaml.find("m.pgm"), 5, "m.ppm");
  write("m.ppm", s);
  const std::vector<int8_t> expected{ 100, -1, 0 };
  EXPECT_EQ(trolley::loadMap(write("m.yaml", yaml)).data, expected);
  write("m.ppm", "P3\n3 1 255\n255 0 0  255 255 0  255 255 255\n");
  EXPECT_EQ(trolley::loadMap(write("m.yaml", yaml)).data, expected);
}

TEST_F(MapLoaderTest, SixteenBitAndOtherMaxvalAreScaled)
{
  std::string s = "P5\n3 1\n65535\n";
  for (int v : { 0x00, 0x00, 0xFF, 0xFF, 0x80, 0x00 })
    s.push_back(static_cast<char>(v));
  write("m.pgm", s);
  const std::vector<int8_t> expected{ 100, 0, -1 };
  EXPECT_EQ(trolley::loadMap(write("m.yaml", kGoodYaml)).data, expected);
  write("m.pgm", "P2\n3 1\n15\n0 15 8\n");
  EXPECT_EQ(trolley::loadMap(write("m.yaml", kGoodYaml)).data, expected);
}

TEST_F(MapLoaderTest, ImagePathRelativeToYamlOrAbsolute)
{
  fs::create_directories(dir_ / "sub" / "img");
  writePgm("sub/img/a.pgm", 1, 1, { 0 });
  std::string yaml = kGoodYaml;
  yaml.replace(yaml.find("m.pgm"), 5, "img/a.pgm");
  EXPECT_EQ(trolley::loadMap(write("sub/m.yaml", yaml)).data[0], 100);
  yaml = kGoodYaml;
  yaml.replace(yaml.find("m.pgm"), 5, (dir_ / "sub" / "img" / "a.pgm").string());
  EXPECT_EQ(trolley::loadMap(write("m.yaml", yaml)).data[0], 100);
  EXPECT_EQ(trolley::loadMapMetadata((dir_ / "sub" / "m.yaml").string()).image,
            (dir_ / "sub" / "img" / "a.pgm").string());
}

// ------------------------------------------------------------------------------------------
// Bad files: one MapLoadError naming the file and the field
// ------------------------------------------------------------------------------------------
TEST_F(MapLoaderTest, MissingYamlFile)
{
  const std::string path = (dir_ / "nope.yaml").string();
  try
  {
    trolley::loadMap(path);
    FAIL() << "expected an error";
  }
  catch (const trolley::MapLoadError& e)
  {
    EXPECT_EQ(e.field(), "yaml");
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

TEST_F(MapLoaderTest, MissingImageFile)
{
  std::string yaml = kGoodYaml;
  yaml.replace(yaml.find("m.pgm"), 5, "missing.pgm");
  expectError(yaml, "image", "missing.pgm");
}

TEST_F(MapLoaderTest, MalformedYaml)
{
  expectError("image: m.pgm\nresolution: [0.1\norigin: [0, 0, 0]\n", "yaml", "malformed YAML");
  expectError("{image: m.pgm, resolution: 0.1\n", "yaml");
  expectError("- just\n- a list\n", "yaml");
  expectError("", "yaml");
}

TEST_F(MapLoaderTest, UnknownMode)
{
  writePgm("m.pgm", 1, 1, { 0 });
  expectError(std::string(kGoodYaml) + "mode: fancy\n", "mode", "fancy");
  expectError(std::string(kGoodYaml) + "mode: [trinary]\n", "mode");
}

TEST_F(MapLoaderTest, NonPositiveResolution)
{
  writePgm("m.pgm", 1, 1, { 0 });
  for (const char* bad : { "0", "-0.05", ".nan", "abc", "[0.1]" })
  {
    std::string yaml = kGoodYaml;
    yaml.replace(yaml.find("0.1\n"), 3, bad);
    expectError(yaml, "resolution");
  }
}

TEST_F(MapLoaderTest, UnreadableImage)
{
  std::string yaml = kGoodYaml;
  write("m.pgm", "this is not an image");
  expectError(yaml, "image", "not a PGM/PPM");
  write("m.pgm", std::string("\x89PNG\r\n\x1a\n", 8));
  expectError(yaml, "image");
  write("m.pgm", "P5\n4 4\n255\n\x01\x02");  // truncated raster
  expectError(yaml, "image", "truncated");
  write("m.pgm", "P5\n4");  // truncated header
  expectError(yaml, "image");
  write("m.pgm", "P5\n0 4\n255\n");  // empty
  expectError(yaml, "image", "empty");
  write("m.pgm", "P2\n2 1\n255\n0 300\n");  // value above maxval
  expectError(yaml, "image", "exceeds");
  write("m.pgm", "P2\n2 1\n0\n0 0\n");  // maxval 0
  expectError(yaml, "image");
  write("m.pgm", "");
  expectError(yaml, "image");
  fs::remove(dir_ / "m.pgm");
  fs::create_directories(dir_ / "m.pgm");  // a directory in place of the file
  expectError(yaml, "image", "directory");
}

TEST_F(MapLoaderTest, MissingFields)
{
  writePgm("m.pgm", 1, 1, { 0 });
  const std::vector<std::pair<std::string, std::string>> lines{
    { "image", "image: m.pgm\n" },
    { "resolution", "resolution: 0.1\n" },
    { "origin", "origin: [1.5, -2.0, 0.25]\n" },
    { "occupied_thresh", "occupied_thresh: 0.65\n" },
    { "free_thresh", "free_thresh: 0.196\n" },
  };
  for (const auto& [field, line] : lines)
  {
    std::string yaml = kGoodYaml;
    yaml.erase(yaml.find(line), line.size());
    expectError(yaml, field, "missing");
  }
  // negate and mode are optional
  std::string yaml = kGoodYaml;
  yaml.erase(yaml.find("negate: 0\n"), 10);
  EXPECT_NO_THROW(trolley::loadMap(write("m.yaml", yaml)));
}

TEST_F(MapLoaderTest, BadFieldValues)
{
  writePgm("m.pgm", 1, 1, { 0 });
  auto with = [](const std::string& from, const std::string& to) {
    std::string yaml = kGoodYaml;
    yaml.replace(yaml.find(from), from.size(), to);
    return yaml;
  };
  expectError(with("[1.5, -2.0, 0.25]", "[1.5, -2.0]"), "origin");
  expectError(with("[1.5, -2.0, 0.25]", "[1.5, x, 0]"), "origin");
  expectError(with("[1.5, -2.0, 0.25]", "1.5"), "origin");
  expectError(with("occupied_thresh: 0.65", "occupied_thresh: 1.5"), "occupied_thresh");
  expectError(with("free_thresh: 0.196", "free_thresh: -0.1"), "free_thresh");
  expectError(with("free_thresh: 0.196", "free_thresh: 0.7"), "free_thresh");
  expectError(with("negate: 0", "negate: maybe"), "negate");
  expectError(with("negate: 0", "negate: 2"), "negate");
  expectError(with("image: m.pgm", "image: [a, b]"), "image");
}

// ------------------------------------------------------------------------------------------
// The workspace's maps
// ------------------------------------------------------------------------------------------
TEST(WorkspaceMaps, AllLoadWithExpectedSize)
{
  struct Expect
  {
    const char* name;
    double res, width_m, height_m;
  };
  for (const Expect& e :
       { Expect{ "tracking_area", 0.05, 10.0, 10.0 }, Expect{ "narrow_space", 0.05, 28.0, 4.4 },
         Expect{ "populated_hall", 0.10, 30.0, 20.0 }, Expect{ "airport_terminal", 0.10, 160.0, 64.0 } })
  {
    const trolley::Grid g = trolley::loadMap(std::string(TROLLEY_MAPS_DIR) + "/" + e.name + ".yaml");
    EXPECT_DOUBLE_EQ(g.resolution, e.res) << e.name;
    EXPECT_NEAR(g.width * g.resolution, e.width_m, 1e-9) << e.name;
    EXPECT_NEAR(g.height * g.resolution, e.height_m, 1e-9) << e.name;
    std::size_t occupied = 0;
    for (int8_t v : g.data)
    {
      ASSERT_TRUE(v == 0 || v == 100) << e.name << ": trinary maps hold only free and occupied cells";
      occupied += v == 100;
    }
    EXPECT_GT(occupied, 0u) << e.name;
    EXPECT_LT(occupied, g.data.size() / 2) << e.name;
    // closed boundary wall
    EXPECT_EQ(g.at(0, 0), 100) << e.name;
    EXPECT_EQ(g.at(g.width - 1, g.height - 1), 100) << e.name;
  }
  // recommended start poses (maps/README.md) are free
  const trolley::Grid t = trolley::loadMap(std::string(TROLLEY_MAPS_DIR) + "/tracking_area.yaml");
  int cx = 0, cy = 0;
  ASSERT_TRUE(t.worldToCell(0.0, 0.0, cx, cy));
  EXPECT_EQ(t.at(cx, cy), 0);
  ASSERT_TRUE(t.worldToCell(4.5, 4.2, cx, cy));
  EXPECT_EQ(t.at(cx, cy), 0);
  const trolley::Grid a = trolley::loadMap(std::string(TROLLEY_MAPS_DIR) + "/airport_terminal.yaml");
  EXPECT_GE(a.width * a.resolution, 150.0);
  EXPECT_GE(a.height * a.resolution, 60.0);
  ASSERT_TRUE(a.worldToCell(60.0, 3.5, cx, cy));
  EXPECT_EQ(a.at(cx, cy), 0);
  ASSERT_TRUE(a.worldToCell(110.0, 54.0, cx, cy));
  EXPECT_EQ(a.at(cx, cy), 0);
}

}  // namespace

namespace
{

// The committed maps are what maps/generate_maps.py writes, and its feasibility checks (route
// clearance >= 0.25 m, steer within the bearing limit for 5 and 8 trolleys) pass.
TEST(WorkspaceMaps, GeneratorChecksPassAndFilesAreUpToDate)
{
  const std::string cmd = std::string("/usr/bin/python3 ") + TROLLEY_MAPS_DIR + "/generate_maps.py --check > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "run maps/generate_maps.py --check to see the problem";
}

}  // namespace
