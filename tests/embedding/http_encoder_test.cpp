// tests/embedding/http_encoder_test.cpp: the /v1/embeddings client against a scripted local server.
#include "engine/embedding/http_encoder.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;

struct HttpRequest {
  std::string method;
  std::string target;
  std::map<std::string, std::string> headers;  // names lower-cased
  std::string body;
};

struct HttpReply {
  int status = 200;
  std::string body;
  std::string extra_headers;           // full lines, each ending in "\r\n"
  std::chrono::milliseconds delay{0};  // before answering
};

// An HTTP/1.1 server on 127.0.0.1 (port chosen by the system) in a thread of its own. It answers
// at most `max_requests` requests, one per connection, with `handler(request, number)` after the
// reply's delay (cut short when the client hangs up), and stops by itself after those requests
// or 10 s, or when destroyed.
class ScriptedServer {
 public:
  using Handler = std::function<HttpReply(const HttpRequest&, int)>;

  ScriptedServer(int max_requests, Handler handler)
      : max_requests_(max_requests), handler_(std::move(handler)) {
    listener_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    if (listener_ < 0 || ::bind(listener_, reinterpret_cast<sockaddr*>(&address), length) != 0 ||
        ::listen(listener_, 8) != 0 ||
        ::getsockname(listener_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
      throw std::runtime_error("test server: cannot listen on 127.0.0.1");
    }
    port_ = ntohs(address.sin_port);
    thread_ = std::thread([this] { serve(); });
  }

  ~ScriptedServer() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    thread_.join();
    ::close(listener_);
  }

  std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_); }

  std::vector<HttpRequest> requests() const {
    std::lock_guard lock(mutex_);
    return requests_;
  }

 private:
  void serve() {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    for (int served = 0; served < max_requests_ && std::chrono::steady_clock::now() < deadline;) {
      if (stopping()) return;
      pollfd waiting{listener_, POLLIN, 0};
      if (::poll(&waiting, 1, 50) <= 0) continue;
      const int connection = ::accept(listener_, nullptr, nullptr);
      if (connection < 0) continue;
      const std::optional<HttpRequest> request = read_request(connection);
      if (request) {
        {
          std::lock_guard lock(mutex_);
          requests_.push_back(*request);
        }
        const HttpReply reply = handler_(*request, served++);
        if (wait_unless_abandoned(connection, reply.delay)) {
          const std::string response =
              "HTTP/1.1 " + std::to_string(reply.status) + " Scripted\r\nContent-Type: " +
              "application/json\r\nContent-Length: " + std::to_string(reply.body.size()) +
              "\r\nConnection: close\r\n" + reply.extra_headers + "\r\n" + reply.body;
          (void)!::send(connection, response.data(), response.size(), MSG_NOSIGNAL);
        }
      }
      ::close(connection);
    }
  }

  // Waits `delay`; false if the client hung up (it timed out) or the server is stopping first.
  bool wait_unless_abandoned(int connection, std::chrono::milliseconds delay) const {
    const auto until = std::chrono::steady_clock::now() + delay;
    while (std::chrono::steady_clock::now() < until) {
      if (stopping()) return false;
      pollfd hangup{connection, POLLIN, 0};
      char byte;
      if (::poll(&hangup, 1, 10) > 0 && ::recv(connection, &byte, 1, MSG_PEEK) <= 0) return false;
    }
    return true;
  }

  bool stopping() const {
    std::lock_guard lock(mutex_);
    return stopping_;
  }

  static std::optional<HttpRequest> read_request(int connection) {
    std::string data;
    size_t header_end = std::string::npos, content_length = 0;
    HttpRequest request;
    for (;;) {
      pollfd readable{connection, POLLIN, 0};
      if (::poll(&readable, 1, 2000) <= 0) return std::nullopt;
      char buffer[65536];
      const ssize_t got = ::recv(connection, buffer, sizeof buffer, 0);
      if (got <= 0) return std::nullopt;
      data.append(buffer, static_cast<size_t>(got));
      if (header_end == std::string::npos &&
          (header_end = data.find("\r\n\r\n")) != std::string::npos) {
        std::istringstream lines(data.substr(0, header_end));
        std::string line;
        std::getline(lines, line);
        std::istringstream(line) >> request.method >> request.target;
        while (std::getline(lines, line)) {
          if (!line.empty() && line.back() == '\r') line.pop_back();
          const size_t colon = line.find(':');
          if (colon == std::string::npos) continue;
          std::string name = line.substr(0, colon);
          for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
          request.headers[name] = line.substr(line.find_first_not_of(' ', colon + 1));
        }
        if (request.headers.count("content-length")) {
          content_length = std::stoul(request.headers["content-length"]);
        }
      }
      if (header_end != std::string::npos && data.size() >= header_end + 4 + content_length) {
        request.body = data.substr(header_end + 4, content_length);
        return request;
      }
    }
  }

  const int max_requests_;
  const Handler handler_;
  int listener_ = -1;
  int port_ = 0;
  mutable std::mutex mutex_;
  bool stopping_ = false;
  std::vector<HttpRequest> requests_;
  std::thread thread_;
};

