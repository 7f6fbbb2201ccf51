// The formats other tools read (engine/export/planner_formats.h, spark_dsg.h) on the two-room
// scene: SayPlan's nodes, states and links; ConceptGraphs' flat list; spark_dsg's layers,
// NodeSymbols and metadata, read back by the importer into a fresh database with the same
// rooms, surfaces, objects, boxes and labels; and the files the importer refuses.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/export/planner_formats.h"
#include "engine/export/scene_export.h"
#include "engine/export/spark_dsg.h"
#include "engine/store/scene_reader.h"
#include "tests/support/two_room_scene.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::Contains;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

class Interchange : public testing::TwoRoomScene {
 protected:
  std::int64_t head() { return store_->head_revision(); }
};

TEST_F(Interchange, SayPlanGroupsNodesAndPlacesObjectsByState) {
  const json doc = export_sayplan(*store_, {head(), false, {}});
  const json& nodes = doc["nodes"];
  EXPECT_EQ(nodes["room"], json({{{"id", "kitchen"}}, {{"id", "office"}}}));
  EXPECT_EQ(nodes["pose"].size(), 2u);
  ASSERT_EQ(nodes["asset"].size(), 2u);
  EXPECT_EQ(nodes["asset"][1]["id"], "desk-" + std::to_string(desk_.id));
  EXPECT_EQ(nodes["asset"][1]["room"], "office");
  const std::string mug = "mug-" + std::to_string(mug_.id);
  const json* found = nullptr;
  for (const json& object : nodes["object"])
    if (object["id"] == mug) found = &object;
  ASSERT_NE(found, nullptr) << doc.dump();
  EXPECT_EQ((*found)["state"], "ontop_of(desk-" + std::to_string(desk_.id) + ")");
  EXPECT_EQ((*found)["attributes"], "red, ceramic, a mug with a chipped rim");
  EXPECT_THAT(doc["links"], Contains("desk-" + std::to_string(desk_.id) + "<->" + mug));
  EXPECT_THAT(doc["links"], Contains("kitchen<->box-" + std::to_string(box_.id)));
  bool box_inside_kitchen = false;
  for (const json& object : nodes["object"])
    box_inside_kitchen |= object["state"] == "inside_of(kitchen)";
  EXPECT_TRUE(box_inside_kitchen);
}

TEST_F(Interchange, SayPlanCollapsedShowsRoomsAndPosesButTheExpandedOnes) {
  const json collapsed = export_sayplan(*store_, {head(), true, {}});
  EXPECT_EQ(collapsed["nodes"]["room"].size(), 2u);
  EXPECT_TRUE(collapsed["nodes"]["asset"].empty());
  EXPECT_TRUE(collapsed["nodes"]["object"].empty());
  EXPECT_THAT(collapsed["links"], ElementsAre("kitchen<->pose-kitchen", "office<->pose-office"));
  const json expanded = export_sayplan(*store_, {head(), true, {"office"}});
  ASSERT_EQ(expanded["nodes"]["asset"].size(), 1u);
  EXPECT_EQ(expanded["nodes"]["object"].size(), 3u);
  EXPECT_THROW(export_sayplan(*store_, {head(), true, {"attic"}}), ExportError);
}

TEST_F(Interchange, ConceptGraphsIsAFlatListOfSurfacesAndObjects) {
  const json list = export_conceptgraphs(*store_, head());
  ASSERT_TRUE(list.is_array());
  ASSERT_EQ(list.size(), 7u) << "2 surfaces, 5 live objects";
  EXPECT_EQ(list[0], json({{"id", table_.id},
                           {"object_tag", "table"},
                           {"caption", "table"},
                           {"bbox_center", {1.5, 1.5, 0.4}},
                           {"bbox_extent", {1.0, 1.0, 0.8}}}));
  EXPECT_EQ(list[2]["object_tag"], "mug");
  EXPECT_EQ(list[2]["caption"], "a mug with a chipped rim");
}

