// Golden files of the query language: tests/golden/query/*.test hold queries and their expected
// answers on a database ingested from the fixed stream tests/golden/query/stream.jsonl.
// Record format (DuckDB sqllogictest-like; records are separated by a blank line, '#' lines are
// comments):
//   query <text>     expected: the JSON answer (query/format.h to_json), one member per line
//   table <text>     expected: the table for people (to_table)
//   error <text>     expected: the message with its caret (format_error) of a refused query
// The line after the record's first line is "----", then the expected text.
// Every `query` answered at the head revision is also answered from node_versions
// (QueryOptions::force_versions) and must give the same JSON: both access paths agree.
// Regenerate after an intended change:  UPDATE_GOLDEN=1 ./query_golden_test   (then review the
// diff of tests/golden/query/ before committing it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "engine/store/store.h"
#include "engine/tracking/scene_update.h"
#include "ingest/ingest.h"
#include "query/executor.h"
#include "query/format.h"
#include "tests/support/test_support.h"

namespace lost3dsg::query {
namespace {

const std::filesystem::path kGoldenDir =
    std::filesystem::path(LOST3DSG_SOURCE_DIR) / "tests/golden/query";
//! "Now" of every golden query: 30 s after the stream's last frame (stamp 1765650100).
constexpr double kGoldenNow = 1765650130.0;

struct Record {
  std::string kind;  //!< query, table, error
  std::string text;
  std::string comments;  //!< '#' lines before the record, kept when rewriting
  std::string expected;
};

std::vector<Record> read_records(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<Record> records;
  std::string line, comments;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      comments += line + "\n";
      continue;
    }
    Record record;
    const std::size_t space = line.find(' ');
    record.kind = line.substr(0, space);
    record.text = space == std::string::npos ? "" : line.substr(space + 1);
    record.comments = std::move(comments);
    comments.clear();
    if (!std::getline(in, line) || line != "----")
      throw std::runtime_error(file.string() + ": expected ---- after '" + record.text + "'");
    while (std::getline(in, line) && !line.empty()) record.expected += line + "\n";
    records.push_back(std::move(record));
  }
  return records;
}

void write_records(const std::filesystem::path& file, const std::vector<Record>& records) {
  std::ofstream out(file);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& record = records[i];
    if (i > 0) out << "\n";
    out << record.comments << record.kind << " " << record.text << "\n----\n" << record.expected;
  }
}

//! The golden database, ingested once per test binary.
class GoldenDatabase {
 public:
  static Store& store() {
    static GoldenDatabase database;
    return *database.store_;
  }

 private:
  GoldenDatabase() {
    const std::filesystem::path db = dir_ / "golden.db";
    {
      Store writer = Store::open(db, OpenMode::kCreate);
      SceneUpdater updater(writer, UpdateConfig::builtin("default"));
      std::ifstream stream(kGoldenDir / "stream.jsonl");
      IngestOptions options;
      options.input_name = "stream.jsonl";
      const IngestSummary summary = ingest_stream(stream, writer, updater, options, {});
      if (summary.rejected != 0) throw std::runtime_error("golden stream has rejected lines");
    }
    store_ = std::make_unique<Store>(Store::open(db, OpenMode::kReadOnly));
  }
  testing::TempDir dir_;
  std::unique_ptr<Store> store_;
};

//! JSON for golden files: one member per line, arrays of scalars ([1.2, 0.3, 0.75]) on one line.
void golden_json(const nlohmann::json& value, int indent, std::string& out) {
  const auto scalar = [](const nlohmann::json& v) { return !v.is_object() && !v.is_array(); };
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  if (value.is_object() && !value.empty()) {
    out += "{\n";
    std::size_t i = 0;
    for (const auto& [key, member] : value.items()) {
      out += pad + nlohmann::json(key).dump() + ": ";
      golden_json(member, indent + 2, out);
      out += ++i < value.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (value.is_array() && !value.empty() &&
             !std::all_of(value.begin(), value.end(), scalar)) {
    out += "[\n";
    for (std::size_t i = 0; i < value.size(); ++i) {
      out += pad;
      golden_json(value[i], indent + 2, out);
      out += i + 1 < value.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else if (value.is_array()) {
    out += "[";
    for (std::size_t i = 0; i < value.size(); ++i) out += (i ? ", " : "") + value[i].dump();
    out += "]";
  } else {
    out += value.dump();
  }
}

std::string golden_json(const nlohmann::json& value) {
  std::string out;
  golden_json(value, 0, out);
  return out + "\n";
}

std::string answer(const Record& record, QueryEngine& engine) {
  QueryOptions options;
  options.now = kGoldenNow;
  try {
    const Answer result = engine.ask(record.text, options);
    if (record.kind == "table") return to_table(result);
    const std::string json = golden_json(to_json(result));
    if (record.kind == "query") {
      options.force_versions = true;
      const std::string from_versions = golden_json(to_json(engine.ask(record.text, options)));
      EXPECT_EQ(from_versions, json)
          << "node_versions and the head tables disagree on: " << record.text;
    }
    return record.kind == "error" ? "(no error)\n" + json : json;
  } catch (const QueryError& error) {
    return format_error(record.text, error);
  }
}

std::vector<std::string> golden_files() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(kGoldenDir))
    if (entry.path().extension() == ".test") files.push_back(entry.path().stem().string());
  std::sort(files.begin(), files.end());
  return files;
}

class QueryGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(QueryGolden, AnswersMatch) {
  const std::filesystem::path file = kGoldenDir / (GetParam() + ".test");
  std::vector<Record> records = read_records(file);
  ASSERT_FALSE(records.empty()) << file;
  LexicalScorer scorer;
  QueryEngine engine(GoldenDatabase::store(), scorer);
  const char* update = std::getenv("UPDATE_GOLDEN");
  const bool updating = update != nullptr && std::string(update) == "1";
  for (Record& record : records) {
    ASSERT_TRUE(record.kind == "query" || record.kind == "table" || record.kind == "error")
        << file << ": unknown record kind '" << record.kind << "'";
    const std::string actual = answer(record, engine);
    if (updating) {
      record.expected = actual;
    } else {
      EXPECT_EQ(actual, record.expected)
          << file.filename() << ": " << record.kind << " " << record.text;
    }
  }
  if (updating) write_records(file, records);
}

INSTANTIATE_TEST_SUITE_P(Files, QueryGolden, ::testing::ValuesIn(golden_files()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace lost3dsg::query