// An OpenAI-style reply to `request`: text i gets [length of text, i + 1, 1] (plus zeros up to
// `dimension`), listed in reverse order with its index, as some servers do.
HttpReply embeddings_reply(const HttpRequest& request, size_t dimension = 3) {
  const json inputs = json::parse(request.body).at("input");
  json data = json::array();
  for (size_t i = inputs.size(); i-- > 0;) {
    std::vector<double> embedding(dimension, 0.0);
    embedding[0] = static_cast<double>(inputs[i].get<std::string>().size());
    embedding[1] = static_cast<double>(i + 1);
    embedding[2] = 1;
    data.push_back({{"object", "embedding"}, {"index", i}, {"embedding", embedding}});
  }
  return {200, json{{"object", "list"}, {"data", data}, {"model", "m"}}.dump(), "", 0ms};
}

HttpEncoderConfig config_for(const ScriptedServer& server) {
  HttpEncoderConfig config;
  config.base_url = server.base_url();
  config.model = "test-model";
  config.api_key_env = "LOST3DSG_TEST_NO_SUCH_KEY_VARIABLE";
  config.initial_backoff = 10ms;
  config.max_backoff = 50ms;
  config.max_retries = 2;
  return config;
}

std::string embed_error(HttpEncoder& encoder, const std::vector<std::string>& texts,
                        long* status = nullptr) {
  try {
    encoder.embed(texts);
  } catch (const HttpEmbeddingError& e) {
    if (status != nullptr) *status = e.status();
    return e.what();
  }
  return "(no error)";
}

TEST(HttpEncoderTest, SplitsBatchesKeepsOrderNormalisesAndSendsTheKey) {
  ScriptedServer server(3, [](const HttpRequest& r, int) { return embeddings_reply(r); });
  ::setenv("LOST3DSG_TEST_EMBEDDING_KEY", "sk-test-secret", 1);
  HttpEncoderConfig config = config_for(server);
  config.api_key_env = "LOST3DSG_TEST_EMBEDDING_KEY";
  config.max_inputs_per_request = 2;
  HttpEncoder encoder(config);
  EXPECT_EQ(encoder.model_id(), "http:" + server.base_url() + "/test-model");
  EXPECT_EQ(encoder.dimension(), 0);

  const std::vector<std::string> texts = {"a", "bb", "ccc", "dddd", "eeeee"};
  const auto vectors = encoder.embed(texts);
  ASSERT_EQ(vectors.size(), 5u);
  for (size_t t = 0; t < texts.size(); ++t) {
    // Text t was item t % 2 of its request: [len, t % 2 + 1, 1], normalised.
    const double len = static_cast<double>(texts[t].size()), index = static_cast<double>(t % 2 + 1);
    const double norm = std::sqrt(len * len + index * index + 1);
    ASSERT_EQ(vectors[t].size(), 3u);
    EXPECT_NEAR(vectors[t][0], len / norm, 1e-6) << t;
    EXPECT_NEAR(vectors[t][1], index / norm, 1e-6) << t;
  }
  EXPECT_EQ(encoder.dimension(), 3);

  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 3u);
  const std::vector<std::vector<std::string>> expected_inputs = {
      {"a", "bb"}, {"ccc", "dddd"}, {"eeeee"}};
  for (size_t i = 0; i < requests.size(); ++i) {
    EXPECT_EQ(requests[i].method, "POST");
    EXPECT_EQ(requests[i].target, "/v1/embeddings");
    EXPECT_EQ(requests[i].headers.at("authorization"), "Bearer sk-test-secret");
    EXPECT_THAT(requests[i].headers.at("content-type"), HasSubstr("application/json"));
    const json body = json::parse(requests[i].body);
    EXPECT_EQ(body.at("model"), "test-model");
    EXPECT_EQ(body.at("input").get<std::vector<std::string>>(), expected_inputs[i]);
  }
  ::unsetenv("LOST3DSG_TEST_EMBEDDING_KEY");
}

