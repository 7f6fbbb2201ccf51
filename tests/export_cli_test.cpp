// End-to-end tests of `lost3dsg export --format planner|sayplan|conceptgraphs|spark_dsg` and
// `lost3dsg import --format spark_dsg` on the bundled example: the planner JSON against
// docs/planner.schema.json, budgets on scenes of several sizes, --focus, --since against the
// changes the query layer reports, the spark_dsg round trip, and bad input that exits 1 and
// leaves the database as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/support/end_to_end.h"
#include "tests/support/json_schema.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::run_lost3dsg;
using testing::TempDir;

const std::string kExample = std::string(LOST3DSG_SOURCE_DIR) + "/examples/paper_scene.jsonl";

class ExportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto ingest =
        run_lost3dsg("ingest -q " + testing::quoted(db_) + " " + testing::quoted(kExample));
    ASSERT_EQ(ingest.status, 0) << ingest.err;
  }

  //! `lost3dsg export DB ARGS` as JSON; a failure of the test unless it exits 0.
  json exported(const std::string& args) {
    const auto result = run_lost3dsg("export " + testing::quoted(db_) + " " + args);
    EXPECT_EQ(result.status, 0) << args << ": " << result.err;
    return result.status == 0 ? json::parse(result.out) : json();
  }

  TempDir dir_;
  std::string db_ = (dir_ / "scene.db").string();
};

// #19: `compact` strips the texts of old detections and changes no revision's scene: every
// revision exports the same, provenance included, and the file stays sound.
TEST_F(ExportCli, CompactionLeavesTheSceneOfEveryRevisionAsItWas) {
  const std::int64_t head = exported("--format json")["revision"].get<std::int64_t>();
  ASSERT_GT(head, 3);
  const auto every_revision = [&] {
    std::vector<std::string> out;
    for (std::int64_t r = 1; r <= head; ++r)
      out.push_back(
          exported("--format json --provenance --at-revision " + std::to_string(r)).dump());
    return out;
  };
  const std::vector<std::string> before = every_revision();
  const auto compact = run_lost3dsg("compact " + testing::quoted(db_) + " --keep-observations 4s");
  ASSERT_EQ(compact.status, 0) << compact.err;
  EXPECT_THAT(compact.err, HasSubstr("stripped of their texts"));
  EXPECT_EQ(every_revision(), before);
  const auto check = run_lost3dsg("check " + testing::quoted(db_));
  EXPECT_EQ(check.status, 0) << check.out << check.err;

  const auto nothing = run_lost3dsg("compact " + testing::quoted(db_) + " --keep-observations 2w");
  EXPECT_EQ(nothing.status, 0);
  EXPECT_THAT(nothing.err, HasSubstr("nothing to compact"));
  const auto typo = run_lost3dsg("compact " + testing::quoted(db_) + " --keep-observations 30x");
  EXPECT_EQ(typo.status, 1);
  EXPECT_THAT(typo.err, HasSubstr("'30x' is no duration"));
}

TEST_F(ExportCli, ThePlannerJsonOfTheExampleValidatesAndHoldsEveryObject) {
  const testing::SchemaValidator schema(json::parse(
      testing::read_file(std::string(LOST3DSG_SOURCE_DIR) + "/docs/planner.schema.json")));
  const json planner = exported("--format planner");
  EXPECT_THAT(schema.errors(planner), ElementsAre());
  const json scene = exported("--format json");
  std::set<std::int64_t> planned, stored;
  for (const json& room : planner["rooms"]) {
    for (const json& surface : room["surfaces"])
      for (const json& row : surface["objects"]) planned.insert(row[0].get<std::int64_t>());
    for (const json& row : room["objects"]) planned.insert(row[0].get<std::int64_t>());
  }
  for (const json& row : planner["unplaced"]["objects"]) planned.insert(row[0].get<std::int64_t>());
  for (const json& room : scene["rooms"]) {
    for (const json& surface : room["surfaces"])
      for (const json& object : surface["objects"]) stored.insert(object["id"].get<std::int64_t>());
    for (const json& object : room["objects"]) stored.insert(object["id"].get<std::int64_t>());
  }
  for (const char* list : {"unplaced", "uncertain"})
    for (const json& object : scene[list]) stored.insert(object["id"].get<std::int64_t>());
  EXPECT_EQ(planned, stored);
  EXPECT_FALSE(planned.empty());
}

