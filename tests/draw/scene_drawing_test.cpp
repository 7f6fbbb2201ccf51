// The pictures of engine/draw/scene_drawing.h on the two-room scene
// (tests/support/two_room_scene.h): every object at its place in its colour, rooms outlined,
// uncertain objects hollow, the changes between revisions as arrows, crosses and rings, the
// cameras, the DOT graph's nodes and edges, the same bytes every time, and the errors that name the
// value.
#include "engine/draw/scene_drawing.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>

#include "engine/image/png.h"
#include "engine/similarity/colour.h"
#include "tests/support/two_room_scene.h"

namespace lost3dsg {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using Rgb8 = std::array<std::uint8_t, 3>;
namespace colours = map_colours;

class DrawScene : public testing::TwoRoomScene {
 protected:
  MapImage map(std::int64_t revision, std::optional<std::int64_t> since = std::nullopt) {
    DrawOptions options;
    options.revision = revision;
    options.since = since;
    return draw_map(*store_, options);
  }

  static Rgb8 pixel_at(const MapImage& image, double x, double y) {
    const auto [col, row] = image.projection.pixel(x, y);
    return image.at(col, row);
  }

  static Rgb8 centre_pixel(const MapImage& image, const Node& node) {
    const Eigen::Vector3d c = node.box.center();
    return pixel_at(image, c.x(), c.y());
  }

  //! Whether a pixel of `colour` is within `radius` pixels of where (x, y) is drawn.
  static bool colour_near(const MapImage& image, double x, double y, const Rgb8& colour,
                          int radius = 1) {
    const auto [col, row] = image.projection.pixel(x, y);
    for (int r = std::max(0, row - radius); r <= std::min(image.rows - 1, row + radius); ++r)
      for (int c = std::max(0, col - radius); c <= std::min(image.cols - 1, col + radius); ++c)
        if (image.at(c, r) == colour) return true;
    return false;
  }

  //! Pixels of `colour` above the row of the world's y = 0, the scene's lowest edge (the drawing
  //! of the scene, not its legend below), or in the whole image.
  static int count_colour(const MapImage& image, const Rgb8& colour, bool scene_only = true) {
    int count = 0;
    const int rows = scene_only ? image.projection.pixel(0, 0)[1] + 10 : image.rows - 1;
    for (int r = 0; r <= rows; ++r)
      for (int c = 0; c < image.cols; ++c) count += image.at(c, r) == colour;
    return count;
  }