TEST(HttpEncoderTest, NoKeyMeansNoAuthorizationHeaderAndV1SuffixIsAccepted) {
  ScriptedServer server(1, [](const HttpRequest& r, int) { return embeddings_reply(r); });
  HttpEncoderConfig config = config_for(server);
  config.base_url = server.base_url() + "/v1/";
  HttpEncoder encoder(config);
  EXPECT_EQ(encoder.endpoint(), server.base_url() + "/v1/embeddings");
  EXPECT_EQ(encoder.embed(std::vector<std::string>{"x"}).size(), 1u);
  ASSERT_EQ(server.requests().size(), 1u);
  EXPECT_EQ(server.requests()[0].headers.count("authorization"), 0u);
  EXPECT_TRUE(encoder.embed(std::vector<std::string>{}).empty());  // no request for no texts
}

TEST(HttpEncoderTest, ClientErrorIsReportedWithTheServersMessageAndNotRetried) {
  ScriptedServer server(3, [](const HttpRequest&, int) {
    return HttpReply{404, R"({"error": {"message": "model 'test-model' not found", "type": "x"}})",
                     "", 0ms};
  });
  ::setenv("LOST3DSG_TEST_EMBEDDING_KEY", "sk-do-not-print", 1);
  HttpEncoderConfig config = config_for(server);
  config.api_key_env = "LOST3DSG_TEST_EMBEDDING_KEY";
  HttpEncoder encoder(config);
  long status = 0;
  const std::string message = embed_error(encoder, {"one", "two"}, &status);
  EXPECT_EQ(status, 404);
  EXPECT_THAT(message, AllOf(HasSubstr("HTTP 404"), HasSubstr("model 'test-model' not found"),
                             HasSubstr("texts [0, 2) of 2"), HasSubstr(encoder.endpoint()),
                             Not(HasSubstr("sk-do-not-print"))));
  EXPECT_EQ(server.requests().size(), 1u);
  ::unsetenv("LOST3DSG_TEST_EMBEDDING_KEY");
}

TEST(HttpEncoderTest, UnauthorisedWithoutKeyNamesTheMissingVariable) {
  ScriptedServer server(1, [](const HttpRequest&, int) {
    return HttpReply{401, R"({"error": "invalid api key"})", "", 0ms};
  });
  HttpEncoder encoder(config_for(server));
  EXPECT_THAT(embed_error(encoder, {"x"}),
              AllOf(HasSubstr("HTTP 401: invalid api key"),
                    HasSubstr("LOST3DSG_TEST_NO_SUCH_KEY_VARIABLE is not set")));
}

TEST(HttpEncoderTest, ServerErrorsAndRateLimitsAreRetriedThenSucceed) {
  ScriptedServer server(3, [](const HttpRequest& r, int number) {
    if (number == 0) return HttpReply{503, R"({"detail": "loading model"})", "", 0ms};
    if (number == 1) return HttpReply{429, "slow down", "Retry-After: 0\r\n", 0ms};
    return embeddings_reply(r);
  });
  HttpEncoder encoder(config_for(server));
  const auto vectors = encoder.embed(std::vector<std::string>{"mug", "cup"});
  EXPECT_EQ(vectors.size(), 2u);
  EXPECT_EQ(server.requests().size(), 3u);
}

