// fuzz/ingest_fuzz.cpp: libFuzzer target for the ingest (ingest/ and the engine under it). An input
// is a piece of a JSON Lines stream, applied line by line to a new database as `lost3dsg ingest`
// applies a file. Properties checked on every input (ingest/ingest.h, docs/ingest-format.md):
// no crash, hang or sanitizer report; no exception leaves the per-line boundary; every line is
// blank, applied, a duplicate, unchanged or one dead letter (the counts add up, one revision per
// applied line); and the checks of `lost3dsg check` find the file sound.
// Built with sanitizers by tests/fuzz_ingest.sh (ctest fuzz_ingest), which runs it; by hand:
// docs/ingest-format.md, "Fuzzing".
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/embedding/minilm.h"
#include "engine/embedding/sentence_encoder.h"
#include "engine/store/integrity.h"
#include "engine/store/store.h"
#include "engine/tracking/scene_update.h"
#include "engine/tracking/similarity_models.h"
#include "ingest/ingest.h"
#include "ingest/line_splitter.h"

namespace {

using namespace lost3dsg;
namespace fs = std::filesystem;

[[noreturn]] void broken(const std::string& what) {
  std::fprintf(stderr, "ingest_fuzz: %s\n", what.c_str());
  std::abort();
}

//! The sentence model for fuzzing: MiniLM's own tokenizer, then its token ids hashed into a
//! vector. The transformer's arithmetic, the same for any text, would take most of each run (a
//! few inputs a second under the sanitizers); what text reaches the model and the store does not.
class TokenHashEncoder final : public SentenceEncoder {
 public:
  TokenHashEncoder() : minilm_(MiniLm::load()) {}
  const std::string& model_id() const override { return id_; }
  int dimension() const override { return kDimension; }
  std::vector<std::vector<float>> embed(std::span<const std::string> texts) override {
    std::vector<std::vector<float>> vectors;
    for (const std::string& text : texts) {
      std::vector<float> vector(kDimension);
      for (const std::int32_t id : minilm_->tokenizer().encode(text)) vector[id % kDimension] += 1;
      l2_normalise(vector);
      vectors.push_back(std::move(vector));
    }
    return vectors;
  }

 private:
  static constexpr int kDimension = 384;
  std::unique_ptr<MiniLm> minilm_;
  std::string id_ = "fuzz-token-hash";
};

//! What every input shares: the models (loaded once), the stream's folder (holding a 4 x 3 depth
//! PNG, depth.png, for frames that name one), and a new database's file, copied for each input
//! so that no input sees another's scene. Counts the inputs and lines that ran.
struct Fixture {
  TokenHashEncoder sentences;
  SimilarityModels models{SimilarityModels::load_default().lexicon(), &sentences};
  fs::path dir = fs::temp_directory_path() / ("lost3dsg-ingest-fuzz-" + std::to_string(getpid()));
  fs::path empty = dir / "empty.db";
  fs::path db = dir / "scene.db";

  std::int64_t inputs = 0, lines = 0;

  Fixture() {
    fs::create_directories(dir);
    fs::copy_file(LOST3DSG_FUZZ_DEPTH_PNG, dir / "depth.png", fs::copy_options::overwrite_existing);
    Store::open(empty, OpenMode::kCreate);
  }
  //! Also appends "INPUTS LINES" to the file LOST3DSG_FUZZ_TALLY names, if set: the children
  //! of libFuzzer's -fork mode print into logs it deletes.
  ~Fixture() {
    std::fprintf(stderr, "ingest_fuzz: %lld inputs, %lld lines\n", static_cast<long long>(inputs),
                 static_cast<long long>(lines));
    if (const char* tally = std::getenv("LOST3DSG_FUZZ_TALLY")) {
      if (std::FILE* file = std::fopen(tally, "a")) {
        std::fprintf(file, "%lld %lld\n", static_cast<long long>(inputs),
                     static_cast<long long>(lines));
        std::fclose(file);
      }
    }
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }
};

Fixture& fixture() {
  static Fixture shared;
  return shared;
}

bool blank(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line.find_first_not_of(" \t") == std::string_view::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  Fixture& shared = fixture();
  for (const char* suffix : {"-wal", "-shm"}) fs::remove(shared.db.string() + suffix);
  fs::copy_file(shared.empty, shared.db, fs::copy_options::overwrite_existing);

  Store store = Store::open(shared.db, OpenMode::kExisting);
  SceneUpdater updater(store, UpdateConfig::builtin("default"), shared.models);
  StreamIngester ingester(store, updater, {.input_name = "fuzz", .base_dir = shared.dir}, {});
  LineSplitter splitter(kMaxLineBytes);
  std::int64_t line_no = 0, blanks = 0;
  const LineSplitter::OnLine on_line = [&](std::string_view text, std::size_t length) {
    if (length <= kMaxLineBytes && blank(text)) ++blanks;
    ingester.consume(text, length, ++line_no);
  };
  try {
    splitter.feed(bytes, on_line);
    splitter.finish(on_line);
  } catch (const std::exception& error) {
    broken(std::string("an exception left the per-line boundary: ") + error.what());
  }

  ++shared.inputs;
  shared.lines += line_no;
  const IngestSummary& summary = ingester.summary();
  const std::int64_t accounted =
      blanks + summary.applied + summary.duplicates + summary.unchanged + summary.rejected;
  if (summary.lines != line_no || accounted != line_no)
    broken("lines unaccounted for: " + std::to_string(line_no) + " lines, " +
           std::to_string(accounted) + " accounted");
  if (static_cast<std::int64_t>(store.dead_letters().size()) != summary.rejected)
    broken("rejected " + std::to_string(summary.rejected) + " lines but stored " +
           std::to_string(store.dead_letters().size()) + " dead letters");
  if (store.head_revision() != summary.applied)
    broken(std::to_string(summary.applied) + " lines applied but the head is revision " +
           std::to_string(store.head_revision()));
  for (const IntegrityProblem& problem : check_integrity(store))
    broken("check " + problem.check + ": " + problem.detail);
  return 0;
}
