// tests/embedding/minilm_test.cpp: MiniLM tokenizer, forward pass, model file and converter.
#include "engine/embedding/minilm.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numeric>

#include "engine/embedding/onnx_weights.h"

namespace lost3dsg {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

struct Reference {
  std::string text;
  std::vector<int32_t> token_ids;
  std::vector<float> embedding;
};

std::vector<Reference> read_references() {
  const fs::path file = fs::path(LOST3DSG_SHARED_DIR) / "testdata" / "minilm-q4-reference.jsonl";
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::vector<Reference> references;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    references.push_back({j.at("text"), j.at("token_ids"), j.at("embedding")});
  }
  return references;
}

double cosine(const std::vector<float>& a, const std::vector<float>& b) {
  double dot = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    dot += static_cast<double>(a[i]) * b[i];
    aa += static_cast<double>(a[i]) * a[i];
    bb += static_cast<double>(b[i]) * b[i];
  }
  return dot / std::sqrt(aa * bb);
}

double norm(const std::vector<float>& v) {
  return std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0));
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& file, std::string_view bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string load_error(const fs::path& file) {
  try {
    MiniLm::load(file);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

// One model for the whole suite: the installed file if there is one, else a conversion of the
// downloaded ONNX folder into a temporary folder; the suite is skipped if neither exists.
class MiniLmTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = fs::temp_directory_path() / ("lost3dsg-minilm-test-" + std::to_string(::getpid()));
    fs::create_directories(scratch_);
    if (!fs::is_directory(default_minilm_onnx_dir())) {
      skip_reason_ = "the ONNX model is not downloaded (" + default_minilm_onnx_dir().string() +
                     "): run ./setup.sh";
      return;
    }
    model_file_ = default_minilm_model_file();
    try {
      if (!fs::exists(model_file_)) {
        model_file_ = scratch_ / "all-MiniLM-L6-v2-q4.lmm";
        convert_minilm_onnx(default_minilm_onnx_dir(), model_file_);
      }
      model_ = MiniLm::load(model_file_);
    } catch (const std::exception& e) {
      setup_error_ = e.what();  // a stale or broken installed model fails every test
    }
  }
  static void TearDownTestSuite() {
    model_.reset();
    fs::remove_all(scratch_);
  }
  void SetUp() override {
    if (!skip_reason_.empty()) GTEST_SKIP() << skip_reason_;
    ASSERT_TRUE(setup_error_.empty()) << setup_error_;
  }

  static std::vector<float> embed_one(const std::string& text) {
    return model_->embed(std::vector<std::string>{text}).at(0);
  }

  static inline fs::path scratch_;
  static inline fs::path model_file_;
  static inline std::string skip_reason_;
  static inline std::string setup_error_;
  static inline std::unique_ptr<MiniLm> model_;
};

TEST_F(MiniLmTest, MatchesAllReferenceTokenIdsAndVectors) {
  const std::vector<Reference> references = read_references();
  ASSERT_EQ(references.size(), 26u);
  std::vector<std::string> texts;
  for (const Reference& r : references) texts.push_back(r.text);
  const auto vectors = model_->embed(texts);  // one batch: all 26 texts in one call
  ASSERT_EQ(vectors.size(), references.size());
  for (size_t i = 0; i < references.size(); ++i) {
    SCOPED_TRACE(references[i].text);
    EXPECT_EQ(model_->tokenizer().encode(references[i].text), references[i].token_ids);
    ASSERT_EQ(vectors[i].size(), 384u);
    EXPECT_GE(cosine(vectors[i], references[i].embedding), 0.999);
    EXPECT_NEAR(norm(vectors[i]), 1.0, 1e-5);
  }
  EXPECT_EQ(model_->model_id(), "minilm-l6-v2-q4");
  EXPECT_EQ(model_->dimension(), 384);
}