  std::string dot(std::int64_t revision, std::optional<std::int64_t> since = std::nullopt) {
    DrawOptions options;
    options.revision = revision;
    options.since = since;
    return scene_dot(*store_, options);
  }
};

const Rgb8 kRed = {255, 0, 0};

TEST_F(DrawScene, EveryObjectIsDrawnAtItsPlaceInTheColourItsPhraseNames) {
  ASSERT_EQ(to_bytes(*colour_name("green")), (Rgb8{0, 128, 0})) << "the premise: CSS green";
  const MapImage image = map(4);
  for (const Node* object : {&mug_, &box_, &lamp_})
    EXPECT_EQ(centre_pixel(image, *object), kRed) << object->label;
  EXPECT_EQ(centre_pixel(image, book_), (Rgb8{0, 128, 0})) << "the book turned green at rev 3";
  // Where the mug was at revision 2, on the table: at 4 the table's own fill shows there.
  EXPECT_EQ(pixel_at(map(2), 1.25, 1.25), kRed);
  EXPECT_EQ(pixel_at(image, 1.25, 1.25), colours::kSurfaceFill);
}

TEST_F(DrawScene, RoomsAreOutlinedAndFilledAndTheScaleFitsTheScene) {
  const MapImage image = map(4);
  EXPECT_EQ(pixel_at(image, 0, 2), colours::kRoomOutline) << "the kitchen's left wall";
  EXPECT_EQ(pixel_at(image, 9, 2), colours::kRoomOutline) << "the office's right wall";
  EXPECT_EQ(pixel_at(image, 4, 0.5), colours::kRoomFill) << "the kitchen's empty floor";
  // The ball at (20, 20) stretches the scene to 20.2 m a side: 1600 pixels at most.
  EXPECT_NEAR(image.projection.pixels_per_metre, 1600 / 20.2, 1e-9);
  EXPECT_EQ(image.rgb.size(), static_cast<std::size_t>(image.rows) * image.cols * 3);
  EXPECT_LE(image.cols, 1600 + 2 * 24 + 1);
}

TEST_F(DrawScene, AnUncertainObjectIsHollowAndDashedInItsOwnColour) {
  const MapImage certain = map(2), uncertain = map(3);
  EXPECT_EQ(centre_pixel(certain, ball_), kRed) << "persistent at revision 2: filled";
  EXPECT_EQ(centre_pixel(uncertain, ball_), colours::kBackground) << "hollow: the floor shows";
  const Box& b = ball_.box;
  int dashes = 0, gaps = 0;
  const auto [left, top] = uncertain.projection.pixel(b.min.x(), b.max.y());
  const auto [right, bottom] = uncertain.projection.pixel(b.max.x(), b.min.y());
  for (int col = left; col <= right; ++col)
    (uncertain.at(col, top) == colours::kUncertain ? dashes : gaps) += 1;
  EXPECT_GT(dashes, 0) << "its outline in the uncertain colour";
  EXPECT_GT(gaps, 0) << "dashed, not solid";
  EXPECT_EQ(count_colour(certain, colours::kUncertain), 0);
}

TEST_F(DrawScene, ChangesDrawMovesAsArrowsRemovalsAsCrossesAndAdditionsRinged) {
  const MapImage plain = map(4), changes = map(4, 2);
  // The mug moved from the table (1.25, 1.25) to the desk (6.85, 1.35) in revision 3.
  EXPECT_TRUE(colour_near(changes, 4.05, 1.30, colours::kMoved)) << "the arrow's middle";
  EXPECT_TRUE(colour_near(changes, 3.0, 1.281, colours::kMoved));
  EXPECT_FALSE(colour_near(plain, 4.05, 1.30, colours::kMoved));
  // The plate was removed in revision 4, at (1.625, 1.625).
  EXPECT_EQ(pixel_at(changes, 1.625, 1.625), colours::kRemoved);
  EXPECT_EQ(pixel_at(plain, 1.625, 1.625), colours::kSurfaceFill);
  // The lamp appeared in revision 4: a ring 3 pixels outside its box.
  const auto [left, top] = changes.projection.pixel(lamp_.box.min.x(), lamp_.box.max.y());
  EXPECT_EQ(changes.at(left - 3, top + 2), colours::kAdded);
  EXPECT_NE(plain.at(left - 3, top + 2), colours::kAdded);
  EXPECT_EQ(count_colour(plain, colours::kAdded), 0);
  // Nothing changed between a revision and itself.
  const MapImage none = map(4, 4);
  EXPECT_EQ(count_colour(none, colours::kMoved) + count_colour(none, colours::kRemoved) +
                count_colour(none, colours::kAdded),
            0);
}

TEST_F(DrawScene, TheCameraPathAndViewConesComeFromTheStoredFrames) {
  RevisionInfo looking = testing::frame(4);
  Camera camera;  // at (2, 3, 1.2), looking along +x: optical z is world x, optical x is -y
  Eigen::Matrix3d rotation;
  rotation << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  camera.world_T_camera = Eigen::Translation3d(2, 3, 1.2) * Eigen::Quaterniond(rotation);
  looking.camera = camera;
  write(looking, [](RevisionWriter&) {});
  looking.seq = 5;
  camera.world_T_camera.translation() = Eigen::Vector3d(3, 3, 1.2);
  looking.camera = camera;
  write(looking, [](RevisionWriter&) {});
  DrawOptions options;
  options.revision = 6;
  const MapImage plain = draw_map(*store_, options);
  options.camera_path = options.view_cones = true;
  const MapImage drawn = draw_map(*store_, options);
  EXPECT_EQ(count_colour(plain, colours::kCameraPath) + count_colour(plain, colours::kViewCone), 0);
  EXPECT_TRUE(colour_near(drawn, 2.5, 3, colours::kCameraPath)) << "between the two positions";
  // The far plane (4 m ahead of the last camera) is the cone's far edge, through (7, 3).
  EXPECT_TRUE(colour_near(drawn, 7, 3, colours::kViewCone));
  options.since = 5;  // only the frames after revision 5: the second
  const MapImage later = draw_map(*store_, options);
  EXPECT_FALSE(colour_near(later, 2.5, 3, colours::kCameraPath, 0));
  EXPECT_TRUE(colour_near(later, 3, 3, colours::kCameraPath));
}

TEST_F(DrawScene, TheSameDatabaseDrawsTheSameBytes) {
  DrawOptions options;
  options.revision = 4;
  options.since = 1;
  write_map(*store_, options, dir_ / "a.png");
  write_map(*store_, options, dir_ / "b.png");
  EXPECT_EQ(testing::read_file(dir_ / "a.png"), testing::read_file(dir_ / "b.png"));
  EXPECT_EQ(scene_dot(*store_, options), scene_dot(*store_, options));
  const image::PngImage back = image::read_png(dir_ / "a.png");
  const MapImage image = draw_map(*store_, options);
  EXPECT_EQ(back.rows, image.rows);
  EXPECT_EQ(back.cols, image.cols);
  EXPECT_EQ(back.samples8, image.rgb) << "the PNG holds the map's pixels";
}

TEST_F(DrawScene, AnEmptySceneIsAValidImageThatSaysSo) {
  const MapImage empty = map(0);
  EXPECT_EQ(empty.projection.pixels_per_metre, 0) << "nothing placed";
  EXPECT_GT(count_colour(empty, colours::kInk, /*scene_only=*/false), 0) << "its words";
  write_map(*store_, DrawOptions{}, dir_ / "empty.png");
  EXPECT_EQ(image::read_png(dir_ / "empty.png").cols, empty.cols);
  const std::string graph = dot(0);
  EXPECT_THAT(graph, HasSubstr("empty scene"));
  EXPECT_THAT(graph, Not(HasSubstr("->")));
}

//! The node names and edges of a DOT text as scene_dot() writes it, one statement a line.
struct DotGraph {
  std::vector<std::int64_t> nodes;  //!< in order
  std::set<std::pair<std::int64_t, std::int64_t>> edges;
  std::map<std::int64_t, std::string> statements;
};

DotGraph parse_dot(const std::string& dot) {
  DotGraph graph;
  const std::regex node(R"(^  n(\d+) \[.*\];$)"), edge(R"(^  n(\d+) -> n(\d+)( \[.*\])?;$)");
  std::istringstream lines(dot);
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_match(line, match, edge)) {
      graph.edges.insert({std::stoll(match[1]), std::stoll(match[2])});
    } else if (std::regex_match(line, match, node)) {
      graph.nodes.push_back(std::stoll(match[1]));
      graph.statements[graph.nodes.back()] = line;
    }
  }
  return graph;
}

