// tests/similarity/sqlite_functions_test.cpp: the SQL functions on an in-memory database, and
// the same functions loaded as the extension liblost3dsg.so.
#include "engine/similarity/sqlite_functions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/similarity/word_vectors.h"

namespace lost3dsg {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class Db {
 public:
  Db() { EXPECT_EQ(sqlite3_open(":memory:", &db_), SQLITE_OK); }
  ~Db() { sqlite3_close(db_); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  sqlite3* get() const { return db_; }

  //! The first column of the first row: a number, NULL or no row (nullopt), or text; errors as
  //! exceptions.
  using Value = std::variant<std::optional<double>, std::string>;
  Value query(const std::string& sql, const std::vector<std::vector<float>>& blobs = {}) const {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &statement, nullptr) != SQLITE_OK) {
      throw std::runtime_error(sqlite3_errmsg(db_));
    }
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      sqlite3_bind_blob(statement, static_cast<int>(i + 1), blobs[i].data(),
                        static_cast<int>(blobs[i].size() * sizeof(float)), SQLITE_TRANSIENT);
    }
    const int rc = sqlite3_step(statement);
    if (rc == SQLITE_DONE) {  // a statement without rows
      sqlite3_finalize(statement);
      return std::optional<double>();
    }
    if (rc != SQLITE_ROW) {
      const std::string message = sqlite3_errmsg(db_);
      sqlite3_finalize(statement);
      throw std::runtime_error(message);
    }
    Value value;
    switch (sqlite3_column_type(statement, 0)) {
      case SQLITE_NULL:
        value = std::optional<double>();
        break;
      case SQLITE_TEXT:
        value = std::string(reinterpret_cast<const char*>(sqlite3_column_text(statement, 0)));
        break;
      default:
        value = std::optional<double>(sqlite3_column_double(statement, 0));
    }
    sqlite3_finalize(statement);
    return value;
  }
  std::optional<double> number(const std::string& sql,
                               const std::vector<std::vector<float>>& blobs = {}) const {
    return std::get<std::optional<double>>(query(sql, blobs));
  }
  std::string text(const std::string& sql,
                   const std::vector<std::vector<float>>& blobs = {}) const {
    return std::get<std::string>(query(sql, blobs));
  }
  std::string error(const std::string& sql,
                    const std::vector<std::vector<float>>& blobs = {}) const {
    try {
      query(sql, blobs);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }

 private:
  sqlite3* db_ = nullptr;
};

// Four-dimensional toy vectors, so the tests need no model file.
class SqliteFunctionsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path file =
        fs::temp_directory_path() / ("lost3dsg-sql-" + std::to_string(::getpid()) + ".txt");
    std::ofstream(file) << "mug 1 0 0 0\ncup 0.6 0.8 0 0\nhammer 0 0 1 0\nwood 0 0 0 1\n"
                           "timber 0 0 0.6 0.8\nunknown 1 1 1 1\nfuchsia-ish 0 1 0 0\n";
    vectors_ = new WordVectors(WordVectors::load(file));
    fs::remove(file);
  }
  static void TearDownTestSuite() { delete vectors_; }

  static SimilarityContext context(LsfOptions options) {
    options.lexical_knowledge = false;  // exact numbers from the toy vectors
    return {vectors_, nullptr, options};
  }
  static inline WordVectors* vectors_ = nullptr;
};

TEST_F(SqliteFunctionsTest, ComponentFunctionsMatchTheLsfComponents) {
  Db db;
  register_similarity_functions(db.get(), context(LsfOptions::ours()));
  EXPECT_NEAR(*db.number("SELECT label_similarity('mug', 'cup')"), 0.6, 1e-6);
  EXPECT_DOUBLE_EQ(*db.number("SELECT label_similarity('mug', 'hammer')"), 0.0);
  EXPECT_DOUBLE_EQ(*db.number("SELECT label_similarity('Mug', 'mug ')"), 1.0);
  EXPECT_NEAR(*db.number("SELECT material_similarity('wood', 'timber')"), 0.8, 1e-6);
  EXPECT_GT(*db.number("SELECT colour_similarity('red', 'crimson')"),
            *db.number("SELECT colour_similarity('red', 'blue')"));
  EXPECT_NEAR(*db.number("SELECT colour_similarity('red', 'blue')"),
              1 - std::sqrt(2.0) / std::sqrt(3.0), 1e-12);
  // Dropped out: NULL, never 0 or 1.
  EXPECT_FALSE(db.number("SELECT label_similarity('unknown', 'unknown')"));
  EXPECT_FALSE(db.number("SELECT label_similarity(NULL, 'mug')"));
  EXPECT_FALSE(db.number("SELECT label_similarity('zorbex', 'mug')"));
  EXPECT_FALSE(db.number("SELECT colour_similarity('unknown', 'red')"));
  EXPECT_FALSE(db.number("SELECT colour_similarity('blorf', 'red')"));
}