TEST_F(Interchange, SparkDsgHasItsHeaderLayersSymbolsAndMetadata) {
  const json doc = export_spark_dsg(*store_, head());
  EXPECT_EQ(doc["SPARK_DSG_header"]["version"], json({{"major", 1}, {"minor", 1}, {"patch", 3}}));
  EXPECT_EQ(doc["layer_names"]["ROOMS"], json({{"layer", 4}, {"partition", 0}}));
  const json& kitchen = doc["nodes"][0];
  EXPECT_EQ(kitchen["id"].get<std::uint64_t>(), (std::uint64_t{'R'} << 56) | kitchen_.id);
  EXPECT_EQ(kitchen["attributes"]["type"], "RoomNodeAttributes");
  const json& mug = doc["nodes"][4];
  EXPECT_EQ(mug["id"].get<std::uint64_t>(), (std::uint64_t{'O'} << 56) | mug_.id);
  EXPECT_EQ(mug["attributes"]["type"], "ObjectNodeAttributes");
  EXPECT_EQ(mug["attributes"]["name"], "mug");
  EXPECT_EQ(mug["attributes"]["color"], json({{"r", 255}, {"g", 0}, {"b", 0}, {"a", 255}}));
  EXPECT_EQ(mug["attributes"]["bounding_box"]["type"], "AABB");
  EXPECT_EQ(mug["attributes"]["metadata"]["lost3dsg"]["material"], "ceramic");
  EXPECT_EQ(doc["nodes"][3]["attributes"]["metadata"]["lost3dsg"]["layer"], "support")
      << "the desk: a surface in the object layer";
  const std::string labels = doc["metadata"]["labelspaces"]["_l2p0"].dump();
  EXPECT_THAT(labels, HasSubstr("\"mug\""));
}

TEST_F(Interchange, SparkDsgRoundTripsThroughTheImporter) {
  const ImportedGraph graph = parse_spark_dsg(export_spark_dsg(*store_, head()));
  EXPECT_EQ(graph.version, "1.1.3");
  ASSERT_EQ(graph.nodes.size(), 9u) << "2 rooms, 2 surfaces, 5 objects";
  Store copy = Store::open(dir_ / "copy.db", OpenMode::kCreate);
  EXPECT_EQ(import_spark_dsg(copy, graph, "round trip"), 1);
  // Ids, sighting counters and first/last seen are each database's own: the rest must match.
  const json a = export_scene(*store_, {head(), false}), b = export_scene(copy, {1, false});
  ASSERT_EQ(a["rooms"].size(), b["rooms"].size());
  for (std::size_t r = 0; r < a["rooms"].size(); ++r) {
    EXPECT_EQ(a["rooms"][r]["name"], b["rooms"][r]["name"]);
    EXPECT_EQ(a["rooms"][r]["min"], b["rooms"][r]["min"]);
    EXPECT_EQ(a["rooms"][r]["max"], b["rooms"][r]["max"]);
  }
  auto same_object = [](const json& x, const json& y) {
    for (const char* key : {"label", "color", "material", "description", "min", "max", "state"})
      EXPECT_EQ(x[key], y[key]) << key << ": " << x.dump() << " vs " << y.dump();
  };
  const json& desk_a = a["rooms"][1]["surfaces"][0];
  const json& desk_b = b["rooms"][1]["surfaces"][0];
  same_object(desk_a, desk_b);
  ASSERT_EQ(desk_a["objects"].size(), desk_b["objects"].size());
  for (std::size_t i = 0; i < desk_a["objects"].size(); ++i)
    same_object(desk_a["objects"][i], desk_b["objects"][i]);
  same_object(a["rooms"][0]["objects"][0], b["rooms"][0]["objects"][0]);
  ASSERT_EQ(b["uncertain"].size(), 1u);
  same_object(a["uncertain"][0], b["uncertain"][0]);
}