TEST_F(DrawScene, TheGraphHasEveryNodeAndEveryParentEdgeInHierarchyOrder) {
  const std::string text = dot(4);
  EXPECT_EQ(text.rfind("digraph scene {\n", 0), 0u);
  EXPECT_EQ(text.substr(text.size() - 2), "}\n");
  const DotGraph graph = parse_dot(text);
  EXPECT_EQ(graph.nodes,
            (std::vector<std::int64_t>{kitchen_.id, table_.id, box_.id, office_.id, desk_.id,
                                       mug_.id, book_.id, lamp_.id, ball_.id}))
      << text;
  EXPECT_EQ(graph.edges, (std::set<std::pair<std::int64_t, std::int64_t>>{{kitchen_.id, table_.id},
                                                                          {kitchen_.id, box_.id},
                                                                          {office_.id, desk_.id},
                                                                          {desk_.id, book_.id},
                                                                          {desk_.id, mug_.id},
                                                                          {desk_.id, lamp_.id}}));
  EXPECT_THAT(graph.statements.at(ball_.id), HasSubstr("ball ?"));
  EXPECT_THAT(graph.statements.at(ball_.id), HasSubstr("dashed"));
  EXPECT_THAT(graph.statements.at(mug_.id), HasSubstr("fillcolor=\"#ff0000\""));
}

