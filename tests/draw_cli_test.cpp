// End-to-end tests of `lost3dsg draw` and the shell's `.draw` on the bundled example (the hammer
// moves from the workbench to the side table while the robot looks away): the map and the graph
// at the head, at a past revision and with the changes, the cameras, rendering through `dot`
// (a stand-in on PATH, and the real one where installed), and bad input that exits 1 or 2 naming
// the value and leaves the database as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "engine/draw/scene_drawing.h"
#include "engine/image/png.h"
#include "tests/support/end_to_end.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using testing::run_lost3dsg;
using testing::TempDir;

const std::string kExample = std::string(LOST3DSG_SOURCE_DIR) + "/examples/paper_scene.jsonl";

class DrawCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto ingest =
        run_lost3dsg("ingest -q " + testing::quoted(db_) + " " + testing::quoted(kExample));
    ASSERT_EQ(ingest.status, 0) << ingest.err;
  }

  //! `lost3dsg draw DB ARGS`; a failure of the test unless it exits 0.
  void draw(const std::string& args) {
    const auto result = run_lost3dsg("draw " + testing::quoted(db_) + " " + args);
    EXPECT_EQ(result.status, 0) << args << ": " << result.err;
  }

  std::string path(const std::string& name) { return (dir_ / name).string(); }

  static int count_colour(const image::PngImage& png, const std::array<std::uint8_t, 3>& colour) {
    int count = 0;
    for (std::size_t i = 0; i + 2 < png.samples8.size(); i += 3)
      count += png.samples8[i] == colour[0] && png.samples8[i + 1] == colour[1] &&
               png.samples8[i + 2] == colour[2];
    return count;
  }

  TempDir dir_;
  std::string db_ = (dir_ / "scene.db").string();
};

TEST_F(DrawCli, TheMapAndTheGraphOfTheExampleHoldEveryNode) {
  draw("--map " + testing::quoted(path("map.png")) + " --graph " +
       testing::quoted(path("graph.dot")));
  const image::PngImage png = image::read_png(path("map.png"));
  EXPECT_EQ(png.channels, 3);
  EXPECT_GT(png.cols, 500);
  const auto exported = run_lost3dsg("export " + testing::quoted(db_) + " --format conceptgraphs");
  ASSERT_EQ(exported.status, 0) << exported.err;
  const std::string dot = testing::read_file(path("graph.dot"));
  for (const json& node : json::parse(exported.out)) {
    EXPECT_THAT(dot, HasSubstr("  n" + std::to_string(node["id"].get<int>()) + " [label=\"" +
                               node["object_tag"].get<std::string>()));
  }
  EXPECT_THAT(dot, HasSubstr("[label=\"lab\\nroom #"));
}

TEST_F(DrawCli, APastRevisionAndTheChangesDrawWhatTheyShow) {
  // Revision 6 is frame 5, which saw the hammer on the side table; 5 is frame 4, before it.
  draw("--at-revision 5 --map " + testing::quoted(path("before.png")));
  draw("--map " + testing::quoted(path("after.png")));
  draw("--changes 5 7 --map " + testing::quoted(path("changes.png")) + " --graph " +
       testing::quoted(path("changes.dot")));
  EXPECT_NE(testing::read_file(path("before.png")), testing::read_file(path("after.png")));
  const image::PngImage changes = image::read_png(path("changes.png"));
  EXPECT_GT(count_colour(changes, map_colours::kMoved), 20) << "the hammer's arrow";
  EXPECT_EQ(count_colour(image::read_png(path("after.png")), map_colours::kMoved), 0);
  EXPECT_THAT(testing::read_file(path("changes.dot")), HasSubstr("moved from"));
}

TEST_F(DrawCli, TheCameraPathAndViewConesAreTheFramesCameras) {
  draw("--map " + testing::quoted(path("plain.png")));
  draw("--map " + testing::quoted(path("cameras.png")) + " --camera-path --view-cones");
  const image::PngImage plain = image::read_png(path("plain.png"));
  const image::PngImage cameras = image::read_png(path("cameras.png"));
  EXPECT_EQ(count_colour(plain, map_colours::kCameraPath), 0);
  EXPECT_GT(count_colour(cameras, map_colours::kCameraPath), 0);
  EXPECT_GT(count_colour(cameras, map_colours::kViewCone), 0);
}

TEST_F(DrawCli, TheSameDatabaseDrawsTheSameBytes) {
  for (const char* name : {"a", "b"}) {
    draw("--changes 2 7 --camera-path --view-cones --map " +
         testing::quoted(path(name + std::string(".png"))) + " --graph " +
         testing::quoted(path(name + std::string(".dot"))));
  }
  EXPECT_EQ(testing::read_file(path("a.png")), testing::read_file(path("b.png")));
  EXPECT_EQ(testing::read_file(path("a.dot")), testing::read_file(path("b.dot")));
}