TEST(SparkDsgImport, AHydraGraphGivesItsRoomsAndObjectsThroughItsPlaces) {
  const std::uint64_t room = (std::uint64_t{'R'} << 56) | 0, place = (std::uint64_t{'p'} << 56) | 7,
                      chair = (std::uint64_t{'O'} << 56) | 3;
  const json file = {
      {"directed", false},
      {"nodes",
       {{{"id", room},
         {"layer", 4},
         {"attributes",
          {{"type", "RoomNodeAttributes"},
           {"position", {2, 2, 1}},
           {"name", ""},
           {"semantic_label", 0},
           {"bounding_box", {{"min", {0, 0, 0}}, {"max", {4, 4, 2.5}}}}}}},
        {{"id", place}, {"layer", 3}, {"attributes", {{"position", {1, 1, 0}}}}},
        {{"id", chair},
         {"layer", 2},
         {"attributes",
          {{"type", "ObjectNodeAttributes"},
           {"position", {1, 1, 0.5}},
           {"semantic_label", 5},
           {"bounding_box",
            {{"type", "OBB"},
             {"dimensions", {1, 0.5, 1}},
             {"world_P_center", {1, 1, 0.5}},
             {"world_R_center",
              {{"w", 0.7071067811865476}, {"x", 0}, {"y", 0}, {"z", 0.7071067811865476}}}}}}}}}},
      {"edges", {{{"source", place}, {"target", chair}}, {{"source", room}, {"target", place}}}},
      {"metadata", {{"labelspaces", {{"_l2p0", {{"5", "chair"}}}}}}}};
  const ImportedGraph graph = parse_spark_dsg(file);
  EXPECT_EQ(graph.version, "1.0.0") << "no header";
  ASSERT_EQ(graph.nodes.size(), 2u);
  EXPECT_THAT(graph.skipped, ElementsAre("1 nodes of layer 3"));
  EXPECT_EQ(graph.nodes[0].node.name, "room R(0)");
  const Node& imported = graph.nodes[1].node;
  EXPECT_EQ(imported.label, "chair") << "its labelspace's name";
  EXPECT_EQ(graph.nodes[1].parent, 0u) << "through its place";
  EXPECT_NEAR(imported.box.min.x(), 0.75, 1e-9) << "the OBB turned a quarter: x spans 0.5";
  EXPECT_NEAR(imported.box.max.y(), 1.5, 1e-9);
}

TEST(SparkDsgImport, RefusesForeignAndBrokenFilesNamingTheField) {
  auto message = [](const json& file) {
    try {
      parse_spark_dsg(file);
    } catch (const SparkDsgError& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(message(json::array()), HasSubstr("not a JSON object"));
  EXPECT_THAT(message({{"format", "lost3dsg.scene/1"}}), HasSubstr("no member \"nodes\""));
  const json node = {{"id", 5}, {"layer", 2}, {"attributes", {{"position", {0, 0, 0}}}}};
  EXPECT_THAT(
      message({{"nodes", {node}},
               {"edges", json::array()},
               {"SPARK_DSG_header", {{"version", {{"major", 2}, {"minor", 0}, {"patch", 0}}}}}}),
      HasSubstr("SPARK_DSG_header.version: 2.0.0: only spark_dsg 1.x"));
  EXPECT_THAT(message({{"nodes", {node, node}}, {"edges", json::array()}}),
              HasSubstr("nodes[1].id: 5 is there twice"));
  json broken = node;
  broken["attributes"]["position"] = {0, "x", 0};
  EXPECT_THAT(message({{"nodes", {broken}}, {"edges", json::array()}}),
              HasSubstr("nodes[0].attributes.position: [0,\"x\",0] is not [x, y, z]"));
  EXPECT_THAT(message({{"nodes", {node}}, {"edges", {{{"source", 5}, {"target", 9}}}}}),
              HasSubstr("edges[0].target: 9: no such node"));
  EXPECT_THAT(message({{"nodes", json::array()}, {"edges", json::array()}}),
              HasSubstr("no room, surface or object to import"));
}

TEST_F(Interchange, AnImportOfNamesTheDatabaseHasChangesNothing) {
  const ImportedGraph graph = parse_spark_dsg(export_spark_dsg(*store_, head()));
  const std::int64_t before = head();
  try {
    import_spark_dsg(*store_, graph, "again");
    ADD_FAILURE() << "imported the kitchen twice";
  } catch (const SparkDsgError& error) {
    EXPECT_THAT(error.what(), HasSubstr("room \"kitchen\" (R(1)) is already in the database"));
  }
  EXPECT_EQ(head(), before);
}

}  // namespace
}  // namespace lost3dsg
