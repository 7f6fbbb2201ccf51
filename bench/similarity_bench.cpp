// bench/similarity_bench.cpp: costs of the similarity module (Google Benchmark).
//   phrase look-up, one LSF on cached vectors, encoding texts, colour parsing, the lsf() SQL
//   function, and word-vector load time with the resident memory it costs.
// Needs the default word vectors (data_dir()/models/glove-6b-100d.w2v, from ./setup.sh); the
// benchmarks that use them are skipped with a message when they are absent.
#include <benchmark/benchmark.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "engine/similarity/colour.h"
#include "engine/similarity/lsf.h"
#include "engine/similarity/sqlite_functions.h"
#include "engine/similarity/word_vectors.h"
#include "engine/similarity/wordnet.h"

namespace lost3dsg {
namespace {

const WordVectors* vectors_or_skip(benchmark::State& state) {
  if (!std::filesystem::exists(WordVectors::default_path())) {
    state.SkipWithError(
        (WordVectors::default_path().string() + " missing: run ./setup.sh").c_str());
    return nullptr;
  }
  return &WordVectors::shared_default();
}

Lexicon lexicon_of(const WordVectors* vectors) { return {vectors, WordNet::shared_default()}; }

// Resident memory of this process in MB, by kind ("RssAnon": owned, "RssFile": mapped files).
double rss_mb(const std::string& field) {
  std::ifstream status("/proc/self/status");
  std::string key;
  double kb = 0;
  while (status >> key) {
    if (key == field + ":") {
      status >> kb;
      return kb / 1024;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0;
}

std::vector<float> random_unit(std::size_t dim, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<float> normal;
  std::vector<float> v(dim);
  double n = 0;
  for (float& x : v) {
    x = normal(random);
    n += x * x;
  }
  for (float& x : v) x = static_cast<float>(x / std::sqrt(n));
  return v;
}

//! Opening the default word vectors through their index (issue #17: at most 5 ms): two mappings
//! and the header checks, no table built.
void BM_OpenWordVectors(benchmark::State& state) {
  if (vectors_or_skip(state) == nullptr) return;
  for (auto _ : state) benchmark::DoNotOptimize(WordVectors::load_default());
}
BENCHMARK(BM_OpenWordVectors)->Unit(benchmark::kMillisecond);

void BM_FindWord(benchmark::State& state) {
  const WordVectors* vectors = vectors_or_skip(state);
  if (vectors == nullptr) return;
  for (auto _ : state) benchmark::DoNotOptimize(vectors->find_word("refrigerator"));
}
BENCHMARK(BM_FindWord);

void BM_PhraseOneWord(benchmark::State& state) {
  const WordVectors* vectors = vectors_or_skip(state);
  if (vectors == nullptr) return;
  for (auto _ : state) benchmark::DoNotOptimize(vectors->phrase("Mug"));
}
BENCHMARK(BM_PhraseOneWord);

void BM_PhraseTwoWordsMean(benchmark::State& state) {
  const WordVectors* vectors = vectors_or_skip(state);
  if (vectors == nullptr) return;
  for (auto _ : state) benchmark::DoNotOptimize(vectors->phrase("red coffee mug"));
}
BENCHMARK(BM_PhraseTwoWordsMean);

void BM_PhraseOutOfVocabulary(benchmark::State& state) {
  const WordVectors* vectors = vectors_or_skip(state);
  if (vectors == nullptr) return;
  for (auto _ : state) benchmark::DoNotOptimize(vectors->phrase("qwzx blorf"));
}
BENCHMARK(BM_PhraseOutOfVocabulary);

// One LSF evaluation on attributes encoded once, with 384-d description embeddings (MiniLM).
void lsf_cached(benchmark::State& state, const LsfOptions& options) {
  const WordVectors* vectors = vectors_or_skip(state);
  if (vectors == nullptr) return;
  const std::vector<float> da = random_unit(384, 1), db = random_unit(384, 2);
  const LsfAttributes a =
      encode_attributes("coffee mug", "dark red", "ceramic", da, lexicon_of(vectors));
  const LsfAttributes b =
      encode_attributes("cup", "crimson and white", "porcelain", db, lexicon_of(vectors));
  for (auto _ : state) benchmark::DoNotOptimize(lsf(a, b, options));
}
void BM_LsfCached(benchmark::State& state) { lsf_cached(state, LsfOptions::ours()); }
BENCHMARK(BM_LsfCached);
void BM_LsfCachedPaper(benchmark::State& state) { lsf_cached(state, LsfOptions::paper()); }
BENCHMARK(BM_LsfCachedPaper);
void BM_LsfCachedCiede2000(benchmark::State& state) {
  LsfOptions options;
  options.colour_metric = ColourMetric::ciede2000;
  lsf_cached(state, options);
}
BENCHMARK(BM_LsfCachedCiede2000);

void BM_EncodeAttributes(benchmark::State& state) {
  const WordVectors* vectors = vectors_or_skip(state);
  if (vectors == nullptr) return;
  const Lexicon lexicon = lexicon_of(vectors);
  for (auto _ : state) {
    benchmark::DoNotOptimize(encode_attributes("coffee mug", "dark red", "wooden", {}, lexicon));
  }
}
BENCHMARK(BM_EncodeAttributes);

void BM_ParseColour(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(parse_colour("light reddish brown and white"));
}
BENCHMARK(BM_ParseColour);

// lsf() through SQLite on constant texts: the UDF's argument handling and text cache.
void BM_SqlLsf(benchmark::State& state) {
  const WordVectors* vectors = vectors_or_skip(state);
  if (vectors == nullptr) return;
  sqlite3* db = nullptr;
  sqlite3_open(":memory:", &db);
  register_similarity_functions(db, SimilarityContext{vectors, nullptr, LsfOptions::ours()});
  sqlite3_stmt* statement = nullptr;
  sqlite3_prepare_v2(db,
                     "SELECT lsf('mug', 'red', 'ceramic', NULL, 'cup', 'crimson', 'porcelain', "
                     "NULL)",
                     -1, &statement, nullptr);
  for (auto _ : state) {
    sqlite3_step(statement);
    benchmark::DoNotOptimize(sqlite3_column_double(statement, 0));
    sqlite3_reset(statement);
  }
  sqlite3_finalize(statement);
  sqlite3_close(db);
}
BENCHMARK(BM_SqlLsf);

// Loading the default vectors (page cache warm after the first iteration), and what it costs in
// resident memory: mapped file pages (shared, reclaimable) vs owned memory.
void BM_WordVectorsLoad(benchmark::State& state) {
  if (vectors_or_skip(state) == nullptr) return;
  const double anon_before = rss_mb("RssAnon"), file_before = rss_mb("RssFile");
  double anon_delta = 0, file_delta = 0;
  for (auto _ : state) {
    const WordVectors loaded = WordVectors::load(WordVectors::default_path());
    anon_delta = rss_mb("RssAnon") - anon_before;
    file_delta = rss_mb("RssFile") - file_before;
    benchmark::DoNotOptimize(loaded.size());
  }
  state.counters["owned_MB"] = anon_delta;
  state.counters["mapped_MB"] = file_delta;
}
BENCHMARK(BM_WordVectorsLoad)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
}  // namespace lost3dsg

BENCHMARK_MAIN();
