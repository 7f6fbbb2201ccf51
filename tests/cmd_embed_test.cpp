// tests/cmd_embed_test.cpp: `lost3dsg embed`, and the embedding server of a config (embed,
// ingest), end to end; the server is a small Python script of this test.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "engine/store/store.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::quoted;
using testing::TempDir;

const std::string kExample = std::string(LOST3DSG_SOURCE_DIR) + "/examples/paper_scene.jsonl";

testing::CommandResult lost3dsg(const std::string& args) {
  return testing::run_command(quoted(LOST3DSG_BINARY) + " " + args);
}

std::vector<json> json_lines(const std::string& text) {
  std::istringstream in(text);
  std::vector<json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  return lines;
}

std::vector<float> embedding(const json& line) {
  return line["embedding"].get<std::vector<float>>();
}

double dot(const std::vector<float>& a, const std::vector<float>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    sum += static_cast<double>(a[i]) * b[i];
  return sum;
}

TEST(CmdEmbed, PrintsTheUnitMiniLmVectorOfEachText) {
  const testing::CommandResult result = lost3dsg("embed mug cup hammer");
  ASSERT_EQ(result.status, 0) << result.err;
  const std::vector<json> lines = json_lines(result.out);
  ASSERT_EQ(lines.size(), 3u);
  const char* texts[] = {"mug", "cup", "hammer"};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["model"], "minilm-l6-v2-q4");
    EXPECT_EQ(lines[i]["text"], texts[i]);
    ASSERT_EQ(lines[i]["embedding"].size(), 384u);
    EXPECT_NEAR(dot(embedding(lines[i]), embedding(lines[i])), 1.0, 1e-4) << texts[i];
  }
  const double mug_cup = dot(embedding(lines[0]), embedding(lines[1]));
  EXPECT_NEAR(mug_cup, 0.725, 0.01);  // docs/embeddings.md
  EXPECT_GT(mug_cup, dot(embedding(lines[0]), embedding(lines[2])));
}

TEST(CmdEmbed, ReadsOneTextPerLineFromStandardInput) {
  TempDir dir;
  testing::write_file(dir / "texts.txt", "a red ceramic mug\r\n\ncaf\xE9 \"quoted\"\n");
  const testing::CommandResult piped =
      testing::run_command(quoted(LOST3DSG_BINARY) + " embed < " + quoted(dir / "texts.txt"));
  ASSERT_EQ(piped.status, 0) << piped.err;
  const std::vector<json> lines = json_lines(piped.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0]["text"], "a red ceramic mug");
  EXPECT_EQ(lines[1]["text"], "");
  EXPECT_EQ(lines[2]["text"], "caf\xEF\xBF\xBD \"quoted\"") << "invalid UTF-8 is printed as U+FFFD";
  const testing::CommandResult argument = lost3dsg("embed 'a red ceramic mug'");
  ASSERT_EQ(argument.status, 0) << argument.err;
  EXPECT_EQ(json_lines(argument.out)[0], lines[0]);

  const testing::CommandResult empty =
      testing::run_command(quoted(LOST3DSG_BINARY) + " embed < /dev/null");
  EXPECT_EQ(empty.status, 0) << empty.err;
  EXPECT_EQ(empty.out, "");
}

TEST(CmdEmbed, PrintsAboutSixSignificantDigits) {
  const testing::CommandResult result = lost3dsg("embed mug");
  ASSERT_EQ(result.status, 0) << result.err;
  const std::string& out = result.out;
  const std::size_t first = out.find("\"embedding\":[") + 13;
  const std::string number = out.substr(first, out.find_first_of(",]", first) - first);
  std::size_t digits = 0;
  bool leading = true;
  for (char c : number.substr(0, number.find('e'))) {
    if (c == '0' && leading) continue;
    if (std::isdigit(static_cast<unsigned char>(c))) {
      leading = false;
      ++digits;
    }
  }
  EXPECT_LE(digits, 6u) << number;
  EXPECT_GE(digits, 4u) << number;
}

