// tests/embedding/http_encoder_test.cpp: the /v1/embeddings client against a scripted local server.
#include "engine/embedding/http_encoder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "tests/support/scripted_server.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;
using testing::ScriptedReply;
using testing::ScriptedRequest;
using testing::ScriptedServer;

// An OpenAI-style reply to `request`: text i gets [length of text, i + 1, 1] (plus zeros up to
// `dimension`), listed in reverse order with its index, as some servers do.
ScriptedReply embeddings_reply(const ScriptedRequest& request, size_t dimension = 3) {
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
  ScriptedServer server(3, [](const ScriptedRequest& r, int) { return embeddings_reply(r); });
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
  ScriptedServer server(1, [](const ScriptedRequest& r, int) { return embeddings_reply(r); });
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
  ScriptedServer server(3, [](const ScriptedRequest&, int) {
    return ScriptedReply{
        404, R"({"error": {"message": "model 'test-model' not found", "type": "x"}})", "", 0ms};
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
  ScriptedServer server(1, [](const ScriptedRequest&, int) {
    return ScriptedReply{401, R"({"error": "invalid api key"})", "", 0ms};
  });
  HttpEncoder encoder(config_for(server));
  EXPECT_THAT(embed_error(encoder, {"x"}),
              AllOf(HasSubstr("HTTP 401: invalid api key"),
                    HasSubstr("LOST3DSG_TEST_NO_SUCH_KEY_VARIABLE is not set")));
}

TEST(HttpEncoderTest, ServerErrorsAndRateLimitsAreRetriedThenSucceed) {
  ScriptedServer server(3, [](const ScriptedRequest& r, int number) {
    if (number == 0) return ScriptedReply{503, R"({"detail": "loading model"})", "", 0ms};
    if (number == 1) return ScriptedReply{429, "slow down", "Retry-After: 0\r\n", 0ms};
    return embeddings_reply(r);
  });
  HttpEncoder encoder(config_for(server));
  const auto vectors = encoder.embed(std::vector<std::string>{"mug", "cup"});
  EXPECT_EQ(vectors.size(), 2u);
  EXPECT_EQ(server.requests().size(), 3u);
}

TEST(HttpEncoderTest, PersistentServerErrorGivesUpAfterTheRetries) {
  ScriptedServer server(5, [](const ScriptedRequest&, int) {
    return ScriptedReply{500, R"({"message": "out of memory"})", "", 0ms};
  });
  HttpEncoder encoder(config_for(server));  // 2 retries
  long status = 0;
  EXPECT_THAT(embed_error(encoder, {"x"}, &status),
              AllOf(HasSubstr("HTTP 500: out of memory"), HasSubstr("after 3 attempts")));
  EXPECT_EQ(status, 500);
  EXPECT_EQ(server.requests().size(), 3u);
}

TEST(HttpEncoderTest, SlowServerTimesOutAndIsRetried) {
  ScriptedServer server(2, [](const ScriptedRequest& r, int) {
    ScriptedReply reply = embeddings_reply(r);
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
    ScriptedServer closed(0, [](const ScriptedRequest&, int) { return ScriptedReply{}; });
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
  ScriptedServer server(static_cast<int>(bodies.size()), [&](const ScriptedRequest&, int number) {
    return ScriptedReply{200, bodies[static_cast<size_t>(number)], "", 0ms};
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
  ScriptedServer server(3, [](const ScriptedRequest& r, int number) {
    if (number == 0) return embeddings_reply(r, 3);
    if (number == 1) return embeddings_reply(r, 4);  // differs from the first reply
    return ScriptedReply{200, R"({"data": [{"embedding": [1, 2, 3]}, {"embedding": [1, 2]}]})", "",
                         0ms};
  });
  HttpEncoder encoder(config_for(server));
  EXPECT_EQ(encoder.embed(std::vector<std::string>{"x"}).at(0).size(), 3u);
  EXPECT_THAT(embed_error(encoder, {"x"}), HasSubstr("dimension 4, expected 3"));
  EXPECT_THAT(embed_error(encoder, {"x", "y"}), HasSubstr("dimension 2, expected 3"));

  ScriptedServer second(1, [](const ScriptedRequest& r, int) { return embeddings_reply(r, 3); });
  HttpEncoderConfig config = config_for(second);
  config.dimension = 384;
  HttpEncoder configured(config);
  EXPECT_EQ(configured.dimension(), 384);
  EXPECT_THAT(embed_error(configured, {"x"}), HasSubstr("dimension 3, expected 384 (configured)"));
}

TEST(HttpEncoderTest, InvalidUtf8IsSentAsReplacementCharacters) {
  ScriptedServer server(1, [](const ScriptedRequest& r, int) { return embeddings_reply(r); });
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
  ScriptedServer server(1, [](const ScriptedRequest& request, int) {
    const auto authorization = request.headers.find("authorization");
    const std::string echoed =
        authorization == request.headers.end() ? "none" : authorization->second;
    return ScriptedReply{401, json{{"error", "bad credentials: " + echoed}}.dump(), "", 0ms};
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