TEST_F(MiniLmTest, BatchGivesTheSameVectorsAsOneByOne) {
  const std::vector<std::string> texts = {"a red ceramic coffee mug", "", "banana",
                                          "roll of grey duct tape, partly used"};
  const auto batch = model_->embed(texts);
  for (size_t i = 0; i < texts.size(); ++i) {
    const auto single = embed_one(texts[i]);
    for (size_t d = 0; d < single.size(); ++d) EXPECT_NEAR(batch[i][d], single[d], 1e-5);
  }
  EXPECT_TRUE(model_->embed(std::vector<std::string>{}).empty());
}

TEST_F(MiniLmTest, LongTextIsTruncatedTo512Tokens) {
  std::string kept, longer;
  for (int i = 0; i < 510; ++i) kept += "apple ";
  longer = kept;
  for (int i = 0; i < 300; ++i) longer += "banana ";
  const auto ids = model_->tokenizer().encode(longer);
  ASSERT_EQ(ids.size(), 512u);
  EXPECT_EQ(ids.front(), 101);
  EXPECT_EQ(ids.back(), 102);
  // Everything after the 510th piece is dropped, so the bananas cannot change the vector.
  const auto vectors = model_->embed(std::vector<std::string>{longer, kept});
  EXPECT_GE(cosine(vectors[0], vectors[1]), 0.99999);
  EXPECT_NEAR(norm(vectors[0]), 1.0, 1e-5);
}

TEST_F(MiniLmTest, EmptyAndWhitespaceTextsAreOnlySpecialTokens) {
  EXPECT_THAT(model_->tokenizer().encode(""), ElementsAre(101, 102));
  EXPECT_THAT(model_->tokenizer().encode(" \t\n\r\x01"), ElementsAre(101, 102));
  const auto vector = embed_one("");
  EXPECT_NEAR(norm(vector), 1.0, 1e-5);
  EXPECT_GE(cosine(vector, embed_one(" \t ")), 0.99999);
}

TEST_F(MiniLmTest, InvalidUtf8BytesAreDroppedLikeReplacementCharacters) {
  const WordPieceTokenizer& tokenizer = model_->tokenizer();
  // A Latin-1 e-acute, a lone continuation byte, an overlong slash, a UTF-16 surrogate, a code
  // point above U+10FFFF and a sequence cut short at the end.
  EXPECT_EQ(tokenizer.encode("caf\xE9 au lait"), tokenizer.encode("caf au lait"));
  EXPECT_EQ(tokenizer.encode("mu\x80g"), tokenizer.encode("mug"));
  EXPECT_EQ(tokenizer.encode("a\xC0\xAF"
                             "b"),
            tokenizer.encode("ab"));
  EXPECT_EQ(tokenizer.encode("x\xED\xA0\x80y"), tokenizer.encode("xy"));
  EXPECT_EQ(tokenizer.encode("x\xF4\x90\x80\x80y"), tokenizer.encode("xy"));
  EXPECT_EQ(tokenizer.encode("mug\xE2\x82"), tokenizer.encode("mug"));
  EXPECT_EQ(tokenizer.encode("mug \xEF\xBF\xBD"), tokenizer.encode("mug"));  // literal U+FFFD
  std::string every_byte;
  for (int b = 0; b < 256; ++b) every_byte += static_cast<char>(b);
  const auto vector = embed_one(every_byte + every_byte);
  for (float x : vector) ASSERT_TRUE(std::isfinite(x));
  EXPECT_NEAR(norm(vector), 1.0, 1e-5);
}

