// tests/extension_test.cpp: the loadable extension liblost3dsg in the sqlite3 shell, on a database
// made by `lost3dsg ingest`: the SQL functions see what the scene update stored, and agree with it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using testing::quoted;
using testing::TempDir;

// `.load` takes the path without its suffix; the extension is built next to the binary.
const std::filesystem::path kExtension =
    std::filesystem::path(LOST3DSG_BINARY).parent_path() / "liblost3dsg";
const std::string kExample = std::string(LOST3DSG_SOURCE_DIR) + "/examples/paper_scene.jsonl";

class ExtensionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("command -v sqlite3 >/dev/null") != 0) GTEST_SKIP() << "no sqlite3 shell";
    ASSERT_TRUE(std::filesystem::exists(kExtension.string() + ".so"))
        << kExtension << ".so is missing: build the target lost3dsg_extension";
    const testing::CommandResult ingest = testing::run_command(
        quoted(LOST3DSG_BINARY) + " ingest -q " + quoted(db_path()) + " " + quoted(kExample));
    ASSERT_EQ(ingest.status, 0) << ingest.err;
  }

  std::string db_path() const { return (dir_ / "scene.db").string(); }

  // The rows of `sql` run by the sqlite3 shell on the database with the extension loaded.
  json query(const std::string& sql) {
    testing::write_file(dir_ / "script.sql",
                        ".load " + kExtension.string() + "\n.mode json\n" + sql);
    const testing::CommandResult result = testing::run_command(
        "sqlite3 -bail " + quoted(db_path()) + " < " + quoted(dir_ / "script.sql"));
    EXPECT_EQ(result.status, 0) << result.err;
    EXPECT_EQ(result.err, "");
    return result.out.empty() ? json::array() : json::parse(result.out);
  }

  TempDir dir_;
};

TEST_F(ExtensionTest, ReproducesTheComponentsTheSceneUpdateStored) {
  // The first update of every node was compared with the node as its spawn left it: the spawn's
  // label, colour, material and description embedding (the embeddings table holds the vectors).
  const json rows = query(R"(
    SELECT u.label, u.s_label, label_similarity(u.label, s.label) AS sql_label,
           u.s_colour, colour_similarity(u.color, s.color) AS sql_colour,
           u.s_material, material_similarity(u.material, s.material) AS sql_material,
           u.s_description, cosine(eu.vector, es.vector) AS sql_description,
           u.score, lsf(u.label, u.color, u.material, eu.vector,
                        s.label, s.color, s.material, es.vector) AS sql_lsf
    FROM observations u
    JOIN observations s ON s.node_id = u.node_id AND s.decision = 'spawn'
    JOIN embeddings eu ON eu.model = 'minilm-l6-v2-q4' AND eu.text = u.description
    JOIN embeddings es ON es.model = 'minilm-l6-v2-q4' AND es.text = s.description
    WHERE u.decision = 'update' AND u.rev = (SELECT min(rev) FROM observations x
                                             WHERE x.node_id = u.node_id AND x.decision = 'update');
  )");
  ASSERT_EQ(rows.size(), 5u) << rows.dump();  // the workbench and the four objects on it
  bool some_differ = false;
  for (const json& row : rows) {
    for (const char* part : {"label", "colour", "material", "description"}) {
      EXPECT_NEAR(row[std::string("s_") + part].get<double>(),
                  row[std::string("sql_") + part].get<double>(), 1e-9)
          << part << " of " << row.dump();
    }
    EXPECT_NEAR(row["score"].get<double>(), row["sql_lsf"].get<double>(), 1e-9) << row.dump();
    some_differ = some_differ || row["score"].get<double>() < 1;
  }
  EXPECT_TRUE(some_differ) << "the example's noise (grey for silver) makes some score below 1";
}

TEST_F(ExtensionTest, EveryObservationIsNearestByLsfToItsOwnNode) {
  const json rows = query(R"(
    WITH scored AS (
      SELECT o.id AS observation, o.node_id, n.id AS candidate,
             lsf(o.label, o.color, o.material, e.vector,
                 n.label, n.color, n.material, ne.vector) AS score
      FROM observations o
      JOIN embeddings e ON e.model = ne.model AND e.text = o.description
      JOIN nodes n ON n.layer = coalesce(o.layer, 'object')
      JOIN node_embeddings ne ON ne.node_id = n.id)
    SELECT count(*) AS best, sum(candidate = node_id) AS own FROM scored s
    WHERE score = (SELECT max(score) FROM scored t WHERE t.observation = s.observation);
  )");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["best"], 24) << "every detection of the example's six frames, once";
  EXPECT_EQ(rows[0]["own"], rows[0]["best"]);
}

TEST_F(ExtensionTest, NodeEmbeddingsAreUnitVectorsAndLabelsCompare) {
  const json rows = query(R"(
    SELECT n.label, cosine(ne.vector, ne.vector) AS self, length(ne.vector) / 4 AS dim,
           label_similarity(n.label, 'table') AS like_table,
           json_extract(lsf_components(n.label, 'unknown', n.material, NULL,
                                       'table', 'unknown', 'wood', NULL), '$.colour.state')
               AS colour_state
    FROM nodes n JOIN node_embeddings ne ON ne.node_id = n.id ORDER BY n.id;
  )");
  ASSERT_EQ(rows.size(), 6u) << rows.dump();
  for (const json& row : rows) {
    EXPECT_NEAR(row["self"].get<double>(), 1.0, 1e-6) << row.dump();
    EXPECT_EQ(row["dim"], 384);
    EXPECT_EQ(row["colour_state"], "missing");
    if (row["label"] == "table") {
      EXPECT_EQ(row["like_table"], 1.0);
    } else {
      EXPECT_LT(row["like_table"].get<double>(), 0.5) << row.dump();
    }
  }
}

}  // namespace
}  // namespace lost3dsg