TEST_F(DrawScene, TheGraphMarksChangesAndKeepsTheRemovedNodes) {
  const DotGraph graph = parse_dot(dot(4, 2));
  EXPECT_THAT(graph.statements.at(plate_.id), HasSubstr("removed"));
  EXPECT_THAT(graph.statements.at(lamp_.id), HasSubstr("added"));
  EXPECT_THAT(graph.statements.at(mug_.id), HasSubstr("moved"));
  EXPECT_EQ(graph.edges.count({table_.id, plate_.id}), 1u) << "the removed plate under its table";
  EXPECT_EQ(graph.edges.count({table_.id, mug_.id}), 1u) << "the mug, moved from the table";
  EXPECT_EQ(graph.edges.count({desk_.id, mug_.id}), 1u) << "... to the desk";
}

TEST_F(DrawScene, GraphTextsAreEscaped) {
  write(testing::frame(4), [&](RevisionWriter& writer) {
    seen(writer, "say \"hi\" \\ n\nx\xff", testing::box(3, 1, 0, 3.1, 1.1, 0.1), kitchen_.id, 0);
  });
  const std::string text = dot(5);
  EXPECT_THAT(text, HasSubstr(R"(label="say \"hi\" \\ n\\x0ax)"
                              "\xEF\xBF\xBD"));
  const DotGraph graph = parse_dot(text);
  EXPECT_EQ(graph.nodes.size(), 10u) << "every statement on one line: " << text;
}

TEST_F(DrawScene, TheGraphParsesWithGraphvizWhereItIsInstalled) {
  if (testing::run_command("command -v dot").status != 0) GTEST_SKIP() << "dot is not installed";
  for (auto since : {std::optional<std::int64_t>(), std::optional<std::int64_t>(2)}) {
    testing::write_file(dir_ / "scene.dot", dot(4, since));
    const auto rendered = testing::run_command("dot -Tsvg -o " + testing::quoted(dir_ / "s.svg") +
                                               " " + testing::quoted(dir_ / "scene.dot"));
    EXPECT_EQ(rendered.status, 0) << rendered.err;
  }
}

TEST_F(DrawScene, BadRequestsNameTheValueAndWriteNothing) {
  auto error_of = [&](const std::function<void()>& draw) -> std::string {
    try {
      draw();
    } catch (const std::exception& error) {
      return error.what();
    }
    return "no error";
  };
  DrawOptions options;
  options.revision = 99;
  EXPECT_EQ(error_of([&] { draw_map(*store_, options); }),
            "revision 99 does not exist (revisions 0..4)");
  options.revision = 2;
  options.since = 4;
  EXPECT_EQ(error_of([&] { scene_dot(*store_, options); }),
            "--changes 4 2: revision 4 comes after revision 2");
  options.since = 7;
  EXPECT_EQ(error_of([&] { draw_map(*store_, options); }),
            "--changes 7 2: revision 7 does not exist (revisions 0..4)");
  options.since.reset();
  const std::string jpg = (dir_ / "map.jpg").string();
  EXPECT_EQ(error_of([&] { write_map(*store_, options, jpg); }),
            jpg + ": a map is written as .png, not as .jpg");
  EXPECT_THAT(error_of([&] { write_graph(*store_, options, dir_ / "graph"); }),
              HasSubstr("not as a file without an extension"));
  EXPECT_THAT(
      error_of([&] { write_picture(*store_, options, dir_ / "x.txt"); }),
      HasSubstr("x.txt: a picture is a map (.png) or a graph (.dot, .svg, .pdf); not .txt"));
  const std::string unwritable = (dir_ / "no folder" / "map.png").string();
  EXPECT_THAT(error_of([&] { write_map(*store_, options, unwritable); }),
              HasSubstr(unwritable + ": cannot write"));
  EXPECT_THAT(error_of([&] { write_graph(*store_, options, dir_ / "no folder" / "g.dot"); }),
              HasSubstr("g.dot: cannot write"));
  EXPECT_FALSE(std::filesystem::exists(jpg));
  EXPECT_EQ(store_->head_revision(), 4) << "nothing written to the database";
}

}  // namespace
}  // namespace lost3dsg