TEST_F(MiniLmTest, NonEnglishTextIsNormalisedLikeBert) {
  EXPECT_THAT(WordPieceTokenizer::basic_tokenize("Ärger über ÖL, Straße; ŁÓDŹ"),
              ElementsAre("arger", "uber", "ol", ",", "straße", ";", "łodz"));
  EXPECT_THAT(WordPieceTokenizer::basic_tokenize("ΣΊΣΥΦΟΣ Москва Йошкар-Ола"),
              ElementsAre("σισυφοσ", "москва", "иошкар", "-", "ола"));
  // CJK ideographs are words of their own; Hangul syllables decompose into jamo.
  EXPECT_THAT(WordPieceTokenizer::basic_tokenize("我爱北京。"),
              ElementsAre("我", "爱", "北", "京", "。"));
  EXPECT_THAT(WordPieceTokenizer::basic_tokenize("한"), ElementsAre("\u1112\u1161\u11AB"));
  // Non-breaking and ideographic spaces separate words; zero-width and bidi marks vanish.
  EXPECT_THAT(WordPieceTokenizer::basic_tokenize("red\u00A0mug\u3000cup\u200Bs\u202E"),
              ElementsAre("red", "mug", "cups"));
  // One id per ideograph; one the vocabulary lacks (爱) is [UNK] alone.
  const WordPieceTokenizer& tokenizer = model_->tokenizer();
  const auto ids = tokenizer.encode("我爱北京");
  ASSERT_EQ(ids.size(), 6u);
  EXPECT_EQ(std::count(ids.begin(), ids.end(), tokenizer.unk_id()), 1);
  EXPECT_EQ(ids[2], tokenizer.unk_id());
  const auto vectors = model_->embed(std::vector<std::string>{
      "Eine rote Kaffeetasse aus Keramik", "一个红色的陶瓷咖啡杯", "Красная керамическая кружка"});
  for (const auto& v : vectors) EXPECT_NEAR(norm(v), 1.0, 1e-5);
}

TEST_F(MiniLmTest, WordsWithoutCoverOrTooLongBecomeOneUnknown) {
  const WordPieceTokenizer& tokenizer = model_->tokenizer();
  EXPECT_THAT(tokenizer.encode("\u2603"), ElementsAre(101, 100, 102));  // a snowman: no piece
  EXPECT_THAT(tokenizer.encode(std::string(101, 'a')), ElementsAre(101, 100, 102));
  EXPECT_GT(tokenizer.encode(std::string(100, 'a')).size(), 3u);
}

TEST_F(MiniLmTest, MissingFileIsRefusedWithHowToCreateIt) {
  const fs::path missing = scratch_ / "nowhere" / "model.lmm";
  EXPECT_THAT(load_error(missing), AllOf(HasSubstr(missing.string()), HasSubstr("setup.sh"),
                                         HasSubstr("lost3dsg models convert")));
}

TEST_F(MiniLmTest, TruncatedGarbageAndDamagedFilesAreRefusedNamingTheFile) {
  const std::string good = read_bytes(model_file_);
  const fs::path bad = scratch_ / "bad.lmm";

  write_bytes(bad, std::string_view(good).substr(0, good.size() / 2));
  EXPECT_THAT(load_error(bad),
              AllOf(HasSubstr(bad.string()), HasSubstr("truncated"), HasSubstr("setup.sh")));
  write_bytes(bad, std::string_view(good).substr(0, 100));
  EXPECT_THAT(load_error(bad), AllOf(HasSubstr(bad.string()), HasSubstr("truncated")));
  write_bytes(bad, "");
  EXPECT_THAT(load_error(bad), HasSubstr(bad.string()));

  std::string garbage(1 << 16, '\0');
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>(i * 7919 % 251);
  write_bytes(bad, garbage);
  EXPECT_THAT(load_error(bad), AllOf(HasSubstr(bad.string()), HasSubstr("not a lost3dsg")));

  std::string other_version = good;
  other_version[8] = 9;
  write_bytes(bad, other_version);
  EXPECT_THAT(load_error(bad), AllOf(HasSubstr(bad.string()), HasSubstr("version 9")));

  std::string damaged_vocab = good;
  damaged_vocab[good.find("[UNK]")] = '{';
  write_bytes(bad, damaged_vocab);
  EXPECT_THAT(load_error(bad), AllOf(HasSubstr(bad.string()), HasSubstr("checksum")));

  std::string damaged_weights = good;
  damaged_weights[good.size() - 1000] ^= 0x55;
  write_bytes(bad, damaged_weights);
  EXPECT_NO_THROW(MiniLm::load(bad));  // load checks only the metadata; verify reads it all
  try {
    MiniLm::verify(bad);
    ADD_FAILURE() << "verify accepted damaged weights";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(bad.string()), HasSubstr("payload checksum")));
  }
}