TEST(HttpEncoderTest, PersistentServerErrorGivesUpAfterTheRetries) {
  ScriptedServer server(5, [](const HttpRequest&, int) {
    return HttpReply{500, R"({"message": "out of memory"})", "", 0ms};
  });
  HttpEncoder encoder(config_for(server));  // 2 retries
  long status = 0;
  EXPECT_THAT(embed_error(encoder, {"x"}, &status),
              AllOf(HasSubstr("HTTP 500: out of memory"), HasSubstr("after 3 attempts")));
  EXPECT_EQ(status, 500);
  EXPECT_EQ(server.requests().size(), 3u);
}

TEST(HttpEncoderTest, SlowServerTimesOutAndIsRetried) {
  ScriptedServer server(2, [](const HttpRequest& r, int) {
    HttpReply reply = embeddings_reply(r);
    reply.delay = 3s;
    return reply;
  });
  HttpEncoderConfig config = config_for(server);
  config.request_timeout = 200ms;
  config.max_retries = 1;
  HttpEncoder encoder(config);
  long status = -1;
  EXPECT_THAT(embed_error(encoder, {"x"}, &status),
              AllOf(HasSubstr("timed out"), HasSubstr("after 2 attempts")));
  EXPECT_EQ(status, 0);
  EXPECT_EQ(server.requests().size(), 2u);
}

TEST(HttpEncoderTest, UnreachableServerIsReported) {
  std::string base_url;
  {
    ScriptedServer closed(0, [](const HttpRequest&, int) { return HttpReply{}; });
    base_url = closed.base_url();
  }  // the port is free again: nothing listens there now
  HttpEncoderConfig config;
  config.base_url = base_url;
  config.model = "m";
  config.max_retries = 0;
  HttpEncoder encoder(config);
  EXPECT_THAT(embed_error(encoder, {"x"}), AllOf(HasSubstr(base_url), HasSubstr("connect")));
}

TEST(HttpEncoderTest, MalformedRepliesAreRejected) {
  const std::vector<std::string> bodies = {
      "this is not json",
      R"({"object": "list"})",
      R"({"data": [{"index": 0, "embedding": [1, 0, 0]}]})",  // one vector for two texts
      R"({"data": [{"index": 0, "embedding": [1, 0]}, {"index": 0, "embedding": [0, 1]}]})",
      R"({"data": [{"index": 0, "embedding": "AAAA"}, {"index": 1, "embedding": [0, 1]}]})",
      R"({"data": [{"index": 0, "embedding": [1, "x"]}, {"index": 1, "embedding": [0, 1]}]})",
  };
  const std::vector<std::string> reasons = {"not JSON",        "no \"data\" array",
                                            "1 vectors for 2", "index 0 is not a new position",
                                            "not an array",    "holds \"x\""};
  ScriptedServer server(static_cast<int>(bodies.size()), [&](const HttpRequest&, int number) {
    return HttpReply{200, bodies[static_cast<size_t>(number)], "", 0ms};
  });
  HttpEncoder encoder(config_for(server));
  for (size_t i = 0; i < bodies.size(); ++i) {
    EXPECT_THAT(embed_error(encoder, {"a", "b"}),
                AllOf(HasSubstr("malformed reply"), HasSubstr(reasons[i])))
        << bodies[i];
  }
  EXPECT_EQ(server.requests().size(), bodies.size());  // malformed replies are not retried
}

TEST(HttpEncoderTest, DimensionMismatchesAreRejected) {
  ScriptedServer server(3, [](const HttpRequest& r, int number) {
    if (number == 0) return embeddings_reply(r, 3);
    if (number == 1) return embeddings_reply(r, 4);  // differs from the first reply
    return HttpReply{200, R"({"data": [{"embedding": [1, 2, 3]}, {"embedding": [1, 2]}]})", "",
                     0ms};
  });
  HttpEncoder encoder(config_for(server));
  EXPECT_EQ(encoder.embed(std::vector<std::string>{"x"}).at(0).size(), 3u);
  EXPECT_THAT(embed_error(encoder, {"x"}), HasSubstr("dimension 4, expected 3"));
  EXPECT_THAT(embed_error(encoder, {"x", "y"}), HasSubstr("dimension 2, expected 3"));

  ScriptedServer second(1, [](const HttpRequest& r, int) { return embeddings_reply(r, 3); });
  HttpEncoderConfig config = config_for(second);
  config.dimension = 384;
  HttpEncoder configured(config);
  EXPECT_EQ(configured.dimension(), 384);
  EXPECT_THAT(embed_error(configured, {"x"}), HasSubstr("dimension 3, expected 384 (configured)"));
}

