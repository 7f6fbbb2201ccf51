// tests/store/embedding_cache_test.cpp: CachedEncoder embeds each text once per database and
// keeps the vectors of different models apart.
#include "engine/store/embedding_cache.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/store/store.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::TempDir;

// A model that counts what it is asked to embed; the vector of a text is a function of the text
// and of `seed`, so that two models give two different vectors for the same text.
class CountingEncoder final : public SentenceEncoder {
 public:
  CountingEncoder(std::string id, float seed) : id_(std::move(id)), seed_(seed) {}
  const std::string& model_id() const override { return id_; }
  int dimension() const override { return 3; }
  std::vector<std::vector<float>> embed(std::span<const std::string> texts) override {
    ++calls;
    std::vector<std::vector<float>> vectors;
    for (const std::string& text : texts) {
      asked.push_back(text);
      vectors.push_back({seed_, static_cast<float>(text.size()), 1.0f});
    }
    return vectors;
  }

  int calls = 0;
  std::vector<std::string> asked;  //!< every text of every call, in order

 private:
  std::string id_;
  float seed_;
};

std::vector<float> embed_one(SentenceEncoder& encoder, const std::string& text) {
  std::vector<std::string> texts = {text};
  return encoder.embed(texts).at(0);
}

std::int64_t cached_rows(Store& store) {
  auto count = store.db().prepare("SELECT count(*) FROM embeddings");
  count.step();
  return count.column_int(0);
}

TEST(EmbeddingCache, ATextEmbeddedTwiceCallsTheModelOnce) {
  TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  CountingEncoder model("fake-a", 1);
  CachedEncoder cached(store, model);
  const std::vector<float> first = embed_one(cached, "red ceramic mug");
  const std::vector<float> second = embed_one(cached, "red ceramic mug");
  EXPECT_EQ(first, second);
  EXPECT_EQ(model.calls, 1);
  EXPECT_THAT(model.asked, ElementsAre("red ceramic mug"));
  EXPECT_EQ(cached.model_texts(), 1);
  EXPECT_EQ(cached_rows(store), 1);
  EXPECT_EQ(cached.model_id(), "fake-a");
  EXPECT_EQ(cached.dimension(), 3);
}

TEST(EmbeddingCache, TwoModelsNeverShareVectors) {
  TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  CountingEncoder model_a("fake-a", 1);
  CountingEncoder model_b("fake-b", 2);
  CachedEncoder cached_a(store, model_a);
  CachedEncoder cached_b(store, model_b);
  const std::vector<float> a = embed_one(cached_a, "yellow banana");
  const std::vector<float> b = embed_one(cached_b, "yellow banana");
  EXPECT_EQ(model_b.calls, 1) << "model b must embed the text itself, not reuse a's vector";
  EXPECT_EQ(a, (std::vector<float>{1, 13, 1}));
  EXPECT_EQ(b, (std::vector<float>{2, 13, 1}));
  EXPECT_EQ(embed_one(cached_a, "yellow banana"), a);
  EXPECT_EQ(embed_one(cached_b, "yellow banana"), b);
  EXPECT_EQ(model_a.calls + model_b.calls, 2);
  EXPECT_EQ(cached_rows(store), 2);
}

TEST(EmbeddingCache, SurvivesReopeningTheDatabase) {
  TempDir dir;
  CountingEncoder model("fake-a", 1);
  std::vector<float> before;
  {
    Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
    CachedEncoder cached(store, model);
    before = embed_one(cached, "blue plastic bucket");
  }
  Store store = Store::open(dir / "scene.db", OpenMode::kExisting);
  CountingEncoder fresh("fake-a", 99);  // same model id: a new process with the same model
  CachedEncoder cached(store, fresh);
  EXPECT_EQ(embed_one(cached, "blue plastic bucket"), before);
  EXPECT_EQ(fresh.calls, 0);
}

TEST(EmbeddingCache, ABatchWithDuplicatesEmbedsEachNewTextOnceInOrder) {
  TempDir dir;
  Store store = Store::open(dir / "scene.db", OpenMode::kCreate);
  CountingEncoder model("fake-a", 1);
  CachedEncoder cached(store, model);
  embed_one(cached, "bb");  // cached before the batch
  model.asked.clear();
  const std::vector<std::string> texts = {"a", "bb", "a", "", "ccc", "", "bb"};
  const std::vector<std::vector<float>> vectors = cached.embed(texts);
  ASSERT_EQ(vectors.size(), texts.size());
  for (std::size_t i = 0; i < texts.size(); ++i) {
    EXPECT_EQ(vectors[i], (std::vector<float>{1, static_cast<float>(texts[i].size()), 1}))
        << "text " << i << " \"" << texts[i] << "\"";
  }
  EXPECT_EQ(model.calls, 2) << "one call for the earlier text, one for the whole batch";
  EXPECT_THAT(model.asked, ::testing::UnorderedElementsAre("a", "", "ccc"));
  EXPECT_EQ(cached.model_texts(), 4);
  EXPECT_EQ(cached_rows(store), 4);
}

TEST(EmbeddingCache, BlobsRoundTripAndARaggedBlobIsRefused) {
  const std::vector<float> vector = {0.5f, -1.25f, 3e-8f};
  EXPECT_EQ(from_blob(to_blob(vector)), vector);
  EXPECT_EQ(to_blob(vector).size(), 12u);
  std::vector<std::byte> ragged(7);
  try {
    from_blob(ragged);
    FAIL() << "a 7-byte BLOB must be refused";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("7 bytes"));
  }
}

}  // namespace
}  // namespace lost3dsg