TEST_F(MiniLmTest, ConverterRoundTripGivesTheSameModel) {
  const fs::path converted = scratch_ / "round-trip" / "model.lmm";
  convert_minilm_onnx(default_minilm_onnx_dir(), converted);
  EXPECT_FALSE(fs::exists(converted.string() + ".tmp"));
  EXPECT_NO_THROW(MiniLm::verify(converted));
  EXPECT_EQ(fs::file_size(converted) % 64, 0u);
  const auto reloaded = MiniLm::load(converted);
  const std::vector<std::string> texts = {"black gamepad with two analog sticks", "mug"};
  EXPECT_EQ(reloaded->embed(texts), model_->embed(texts));
  EXPECT_EQ(reloaded->tokenizer().vocab(), model_->tokenizer().vocab());
}

TEST_F(MiniLmTest, ConverterRefusesIncompleteOrDamagedOnnxFolders) {
  const fs::path source = default_minilm_onnx_dir();
  const fs::path copy = scratch_ / "onnx-copy";
  fs::create_directories(copy / "onnx");
  for (const char* name : {"config.json", "vocab.txt", "onnx/model_q4.onnx"}) {
    fs::copy_file(source / name, copy / name, fs::copy_options::overwrite_existing);
  }
  const std::string data = read_bytes(source / "onnx" / "model_q4.onnx_data");
  write_bytes(copy / "onnx" / "model_q4.onnx_data",
              std::string_view(data).substr(0, data.size() / 2));
  const auto convert_error = [&] {
    try {
      convert_minilm_onnx(copy, scratch_ / "never.lmm");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(convert_error(), AllOf(HasSubstr("model_q4.onnx_data"), HasSubstr("truncated")));
  EXPECT_FALSE(fs::exists(scratch_ / "never.lmm"));

  const std::string graph = read_bytes(source / "onnx" / "model_q4.onnx");
  write_bytes(copy / "onnx" / "model_q4.onnx", std::string_view(graph).substr(0, graph.size() - 9));
  EXPECT_THAT(convert_error(), AllOf(HasSubstr((copy / "onnx" / "model_q4.onnx").string()),
                                     HasSubstr("not a valid ONNX model")));
  write_bytes(copy / "onnx" / "model_q4.onnx", "this is not protobuf at all\n");
  EXPECT_THAT(convert_error(), AllOf(HasSubstr((copy / "onnx" / "model_q4.onnx").string()),
                                     HasSubstr("not a valid ONNX model")));

  fs::remove(copy / "vocab.txt");
  EXPECT_THAT(convert_error(), HasSubstr((copy / "vocab.txt").string()));
  fs::remove(copy / "config.json");
  EXPECT_THAT(convert_error(), HasSubstr((copy / "config.json").string()));
}

TEST_F(MiniLmTest, OnnxReaderListsNamedInitializersWithExternalData) {
  const OnnxWeights weights(default_minilm_onnx_dir() / "onnx" / "model_q4.onnx");
  EXPECT_EQ(weights.tensors().size(), 137u);
  const OnnxTensor& word = weights.get(".model.embeddings.word_embeddings.weight");
  EXPECT_THAT(word.dims, ElementsAre(30522, 384));
  EXPECT_EQ(word.data_type, static_cast<int32_t>(OnnxDataType::kFloat));
  ASSERT_TRUE(word.external.has_value());
  EXPECT_EQ(word.external->location, "model_q4.onnx_data");
  const OnnxTensor& q4 = weights.get("model.layers.5.mlp.fc2.MatMul.weight_Q4");
  EXPECT_THAT(q4.dims, ElementsAre(384, 48, 16));
  EXPECT_EQ(weights.bytes(q4).size(), 384u * 48 * 16);
  EXPECT_EQ(weights.find("no.such.tensor"), nullptr);
  EXPECT_THROW(weights.get("no.such.tensor"), std::runtime_error);
}

}  // namespace
}  // namespace lost3dsg
