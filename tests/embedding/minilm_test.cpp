// tests/embedding/minilm_test.cpp: MiniLM tokenizer, forward pass, model file and converter.
#include "engine/embedding/minilm.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>

#include "engine/embedding/onnx_weights.h"
#include "engine/embedding/q4_kernel.h"

namespace lost3dsg {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Sets an environment variable for the scope, then restores its previous value.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// The index of the first float whose bits differ, or -1 (sizes must match).
template <typename Floats>
long first_bit_difference(const Floats& a, const Floats& b) {
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof a[i]) != 0) return static_cast<long>(i);
  }
  return -1;
}

struct Reference {
  std::string text;
  std::vector<int32_t> token_ids;
  std::vector<float> embedding;
};

std::vector<Reference> read_references() {
  const fs::path file = fs::path(LOST3DSG_TEST_DATA_DIR) / "minilm-q4-reference.jsonl";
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

// ---- The 4-bit kernels, on synthetic matrices ----

// A 4-bit matrix in the file's tile layout, with its bias, and the plain reading of that layout.
struct TiledMatrix {
  int outputs, inputs;
  std::string tiles;
  std::vector<float> bias;

  Q4Matrix view() const { return {tiles.data(), bias.data(), outputs, inputs}; }
  const char* tile_block(int output, int block) const {
    return tiles.data() + (static_cast<size_t>(output / kQ4Tile) * (inputs / kQ4Block) + block) *
                              kQ4TileBlockBytes;
  }
  int nibble(int output, int input) const {
    const int pair = input % kQ4Block / 2, m = 2 * (output % kQ4Tile) + input % 2;
    const auto byte = static_cast<uint8_t>(
        tile_block(output, input / kQ4Block)[kQ4Tile * sizeof(float) + kQ4Tile * pair + m % 16]);
    return m < 16 ? byte & 0xF : byte >> 4;
  }
  float scale(int output, int block) const {
    float s;
    std::memcpy(&s, tile_block(output, block) + (output % kQ4Tile) * sizeof(float), sizeof s);
    return s;
  }
};

// Random scales in [0.001, 0.1]; nibbles random, or all `fixed_byte` if given.
TiledMatrix random_matrix(int outputs, int inputs, std::mt19937& rng,
                          std::optional<uint8_t> fixed_byte = std::nullopt) {
  TiledMatrix m{outputs, inputs,
                std::string(outputs / kQ4Tile * (inputs / kQ4Block) * kQ4TileBlockBytes, '\0'),
                std::vector<float>(outputs)};
  std::uniform_real_distribution<float> scale(0.001f, 0.1f), bias(-1.0f, 1.0f);
  for (size_t at = 0; at < m.tiles.size(); at += kQ4TileBlockBytes) {
    for (int j = 0; j < kQ4Tile; ++j) {
      const float s = scale(rng);
      std::memcpy(&m.tiles[at + j * sizeof(float)], &s, sizeof s);
    }
    for (size_t i = kQ4Tile * sizeof(float); i < kQ4TileBlockBytes; ++i) {
      m.tiles[at + i] = static_cast<char>(fixed_byte ? *fixed_byte : rng() & 0xFF);
    }
  }
  for (float& b : m.bias) b = bias(rng);
  return m;
}

// MatMulNBits as the kernels promise to compute it, one output at a time, in plain C++.
std::vector<float> reference_product(const QuantisedRows& a, const TiledMatrix& w) {
  const int blocks = w.inputs / kQ4Block;
  std::vector<float> y(static_cast<size_t>(a.rows) * w.outputs);
  for (int r = 0; r < a.rows; ++r) {
    for (int o = 0; o < w.outputs; ++o) {
      float sum = w.bias[o];
      for (int b = 0; b < blocks; ++b) {
        int32_t dot = 0;
        for (int i = b * kQ4Block; i < (b + 1) * kQ4Block; ++i) {
          dot += (w.nibble(o, i) - 8) * a.values[static_cast<size_t>(r) * w.inputs + i];
        }
        sum += static_cast<float>(dot) * (a.scales[r * blocks + b] * w.scale(o, b));
      }
      y[static_cast<size_t>(r) * w.outputs + o] = sum;
    }
  }
  return y;
}

// Activations with every kind of block: random, all zero, one outlier, all at +-max (values 127).
std::vector<float> random_activations(int rows, int inputs, std::mt19937& rng) {
  std::vector<float> x(static_cast<size_t>(rows) * inputs);
  std::normal_distribution<float> normal(0.0f, 2.0f);
  for (float& v : x) v = normal(rng);
  for (size_t block = 0; block < x.size() / kQ4Block; ++block) {
    float* values = x.data() + block * kQ4Block;
    switch (block % 7) {
      case 1:
        std::fill(values, values + kQ4Block, 0.0f);
        break;
      case 3:
        values[block % kQ4Block] = 1000.0f;
        break;
      case 5:
        std::fill(values, values + kQ4Block, block % 2 == 0 ? 3.0f : -3.0f);
        break;
      default:
        break;
    }
  }
  return x;
}

std::vector<float> multiplied(Q4Kernel kernel, const QuantisedRows& a, const TiledMatrix& w) {
  std::vector<float> y(static_cast<size_t>(a.rows) * w.outputs, -1.0f);
  multiply_q4(kernel, a, w.view(), y.data());
  return y;
}

TEST(Q4KernelTest, ActivationsRoundPerBlockTo127TimesTheirMaximum) {
  std::vector<float> x(2 * kQ4Block, 0.0f);  // one row: a block of ramps, an all-zero block
  for (int i = 0; i < kQ4Block; ++i) x[i] = static_cast<float>(i - 16) / 4;  // -4 .. 3.75
  const QuantisedRows a = quantise_rows(x.data(), 1, 2 * kQ4Block);
  ASSERT_EQ(a.values.size(), x.size());
  ASSERT_EQ(a.scales.size(), 2u);
  EXPECT_FLOAT_EQ(a.scales[0], 4.0f / 127);
  EXPECT_EQ(a.values[0], -127);  // -4: the maximum magnitude
  EXPECT_EQ(a.values[16], 0);    // 0
  EXPECT_EQ(a.values[18], 16);   // 0.5 * 127 / 4 = 15.875
  EXPECT_EQ(a.values[31], 119);  // 3.75 * 127 / 4 = 119.06
  EXPECT_EQ(a.scales[1], 0.0f);  // an all-zero block stays zero
  EXPECT_EQ(a.values[kQ4Block + 5], 0);
}

TEST(Q4KernelTest, EveryKernelComputesTheDocumentedArithmeticBitForBit) {
  std::mt19937 rng(20240611);
  std::vector<Q4Kernel> kernels = {Q4Kernel::kPortable};
  if (can_run(Q4Kernel::kAvx2)) kernels.push_back(Q4Kernel::kAvx2);
  // Row counts cover every remainder of the kernels' row groups; shapes those of MiniLM's layers.
  for (const auto& [outputs, inputs] :
       {std::pair{32, 64}, std::pair{48, 384}, std::pair{16, 1536}}) {
    const TiledMatrix w = random_matrix(outputs, inputs, rng);
    for (int rows = 1; rows <= 7; ++rows) {
      const std::vector<float> x = random_activations(rows, inputs, rng);
      const QuantisedRows a = quantise_rows(x.data(), rows, inputs);
      const std::vector<float> expected = reference_product(a, w);
      for (Q4Kernel kernel : kernels) {
        SCOPED_TRACE(std::string(q4_kernel_name(kernel)) + ", " + std::to_string(rows) + " x " +
                     std::to_string(inputs) + " -> " + std::to_string(outputs));
        EXPECT_EQ(first_bit_difference(multiplied(kernel, a, w), expected), -1);
      }
    }
  }
  if (kernels.size() == 1) GTEST_SKIP() << "this CPU has no AVX2: only the portable kernel ran";
}

TEST(Q4KernelTest, ExtremeWeightsAndActivationsDoNotOverflowAnyKernel) {
  if (!can_run(Q4Kernel::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937 rng(7);
  // Nibbles all 15 or all 0 (weights 7 and -8) against activations all +-127: the largest sums
  // (16 * 15 * 127 within the AVX2 kernel's int16 lanes, 32 * 8 * 127 per block).
  for (const uint8_t byte : {uint8_t{0xFF}, uint8_t{0x00}, uint8_t{0x0F}}) {
    const TiledMatrix w = random_matrix(32, 128, rng, byte);
    for (const float value : {1.0f, -1.0f}) {
      const std::vector<float> x(4 * 128, value);
      const QuantisedRows a = quantise_rows(x.data(), 4, 128);
      ASSERT_EQ(a.values[0], value > 0 ? 127 : -127);
      const std::vector<float> expected = reference_product(a, w);
      EXPECT_EQ(first_bit_difference(multiplied(Q4Kernel::kPortable, a, w), expected), -1);
      EXPECT_EQ(first_bit_difference(multiplied(Q4Kernel::kAvx2, a, w), expected), -1);
    }
  }
}

TEST(Q4KernelTest, NoAvx2EnvironmentVariableForcesThePortableKernel) {
  const Q4Kernel best = can_run(Q4Kernel::kAvx2) ? Q4Kernel::kAvx2 : Q4Kernel::kPortable;
  {
    const ScopedEnv env("LOST3DSG_NO_AVX2", "1");
    EXPECT_EQ(choose_q4_kernel(), Q4Kernel::kPortable);
  }
  {
    const ScopedEnv env("LOST3DSG_NO_AVX2", "0");
    EXPECT_EQ(choose_q4_kernel(), best);
  }
  {
    const ScopedEnv env("LOST3DSG_NO_AVX2", "");
    EXPECT_EQ(choose_q4_kernel(), best);
  }
  EXPECT_TRUE(can_run(Q4Kernel::kPortable));
  EXPECT_STREQ(q4_kernel_name(Q4Kernel::kAvx2), "avx2");
  EXPECT_STREQ(q4_kernel_name(Q4Kernel::kPortable), "portable");
}

TEST(Q4KernelTest, MismatchedShapesAreRefused) {
  std::mt19937 rng(3);
  const TiledMatrix w = random_matrix(16, 64, rng);
  const std::vector<float> x(32, 1.0f);
  const QuantisedRows a = quantise_rows(x.data(), 1, 32);
  std::vector<float> y(16);
  try {
    multiply_q4(Q4Kernel::kPortable, a, w.view(), y.data());
    ADD_FAILURE() << "32 inputs accepted for a matrix of 64";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("32"), HasSubstr("64")));
  }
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

TEST_F(MiniLmTest, PortableAndAvx2KernelsGiveIdenticalReferenceVectors) {
  if (!can_run(Q4Kernel::kAvx2)) GTEST_SKIP() << "this CPU has no AVX2: one kernel only";
  const auto load_with = [&](const char* no_avx2) {
    const ScopedEnv env("LOST3DSG_NO_AVX2", no_avx2);  // read by MiniLm::load
    return MiniLm::load(model_file_);
  };
  const std::unique_ptr<MiniLm> portable = load_with("1"), avx2 = load_with("0");
  const std::vector<Reference> references = read_references();
  ASSERT_EQ(references.size(), 26u);
  std::vector<std::string> texts;
  for (const Reference& r : references) texts.push_back(r.text);
  const auto portable_vectors = portable->embed(texts), avx2_vectors = avx2->embed(texts);
  for (size_t i = 0; i < references.size(); ++i) {
    SCOPED_TRACE(references[i].text);
    ASSERT_EQ(avx2_vectors[i].size(), 384u);
    EXPECT_EQ(first_bit_difference(avx2_vectors[i], portable_vectors[i]), -1);
    EXPECT_GE(cosine(portable_vectors[i], references[i].embedding), 0.999);
    EXPECT_GE(cosine(avx2_vectors[i], references[i].embedding), 0.999);
  }
  // Texts alone (4 and 5 tokens) give the kernels other row counts than the batch's 141.
  for (const size_t i : {3u, 15u}) {
    const std::span<const std::string> one(&texts[i], 1);
    EXPECT_EQ(first_bit_difference(avx2->embed(one).at(0), portable->embed(one).at(0)), -1);
  }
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

// A batch runs its passes on several threads when there are cores for them: the passes depend
// on the batch alone, so the vectors are the same bit for bit, call after call, and in order.
TEST_F(MiniLmTest, ABatchOnSeveralThreadsGivesTheSameVectorsEveryTime) {
  std::vector<std::string> texts;
  for (int i = 0; i < 40; ++i)
    texts.push_back("a " + std::to_string(i) + " cm long wooden ruler with a chipped end");
  const auto first = model_->embed(texts);
  for (int call = 0; call < 3; ++call) {
    const auto again = model_->embed(texts);
    ASSERT_EQ(again.size(), first.size());
    for (size_t i = 0; i < texts.size(); ++i)
      EXPECT_EQ(first_bit_difference(again[i], first[i]), -1) << i;
  }
  // Every vector is its own text's: near what it embeds to alone.
  for (size_t i : {size_t{0}, size_t{17}, size_t{39}}) {
    const auto single = embed_one(texts[i]);
    for (size_t d = 0; d < single.size(); ++d) EXPECT_NEAR(first[i][d], single[d], 1e-5) << i;
  }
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