TEST_F(ExportCli, TheFocusStaysWhateverTheBudgetAndTooSmallABudgetIsRefused) {
  const json full = exported("--format planner");
  const json focused = exported("--format planner --scorer lexical --focus hammer --max-tokens " +
                                std::to_string(full["tokens"].get<int>() - 1));
  ASSERT_EQ(focused["focus"]["ids"].size(), 1u) << focused.dump();
  EXPECT_LT(focused["tokens"], full["tokens"]);
  const std::int64_t hammer = focused["focus"]["ids"][0];
  bool shown = false;
  for (const json& room : focused["rooms"])
    for (const json& surface : room.value("surfaces", json::array()))
      for (const json& row : surface["objects"]) shown |= row[0] == hammer;
  EXPECT_TRUE(shown) << focused.dump();
  const auto refused = run_lost3dsg("export " + testing::quoted(db_) +
                                    " --format planner --scorer lexical --focus hammer "
                                    "--max-tokens 50");
  EXPECT_EQ(refused.status, 1);
  EXPECT_THAT(refused.err, HasSubstr("--max-tokens 50 is too small"));
  EXPECT_TRUE(refused.out.empty());
}

//! Every node of a `--format json` export by id, without the sighting counters (a sighting that
//! changes nothing else is no change), each with the id of its parent place.
std::map<std::int64_t, json> states(const json& scene) {
  std::map<std::int64_t, json> nodes;
  auto add = [&](json node, const json& parent) {
    for (const char* counter : {"last_seen_seq", "observations", "objects", "surfaces"})
      node.erase(counter);
    node["parent"] = parent;
    nodes[node["id"].get<std::int64_t>()] = node;
  };
  for (const json& room : scene["rooms"]) {
    add(room, nullptr);
    for (const json& surface : room["surfaces"]) {
      add(surface, room["id"]);
      for (const json& object : surface["objects"]) add(object, surface["id"]);
    }
    for (const json& object : room["objects"]) add(object, room["id"]);
  }
  for (const char* list : {"unplaced", "uncertain"})
    for (const json& object : scene[list]) add(object, list);
  return nodes;
}

TEST_F(ExportCli, SinceReturnsExactlyTheNodesWhoseStateDiffersAndEachHasAChangeSince) {
  const std::map<std::int64_t, json> now = states(exported("--format json"));
  for (int since : {0, 1, 2, 4, 7}) {
    const json planner = exported("--format planner --since " + std::to_string(since));
    std::set<std::int64_t> listed;
    for (const char* list : {"added", "moved", "changed"})
      for (const json& id : planner["since"][list]) listed.insert(id.get<std::int64_t>());
    for (const json& row : planner["since"]["removed"]) listed.insert(row[0].get<std::int64_t>());
    const std::map<std::int64_t, json> then =
        states(exported("--format json --at-revision " + std::to_string(since)));
    std::set<std::int64_t> differ;
    for (const auto& [id, node] : now)
      if (!then.count(id) || then.at(id) != node) differ.insert(id);
    for (const auto& [id, node] : then)
      if (!now.count(id)) differ.insert(id);
    EXPECT_EQ(listed, differ) << "since revision " << since << ": " << planner["since"].dump();
    const auto answer =
        run_lost3dsg("query " + testing::quoted(db_) + " \"changes since revision " +
                     std::to_string(since) + "\" --json");
    ASSERT_EQ(answer.status, 0) << answer.err;
    const json changes = json::parse(answer.out);
    std::set<std::int64_t> with_events;
    for (const json& change : changes["results"])
      with_events.insert(change["node"]["id"].get<std::int64_t>());
    for (std::int64_t id : listed) EXPECT_EQ(with_events.count(id), 1u) << "#" << id;
  }
}

TEST_F(ExportCli, BadInputExitsOneNamingTheValueAndLeavesTheDatabase) {
  const std::string before = testing::read_file(db_);
  const auto unknown_room =
      run_lost3dsg("export " + testing::quoted(db_) + " --format planner --expand attic");
  EXPECT_EQ(unknown_room.status, 1);
  EXPECT_THAT(unknown_room.err, HasSubstr("--expand: no room \"attic\""));
  EXPECT_THAT(unknown_room.err, HasSubstr("rooms: lab"));
  const auto bad_since =
      run_lost3dsg("export " + testing::quoted(db_) + " --format planner --since 99");
  EXPECT_EQ(bad_since.status, 1);
  EXPECT_THAT(bad_since.err, HasSubstr("--since: no revision 99"));
  const auto misplaced =
      run_lost3dsg("export " + testing::quoted(db_) + " --format json --max-tokens 9");
  EXPECT_EQ(misplaced.status, 2);
  EXPECT_THAT(misplaced.err, HasSubstr("--max-tokens does not apply to --format json"));
  EXPECT_EQ(testing::read_file(db_), before);
}