TEST_F(DrawCli, ARenderedGraphGoesThroughDotOnPath) {
  // A stand-in for Graphviz's dot: it copies its input to the output and keeps its arguments.
  const std::filesystem::path bin = dir_ / "bin";
  std::filesystem::create_directory(bin);
  testing::write_file(bin / "dot",
                      "#!/bin/sh\nprintf '%s\\n' \"$@\" > \"$3.args\"\ncp \"$4\" \"$3\"\n");
  std::filesystem::permissions(bin / "dot", std::filesystem::perms::owner_all);
  const std::string path_with_dot = "PATH=" + testing::quoted(bin.string()) + ":\"$PATH\" ";
  const auto rendered =
      testing::run_command(path_with_dot + testing::quoted(testing::lost3dsg_binary()) + " draw " +
                           testing::quoted(db_) + " --graph " + testing::quoted(path("graph.svg")));
  ASSERT_EQ(rendered.status, 0) << rendered.err;
  draw("--graph " + testing::quoted(path("graph.dot")));
  EXPECT_EQ(testing::read_file(path("graph.svg")), testing::read_file(path("graph.dot")));
  EXPECT_EQ(testing::read_lines(path("graph.svg.args"))[0], "-Tsvg");
  // A dot that fails is an error naming it.
  testing::write_file(bin / "dot", "#!/bin/sh\nexit 3\n");
  const auto failed = testing::run_command(
      path_with_dot + testing::quoted(testing::lost3dsg_binary()) + " draw " +
      testing::quoted(db_) + " --graph " + testing::quoted(path("failed.pdf")));
  EXPECT_EQ(failed.status, 1);
  EXPECT_THAT(failed.err,
              HasSubstr("failed.pdf: " + (bin / "dot").string() + " -Tpdf failed (exit status 3)"));
}

TEST_F(DrawCli, WithoutDotARenderedGraphIsAnErrorNamingIt) {
  const std::filesystem::path empty = dir_ / "empty";
  std::filesystem::create_directory(empty);
  const auto result =
      testing::run_command("PATH=" + testing::quoted(empty.string()) + " " +
                           testing::quoted(testing::lost3dsg_binary()) + " draw " +
                           testing::quoted(db_) + " --graph " + testing::quoted(path("g.svg")));
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("g.svg: a graph as .svg needs Graphviz's dot, which is not on "
                                    "PATH"));
  EXPECT_FALSE(std::filesystem::exists(path("g.svg")));
}

TEST_F(DrawCli, TheRealDotRendersTheGraphWhereItIsInstalled) {
  if (testing::run_command("command -v dot").status != 0) GTEST_SKIP() << "dot is not installed";
  draw("--changes 2 7 --graph " + testing::quoted(path("graph.svg")));
  EXPECT_THAT(testing::read_file(path("graph.svg")), HasSubstr("<svg"));
}

TEST_F(DrawCli, TheShellDrawsAtItsRevision) {
  testing::write_file(dir_ / "lines",
                      ".at 5\n.draw " + path("shell.png") + "\n.draw " + path("shell.dot") + "\n");
  const auto shell = run_lost3dsg("shell " + testing::quoted(db_) + " <" +
                                  testing::quoted((dir_ / "lines").string()));
  ASSERT_EQ(shell.status, 0) << shell.err;
  EXPECT_THAT(shell.out, HasSubstr("drew revision 5 to " + path("shell.png")));
  draw("--at-revision 5 --map " + testing::quoted(path("cli.png")) + " --graph " +
       testing::quoted(path("cli.dot")));
  EXPECT_EQ(testing::read_file(path("shell.png")), testing::read_file(path("cli.png")));
  EXPECT_EQ(testing::read_file(path("shell.dot")), testing::read_file(path("cli.dot")));
  testing::write_file(dir_ / "bad", ".draw " + path("shell.jpg") + "\n");
  const auto bad = run_lost3dsg("shell " + testing::quoted(db_) + " <" +
                                testing::quoted((dir_ / "bad").string()));
  EXPECT_EQ(bad.status, 1);
  EXPECT_THAT(bad.err, HasSubstr("shell.jpg: a picture is a map (.png) or a graph"));
}