TEST_F(SqliteFunctionsTest, CosineOfFloat32Blobs) {
  Db db;
  register_similarity_functions(db.get(), context(LsfOptions::ours()));
  EXPECT_NEAR(*db.number("SELECT cosine(?, ?)", {{1, 0, 0}, {1, 1, 0}}), std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(*db.number("SELECT cosine(?, ?)", {{1, 0}, {-2, 0}}), -1.0, 1e-12);
  EXPECT_FALSE(db.number("SELECT cosine(NULL, ?)", {{1, 0}}));
  EXPECT_FALSE(db.number("SELECT cosine(?, ?)", {{0, 0}, {1, 0}}));
  EXPECT_FALSE(db.number("SELECT cosine(x'', x'')"));
  EXPECT_THAT(db.error("SELECT cosine(?, ?)", {{1, 0, 0}, {1, 0}}), HasSubstr("3 and 2"));
  EXPECT_THAT(db.error("SELECT cosine(x'000000', x'000000')"), HasSubstr("multiple of 4"));
  EXPECT_THAT(db.error("SELECT cosine('text', 'text')"), HasSubstr("BLOB"));
}

TEST_F(SqliteFunctionsTest, LsfAndItsComponentsAsJson) {
  Db db;
  register_similarity_functions(db.get(), context(LsfOptions::ours()));
  const std::vector<std::vector<float>> descriptions = {{1, 0}, {0.6f, 0.8f}};
  const double total =
      *db.number("SELECT lsf('mug', 'red', 'wood', ?1, 'cup', 'red', 'unknown', ?2)", descriptions);
  EXPECT_NEAR(total, (0.15 * 0.6 + 0.30 * 1 + 0.40 * 0.6) / 0.85, 1e-6);

  const nlohmann::json components = nlohmann::json::parse(
      db.text("SELECT lsf_components('mug', 'red', 'wood', ?1, 'cup', 'red', 'unknown', ?2)",
              descriptions));
  EXPECT_NEAR(components["total"].get<double>(), total, 1e-12);
  EXPECT_TRUE(components["material"]["similarity"].is_null());
  EXPECT_EQ(components["material"]["state"], "missing");
  EXPECT_EQ(components["dropped"], nlohmann::json::array({"material"}));
  EXPECT_NEAR(components["label"]["similarity"].get<double>(), 0.6, 1e-6);
  EXPECT_NEAR(components["colour"]["weight"].get<double>(), 0.30 / 0.85, 1e-12);
  EXPECT_DOUBLE_EQ(components["weights"]["description"].get<double>(), 0.40);

  EXPECT_FALSE(
      db.number("SELECT lsf('unknown', 'unknown', 'unknown', NULL, "
                "'unknown', NULL, '', NULL)"));
  EXPECT_TRUE(
      nlohmann::json::parse(db.text("SELECT lsf_components('unknown', 'unknown', 'unknown',"
                                    " NULL, 'unknown', NULL, '', NULL)"))["total"]
          .is_null());
  EXPECT_THAT(db.error("SELECT lsf('mug', 'red', 'wood', ?1, 'cup', 'red', 'wood', ?2)",
                       {{1, 0}, {1, 0, 0}}),
              HasSubstr("different models"));
}

TEST_F(SqliteFunctionsTest, PaperProfileMatchesUnknownWithUnknown) {
  Db db;
  register_similarity_functions(db.get(), context(LsfOptions::paper()));
  EXPECT_NEAR(*db.number("SELECT lsf('unknown', 'unknown', 'unknown', NULL, "
                         "'unknown', 'unknown', 'unknown', NULL)"),
              0.15 + 0.30 + 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(*db.number("SELECT label_similarity('zorbex', 'mug')"), 0.0);
}

TEST_F(SqliteFunctionsTest, FunctionsAreDeterministicSoTheyMayBeIndexed) {
  Db db;
  register_similarity_functions(db.get(), context(LsfOptions::ours()));
  EXPECT_EQ(db.error("CREATE TABLE t (a TEXT, b TEXT)"), "");
  EXPECT_EQ(db.error("CREATE INDEX t_colour ON t (colour_similarity(a, b))"), "");
  EXPECT_EQ(db.error("INSERT INTO t VALUES ('red', 'crimson'), ('red', 'blue')"), "");
  EXPECT_EQ(db.text("SELECT b FROM t ORDER BY colour_similarity(a, b) DESC"), "crimson");
}

TEST_F(SqliteFunctionsTest, ManyCallsReuseTheCache) {
  Db db;
  register_similarity_functions(db.get(), context(LsfOptions::ours()));
  EXPECT_EQ(db.error("CREATE TABLE words (w TEXT)"), "");
  EXPECT_EQ(
      db.error("WITH RECURSIVE n(i) AS (SELECT 0 UNION ALL SELECT i + 1 FROM n WHERE i < 9999)"
               " INSERT INTO words SELECT 'w' || i FROM n"),
      "");
  // 10,000 distinct out-of-vocabulary words: the cache is bounded and results stay right.
  EXPECT_DOUBLE_EQ(
      *db.number("SELECT count(*) FROM words WHERE label_similarity(w, 'mug') IS NULL"), 10000);
  EXPECT_NEAR(*db.number("SELECT label_similarity('mug', 'cup')"), 0.6, 1e-6);
}

// The extension next to the test binaries' folder (build/liblost3dsg.so), or $LOST3DSG_EXTENSION.
fs::path extension_path() {
  if (const char* env = std::getenv("LOST3DSG_EXTENSION"); env != nullptr && *env != '\0') {
    return env;
  }
  return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "liblost3dsg.so";
}

std::string load_extension(sqlite3* db, const char* entry_point) {
  EXPECT_EQ(sqlite3_db_config(db, SQLITE_DBCONFIG_ENABLE_LOAD_EXTENSION, 1, nullptr), SQLITE_OK);
  char* message = nullptr;
  const std::string file = extension_path().replace_extension().string();  // as `.load` takes it
  if (sqlite3_load_extension(db, file.c_str(), entry_point, &message) == SQLITE_OK) return "";
  const std::string error = message != nullptr ? message : "failed";
  sqlite3_free(message);
  return error;
}

TEST(SqliteExtensionTest, LoadsWithTheDerivedAndTheNamedEntryPoint) {
  ASSERT_TRUE(fs::exists(extension_path()))
      << extension_path() << " not built: build the target lost3dsg_extension";
  for (const char* entry_point : {static_cast<const char*>(nullptr), "sqlite3_lost3dsg_init"}) {
    Db db;
    ASSERT_EQ(load_extension(db.get(), entry_point), "");
    Db core;
    register_similarity_functions(core.get(), SimilarityContext{});
    // Table colours need no word vectors: these work with or without the model installed.
    for (const char* sql : {"SELECT colour_similarity('red', 'crimson')",
                            "SELECT colour_similarity('Dark-Green', 'green')",
                            "SELECT colour_similarity('red and white', 'white/red')"}) {
      EXPECT_DOUBLE_EQ(*db.number(sql), *core.number(sql)) << sql;
    }
    EXPECT_NEAR(*db.number("SELECT cosine(?, ?)", {{1, 0}, {1, 1}}), std::sqrt(0.5), 1e-7);
    EXPECT_FALSE(db.number("SELECT lsf(NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL)"));
    if (fs::exists(WordVectors::default_path())) {
      const char* sql = "SELECT label_similarity('mug', 'cup')";
      EXPECT_DOUBLE_EQ(*db.number(sql), *core.number(sql));
      EXPECT_GT(*db.number(sql), *db.number("SELECT label_similarity('mug', 'hammer')"));
    } else {
      EXPECT_THAT(db.error("SELECT label_similarity('mug', 'cup')"), HasSubstr("run ./setup.sh"));
    }
  }
}

}  // namespace
}  // namespace lost3dsg