TEST(CmdEmbed, UsageErrorsExitTwo) {
  for (const char* args : {"embed --model-url http://127.0.0.1:9 x", "embed --model m x",
                           "embed --model-url ftp://127.0.0.1 --model m x", "embed --bogus"}) {
    const testing::CommandResult result = lost3dsg(args);
    EXPECT_EQ(result.status, 2) << args << ": " << result.err;
  }
  EXPECT_THAT(lost3dsg("embed --model-url ftp://127.0.0.1 --model m x").err,
              HasSubstr("http:// or https://"));
}

TEST(CmdEmbed, AnUnreachableServerExitsOneNamingIt) {
  // Port 9 (discard) refuses connections here; the client retries three times (3.5 s).
  const testing::CommandResult result =
      lost3dsg("embed --model-url http://127.0.0.1:9 --model m x");
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("127.0.0.1:9"));
  EXPECT_EQ(result.out, "");
}

TEST(CmdEmbed, IngestStopsAtAnUnreachableServerWithoutApplyingTheFrame) {
  TempDir dir;
  testing::write_file(dir / "server.json",
                      R"({"embedding_url": "http://127.0.0.1:9", "embedding_model": "m"})");
  const testing::CommandResult ingest =
      lost3dsg("ingest -q " + quoted(dir / "scene.db") + " " + quoted(kExample) + " --config " +
               quoted(dir / "server.json"));
  EXPECT_EQ(ingest.status, 1);
  EXPECT_THAT(ingest.err, HasSubstr("http://127.0.0.1:9/v1/embeddings"));
  Store store = Store::open(dir / "scene.db", OpenMode::kReadOnly);
  EXPECT_EQ(store.head_revision(), 1) << "the map line only; the first frame needs the server";
}

// An OpenAI-compatible /v1/embeddings server on 127.0.0.1 that logs every request (path,
// Authorization header, model, inputs) as a JSON line and answers text t with the unnormalised
// vector [len(t), 1, 0, 2]. It stops when the test ends (stop file) or after 120 s.
class FakeEmbeddingServer {
 public:
  FakeEmbeddingServer() {
    testing::write_file(dir_ / "server.py", R"(
import http.server, json, os, sys, time
folder = sys.argv[1]
class Handler(http.server.BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"
    def do_POST(self):
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        with open(os.path.join(folder, "requests.jsonl"), "a") as log:
            log.write(json.dumps({"path": self.path, "auth": self.headers.get("Authorization"),
                                  "model": body["model"], "input": body["input"]}) + "\n")
        data = [{"index": i, "embedding": [float(len(t)), 1.0, 0.0, 2.0]}
                for i, t in enumerate(body["input"])]
        reply = json.dumps({"object": "list", "data": data, "model": body["model"]}).encode()
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(reply)))
        self.end_headers()
        self.wfile.write(reply)
    def log_message(self, *args):
        pass
server = http.server.HTTPServer(("127.0.0.1", 0), Handler)
server.timeout = 0.2
with open(os.path.join(folder, "port.tmp"), "w") as port:
    port.write(str(server.server_address[1]))
os.rename(os.path.join(folder, "port.tmp"), os.path.join(folder, "port"))
deadline = time.time() + 120
while time.time() < deadline and not os.path.exists(os.path.join(folder, "stop")):
    server.handle_request()
open(os.path.join(folder, "stopped"), "w").close()
)");
    available_ = std::system("command -v python3 >/dev/null") == 0;
    if (!available_) return;
    std::system(
        ("python3 " + quoted(dir_ / "server.py") + " " + quoted(dir_.path()) + " >/dev/null 2>&1 &")
            .c_str());
    for (int i = 0; i < 200 && !std::filesystem::exists(dir_ / "port"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    url_ = "http://127.0.0.1:" + testing::read_file(dir_ / "port");
  }
  FakeEmbeddingServer(const FakeEmbeddingServer&) = delete;
  FakeEmbeddingServer& operator=(const FakeEmbeddingServer&) = delete;
  ~FakeEmbeddingServer() {
    if (!available_) return;
    testing::write_file(dir_ / "stop", "");
    for (int i = 0; i < 100 && !std::filesystem::exists(dir_ / "stopped"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  bool available() const { return available_ && url_.size() > 17; }
  const std::string& url() const { return url_; }
  std::vector<json> requests() const {
    return json_lines(testing::read_file(dir_ / "requests.jsonl"));
  }

 private:
  TempDir dir_;
  bool available_ = false;
  std::string url_;
};

TEST(CmdEmbed, UsesAnOpenAiCompatibleServerWithTheKeyFromTheEnvironment) {
  FakeEmbeddingServer server;
  if (!server.available()) GTEST_SKIP() << "python3 is needed for the fake embedding server";
  const testing::CommandResult result = testing::run_command(
      "LOST3DSG_EMBEDDING_API_KEY=secret-1 " + quoted(LOST3DSG_BINARY) + " embed ab xyz " +
      "--model-url " + quoted(server.url()) + " --model fake-model");
  ASSERT_EQ(result.status, 0) << result.err;
  const std::vector<json> lines = json_lines(result.out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["model"], "http:" + server.url() + "/fake-model");
  const std::vector<float> ab = embedding(lines[0]);
  ASSERT_EQ(ab.size(), 4u);
  EXPECT_NEAR(ab[0], 2 / 3.0, 1e-5) << "[2, 1, 0, 2] normalised";
  EXPECT_NEAR(dot(ab, ab), 1.0, 1e-5);
  EXPECT_NEAR(embedding(lines[1])[0], 3 / std::sqrt(14.0), 1e-5);
  const std::vector<json> requests = server.requests();
  ASSERT_EQ(requests.size(), 1u) << "one batch";
  EXPECT_EQ(requests[0]["path"], "/v1/embeddings");
  EXPECT_EQ(requests[0]["auth"], "Bearer secret-1");
  EXPECT_EQ(requests[0]["model"], "fake-model");
  EXPECT_EQ(requests[0]["input"], json({"ab", "xyz"}));
  EXPECT_THAT(result.err, Not(HasSubstr("secret-1")));

  const testing::CommandResult other_variable =
      testing::run_command("MY_KEY=secret-2 " + quoted(LOST3DSG_BINARY) + " embed q --model-url " +
                           quoted(server.url()) + " --model fake-model --api-key-env MY_KEY");
  ASSERT_EQ(other_variable.status, 0) << other_variable.err;
  EXPECT_EQ(server.requests().back()["auth"], "Bearer secret-2");
}

TEST(CmdEmbed, IngestAndEmbedUseTheServerOfTheConfig) {
  FakeEmbeddingServer server;
  if (!server.available()) GTEST_SKIP() << "python3 is needed for the fake embedding server";
  TempDir dir;
  testing::write_file(dir / "server.json", json({{"embedding_url", server.url()},
                                                 {"embedding_model", "fake-model"},
                                                 {"embedding_api_key_env", "MY_KEY"}})
                                               .dump());
  const std::string config = " --config " + quoted(dir / "server.json");
  const testing::CommandResult embed =
      testing::run_command("MY_KEY=k " + quoted(LOST3DSG_BINARY) + " embed hello" + config);
  ASSERT_EQ(embed.status, 0) << embed.err;
  EXPECT_EQ(json_lines(embed.out)[0]["model"], "http:" + server.url() + "/fake-model");

  const testing::CommandResult ingest =
      lost3dsg("ingest -q " + quoted(dir / "scene.db") + " " + quoted(kExample) + config);
  ASSERT_EQ(ingest.status, 0) << ingest.err;
  Store store = Store::open(dir / "scene.db", OpenMode::kReadOnly);
  auto models = store.db().prepare("SELECT DISTINCT model FROM embeddings");
  ASSERT_TRUE(models.step());
  EXPECT_EQ(models.column_text(0), "http:" + server.url() + "/fake-model");
  EXPECT_FALSE(models.step()) << "no vector of another model";
  auto count = store.db().prepare("SELECT count(*) FROM embeddings");
  count.step();
  std::size_t texts = 0;
  for (const json& request : server.requests()) texts += request["input"].size();
  EXPECT_EQ(texts, static_cast<std::size_t>(count.column_int(0)) + 1)
      << "each description was sent once (plus embed's \"hello\")";
}

}  // namespace
}  // namespace lost3dsg