TEST_F(DrawCli, BadInputExitsOneOrTwoNamingTheValueAndLeavesTheDatabase) {
  const std::string before = testing::read_file(db_);
  struct Case {
    std::string args;
    int status;
    std::string message;
  };
  const std::string png = testing::quoted(path("m.png"));
  const Case cases[] = {
      {"--at-revision 99 --map " + png, 1, "revision 99 does not exist (revisions 0..7)"},
      {"--changes 5 3 --map " + png, 1, "--changes 5 3: revision 5 comes after revision 3"},
      {"--changes 1 42 --graph " + testing::quoted(path("g.dot")), 1, "revision 42 does not exist"},
      {"--map " + testing::quoted(path("no folder/m.png")), 1, "no folder/m.png: cannot write"},
      {"--map " + testing::quoted(path("m.jpg")), 1,
       "m.jpg: a map is written as .png, not as .jpg"},
      {"--graph " + testing::quoted(path("g.txt")), 1, "g.txt: a graph is written as .dot"},
      {"", 2, "nothing to draw"},
      {"--graph " + testing::quoted(path("g.dot")) + " --camera-path", 2,
       "--camera-path is drawn on the map"},
      {"--changes 1 2 --at-revision 2 --map " + png, 2, "excludes"},
      {"--changes 1 --map " + png, 2, "--changes"},
  };
  for (const Case& c : cases) {
    const auto result = run_lost3dsg("draw " + testing::quoted(db_) + " " + c.args);
    EXPECT_EQ(result.status, c.status) << c.args << ": " << result.err;
    EXPECT_THAT(result.err, HasSubstr(c.message)) << c.args;
  }
  EXPECT_FALSE(std::filesystem::exists(path("m.png"))) << "no picture of a refused request";
  EXPECT_EQ(testing::read_file(db_), before);
  const auto missing = run_lost3dsg("draw " + testing::quoted(path("none.db")) + " --map " + png);
  EXPECT_EQ(missing.status, 1);
  EXPECT_THAT(missing.err, HasSubstr("none.db: no such database"));
  EXPECT_FALSE(std::filesystem::exists(path("none.db")));
}

// #17: lost3dsg loads no OpenCV, so its maps and eval's charts are drawn by lost3dsg-images,
// which must sit beside it; without it, maps are refused in words and graphs still work.
TEST_F(DrawCli, WithoutLostImagesBesideItAMapIsRefusedInWordsAndAGraphIsDrawn) {
  const std::filesystem::path alone = dir_ / "bin" / "lost3dsg";
  std::filesystem::create_directories(alone.parent_path());
  std::filesystem::copy_file(testing::lost3dsg_binary(), alone);
  const std::string draw = testing::quoted(alone.string()) + " draw " + testing::quoted(db_);
  const auto map = testing::run_command(draw + " --map " + testing::quoted(path("m.png")));
  EXPECT_EQ(map.status, 1);
  EXPECT_THAT(map.err, HasSubstr("lost3dsg-images, which draws maps and charts, is not beside " +
                                 alone.string()));
  EXPECT_FALSE(std::filesystem::exists(path("m.png")));
  const auto graph = testing::run_command(draw + " --graph " + testing::quoted(path("g.dot")));
  EXPECT_EQ(graph.status, 0) << graph.err;
  EXPECT_TRUE(std::filesystem::exists(path("g.dot")));
}

TEST_F(DrawCli, LostImagesDrawsAChartFromItsJsonAndNamesWhatIsWrong) {
  const std::string images = testing::quoted(
      (std::filesystem::path(testing::lost3dsg_binary()).parent_path() / "lost3dsg-images")
          .string());
  json chart = {{"title", "miss rate"},
                {"x_label", "rate"},
                {"y_label", "F1"},
                {"y_min", 0},
                {"y_max", 1},
                {"series",
                 {{{"name", "default"},
                   {"points", {{0, 0.9}, {0.5, 0.7}}},
                   {"dashed", false},
                   {"colour", -1}}}}};
  testing::write_file(path("chart.json"), chart.dump());
  const auto drawn = testing::run_command(images + " chart " + testing::quoted(path("chart.json")) +
                                          " " + testing::quoted(path("chart.png")));
  EXPECT_EQ(drawn.status, 0) << drawn.err;
  const image::PngImage png = image::read_png(path("chart.png"));
  EXPECT_EQ(png.cols, 900);
  EXPECT_EQ(png.rows, 560);
  chart.erase("series");
  testing::write_file(path("chart.json"), chart.dump());
  const auto refused =
      testing::run_command(images + " chart " + testing::quoted(path("chart.json")) + " " +
                           testing::quoted(path("x.png")));
  EXPECT_EQ(refused.status, 1);
  EXPECT_THAT(refused.err, HasSubstr("lost3dsg-images: error:"));
  EXPECT_THAT(refused.err, HasSubstr("series"));
  EXPECT_FALSE(std::filesystem::exists(path("x.png")));
  EXPECT_EQ(testing::run_command(images + " map").status, 2) << "usage";
}

}  // namespace
}  // namespace lost3dsg