TEST_F(ExportCli, SparkDsgRoundTripsThroughImport) {
  const auto spark = run_lost3dsg("export " + testing::quoted(db_) + " --format spark_dsg");
  ASSERT_EQ(spark.status, 0) << spark.err;
  testing::write_file(dir_ / "graph.json", spark.out);
  const std::string copy = (dir_ / "copy.db").string();
  const auto import =
      run_lost3dsg("import " + testing::quoted(copy) + " " +
                   testing::quoted((dir_ / "graph.json").string()) + " --format spark_dsg");
  ASSERT_EQ(import.status, 0) << import.err;
  EXPECT_THAT(import.err, HasSubstr("1 rooms, 2 surfaces, 4 objects"));
  // The same surfaces and objects, ids aside (each database gives its own).
  auto without_ids = [](json list) {
    std::multiset<std::string> out;
    for (json& entry : list) {
      entry.erase("id");
      out.insert(entry.dump());
    }
    return out;
  };
  const auto b = run_lost3dsg("export " + testing::quoted(copy) + " --format conceptgraphs");
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(without_ids(exported("--format conceptgraphs")), without_ids(json::parse(b.out)));
  const auto events =
      run_lost3dsg("query " + testing::quoted(copy) + " \"changes at revision 1\" --json");
  ASSERT_EQ(events.status, 0) << events.err;
  EXPECT_THAT(events.out, HasSubstr("imported from spark_dsg 1.1.3 file"));
}

TEST_F(ExportCli, ImportRefusesUnreadableAndForeignFilesAndWritesNothing) {
  const std::string copy = (dir_ / "copy.db").string();
  const auto missing = run_lost3dsg("import " + testing::quoted(copy) + " " +
                                    testing::quoted((dir_ / "none.json").string()));
  EXPECT_EQ(missing.status, 1);
  EXPECT_THAT(missing.err, HasSubstr("none.json: cannot read"));
  testing::write_file(dir_ / "scene.json", exported("--format json").dump());
  const auto foreign = run_lost3dsg("import " + testing::quoted(copy) + " " +
                                    testing::quoted((dir_ / "scene.json").string()));
  EXPECT_EQ(foreign.status, 1);
  EXPECT_THAT(foreign.err,
              HasSubstr("scene.json: the file (not a spark_dsg graph): no member \"nodes\""));
  testing::write_file(dir_ / "half.json", "{\"nodes\": [");
  const auto broken = run_lost3dsg("import " + testing::quoted(copy) + " " +
                                   testing::quoted((dir_ / "half.json").string()));
  EXPECT_EQ(broken.status, 1);
  EXPECT_THAT(broken.err, HasSubstr("half.json: not JSON"));
  EXPECT_FALSE(std::filesystem::exists(copy)) << "no database created for a refused file";
  const std::string before = testing::read_file(db_);
  const auto spark = run_lost3dsg("export " + testing::quoted(db_) + " --format spark_dsg");
  testing::write_file(dir_ / "graph.json", spark.out);
  const auto twice = run_lost3dsg("import " + testing::quoted(db_) + " " +
                                  testing::quoted((dir_ / "graph.json").string()));
  EXPECT_EQ(twice.status, 1);
  EXPECT_THAT(twice.err, HasSubstr("room \"lab\""));
  EXPECT_EQ(testing::read_file(db_), before);
}

TEST_F(ExportCli, SayPlanAndConceptGraphsPrintTheirLayouts) {
  const json sayplan = exported("--format sayplan");
  EXPECT_EQ(sayplan["nodes"]["room"], json({{{"id", "lab"}}}));
  EXPECT_FALSE(sayplan["nodes"]["object"].empty());
  EXPECT_FALSE(sayplan["links"].empty());
  const json collapsed = exported("--format sayplan --collapse");
  EXPECT_TRUE(collapsed["nodes"]["object"].empty());
  const json list = exported("--format conceptgraphs");
  ASSERT_TRUE(list.is_array());
  for (const char* key : {"id", "object_tag", "caption", "bbox_center", "bbox_extent"})
    EXPECT_TRUE(list[0].contains(key)) << key;
}

}  // namespace
}  // namespace lost3dsg