TEST(HttpEncoderTest, InvalidUtf8IsSentAsReplacementCharacters) {
  ScriptedServer server(1, [](const HttpRequest& r, int) { return embeddings_reply(r); });
  HttpEncoder encoder(config_for(server));
  EXPECT_EQ(encoder.embed(std::vector<std::string>{"caf\xE9"}).size(), 1u);
  ASSERT_EQ(server.requests().size(), 1u);
  EXPECT_EQ(json::parse(server.requests()[0].body).at("input").at(0), "caf\xEF\xBF\xBD");
}

// A key never travels in the URL (printed in errors, stored in the model id, readable from the
// shell): credentials and queries are refused, and the message shows the URL without them.
TEST(HttpEncoderTest, CredentialsInTheUrlAreRefusedWithoutPrintingThem) {
  HttpEncoderConfig config;
  config.model = "m";
  for (const char* url : {"http://admin:sk-in-url@127.0.0.1:1", "http://sk-in-url@127.0.0.1:1/v1",
                          "https://127.0.0.1:1/?api_key=sk-in-url"}) {
    config.base_url = url;
    try {
      HttpEncoder encoder(config);
      ADD_FAILURE() << url << " was accepted";
    } catch (const std::invalid_argument& error) {
      EXPECT_THAT(error.what(), AllOf(Not(HasSubstr("sk-in-url")), HasSubstr("127.0.0.1:1"),
                                      HasSubstr("LOST3DSG_EMBEDDING_API_KEY")))
          << url;
    }
  }
  EXPECT_EQ(url_without_secrets("http://admin:sk@host:8080/v1?api_key=sk#x"),
            "http://host:8080/v1");
  EXPECT_EQ(url_without_secrets("not a url at all"), "(a URL that cannot be parsed)");
}

// A server that echoes the Authorization header in its error body does not print the key.
TEST(HttpEncoderTest, AnErrorBodyEchoingTheKeyShowsItRedacted) {
  ScriptedServer server(1, [](const HttpRequest& request, int) {
    const auto authorization = request.headers.find("authorization");
    const std::string echoed =
        authorization == request.headers.end() ? "none" : authorization->second;
    return HttpReply{401, json{{"error", "bad credentials: " + echoed}}.dump(), "", 0ms};
  });
  ::setenv("LOST3DSG_TEST_EMBEDDING_KEY", "sk-echoed-secret", 1);
  HttpEncoderConfig config = config_for(server);
  config.api_key_env = "LOST3DSG_TEST_EMBEDDING_KEY";
  HttpEncoder encoder(config);
  const std::string message = embed_error(encoder, {"one"});
  EXPECT_THAT(message, AllOf(HasSubstr("HTTP 401"), HasSubstr("Bearer [key]"),
                             Not(HasSubstr("sk-echoed-secret"))));
  ::unsetenv("LOST3DSG_TEST_EMBEDDING_KEY");
}

TEST(HttpEncoderTest, BadConfigurationIsRefused) {
  HttpEncoderConfig config;
  config.model = "m";
  EXPECT_THROW(HttpEncoder{config}, std::invalid_argument);  // no base_url
  config.base_url = "ftp://example.org";
  EXPECT_THROW(HttpEncoder{config}, std::invalid_argument);
  config.base_url = "http://127.0.0.1:1";
  config.max_inputs_per_request = 0;
  EXPECT_THROW(HttpEncoder{config}, std::invalid_argument);
  config.max_inputs_per_request = 1;
  config.model.clear();
  EXPECT_THROW(HttpEncoder{config}, std::invalid_argument);
}

}  // namespace
}  // namespace lost3dsg
