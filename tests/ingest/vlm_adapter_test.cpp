// The vision-language model adapter against a scripted server on 127.0.0.1 that answers like an
// OpenAI-compatible chat-completions endpoint: valid replies, malformed JSON, missing fields,
// timeouts, 429 with Retry-After, 5xx; and the pairing of objects with masks.
#include "ingest/vlm_adapter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "tests/support/scripted_server.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::ScriptedReply;
using testing::ScriptedRequest;
using testing::ScriptedServer;
using namespace std::chrono_literals;

const std::filesystem::path kImage =
    std::filesystem::path(LOST3DSG_TEST_DATA_DIR) / "png" / "mask_2x2.png";
// Python's base64 of that file.
const char* const kImageBase64 =
    "iVBORw0KGgoAAAANSUhEUgAAAAIAAAACCAAAAABX3VL4AAAADklEQVR4nGP4z8DwnwEABv8B/"
    "wcrjvYAAAAASUVORK5CYII=";

ScriptedReply status_reply(int status, const std::string& body, const std::string& headers = "") {
  ScriptedReply reply;
  reply.status = status;
  reply.body = body;
  reply.extra_headers = headers;
  return reply;
}

// A chat-completions reply whose message content is `content`.
ScriptedReply answer(const std::string& content) {
  return status_reply(
      200,
      json{{"choices", {{{"message", {{"role", "assistant"}, {"content", content}}}}}}}.dump());
}

VisionConfig config_for(const ScriptedServer& server) {
  VisionConfig config;
  config.base_url = server.base_url() + "/v1";
  config.model = "a-vlm";
  config.api_key_env = "LOST3DSG_TEST_VISION_KEY";
  config.policy.initial_backoff = 1ms;
  config.policy.request_timeout = 2000ms;
  return config;
}

constexpr const char* kObjects =
    R"({"objects": [{"label": "mug", "color": "red", "material": "ceramic", )"
    R"("description": "a red mug with a chipped rim", "bbox": [10, 20, 60, 90]},)"
    R"({"label": "book", "color": "unknown", "material": "", "description": "a blue book"}]})";

TEST(VlmAdapter, SendsTheImageAndKeyAndReadsTheObjects) {
  ::setenv("LOST3DSG_TEST_VISION_KEY", "sk-secret", 1);
  ScriptedServer server(1, [](const ScriptedRequest&, int) { return answer(kObjects); });
  const std::vector<VisionObject> objects = describe_objects(config_for(server), kImage);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].label, "mug");
  EXPECT_EQ(objects[0].color, "red");
  EXPECT_EQ(objects[0].description, "a red mug with a chipped rim");
  ASSERT_TRUE(objects[0].bbox_px.has_value());
  EXPECT_EQ((*objects[0].bbox_px)[3], 90);
  EXPECT_EQ(objects[1].color, std::nullopt) << "\"unknown\" is missing";
  EXPECT_EQ(objects[1].material, std::nullopt) << "\"\" is missing";
  EXPECT_FALSE(objects[1].bbox_px.has_value());

  const ScriptedRequest request = server.requests().at(0);
  EXPECT_EQ(request.method, "POST");
  EXPECT_EQ(request.target, "/v1/chat/completions");
  EXPECT_EQ(request.headers.at("authorization"), "Bearer sk-secret");
  const json body = json::parse(request.body);
  EXPECT_EQ(body["model"], "a-vlm");
  EXPECT_EQ(body["temperature"], 0);
  EXPECT_EQ(body["messages"][1]["content"][1]["image_url"]["url"],
            std::string("data:image/png;base64,") + kImageBase64);
  EXPECT_THAT(body["messages"][0]["content"].get<std::string>(), HasSubstr("\"objects\""));
}

TEST(VlmAdapter, AFencedReplyIsReadAndMalformedOnesAreRefusedNamingTheField) {
  EXPECT_EQ(parse_vision_reply(std::string("```json\n") + kObjects + "\n```").size(), 2u);
  const auto error_of = [](const std::string& content) {
    try {
      parse_vision_reply(content);
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_THAT(error_of("I see a mug and a book."), HasSubstr("the reply is not JSON"));
  EXPECT_THAT(error_of(R"({"things": []})"), HasSubstr("no \"objects\" array"));
  EXPECT_THAT(error_of(R"({"objects": [{"label": "mug"}, {"color": "red"}]})"),
              HasSubstr("objects[1].label: required"));
  EXPECT_THAT(error_of(R"({"objects": [{"label": 3}]})"),
              HasSubstr("objects[0].label: must be a string"));
  EXPECT_THAT(error_of(R"({"objects": [{"label": "mug", "bbox": [5, 5, 1, 9]}]})"),
              HasSubstr("objects[0].bbox: must have x_max > x_min"));
  EXPECT_THAT(error_of(R"({"objects": [{"label": "mug", "bbox": [1, 2]}]})"),
              HasSubstr("objects[0].bbox: must be [x_min"));

  // Through the server: the message names the server and the image.
  ScriptedServer server(2, [](const ScriptedRequest&, int n) {
    return n == 0 ? answer("not json at all") : status_reply(200, R"({"id": "x"})");
  });
  for (const char* expected : {"the reply is not JSON", "no choices[0].message.content"}) {
    try {
      describe_objects(config_for(server), kImage);
      ADD_FAILURE() << "accepted";
    } catch (const std::runtime_error& error) {
      EXPECT_THAT(error.what(), HasSubstr(expected));
      EXPECT_THAT(error.what(), HasSubstr("mask_2x2.png"));
    }
  }
}

TEST(VlmAdapter, Retries429AfterRetryAfterAnd5xxAndGivesUpWithoutShowingTheKey) {
  ::setenv("LOST3DSG_TEST_VISION_KEY", "sk-secret", 1);
  ScriptedServer busy(3, [](const ScriptedRequest&, int n) {
    if (n == 0) return status_reply(429, R"({"error": "slow down"})", "Retry-After: 0\r\n");
    if (n == 1) return status_reply(503, R"({"error": "warming up"})");
    return answer(kObjects);
  });
  EXPECT_EQ(describe_objects(config_for(busy), kImage).size(), 2u);
  EXPECT_EQ(busy.requests().size(), 3u);

  ScriptedServer broken(4, [](const ScriptedRequest&, int) {
    return status_reply(500, R"({"error": {"message": "bad key sk-secret"}})");
  });
  try {
    describe_objects(config_for(broken), kImage);
    ADD_FAILURE() << "accepted";
  } catch (const HttpError& error) {
    EXPECT_EQ(error.status(), 500);
    EXPECT_THAT(error.what(), HasSubstr("HTTP 500"));
    EXPECT_THAT(error.what(), HasSubstr("after 4 attempts"));
    EXPECT_THAT(error.what(), Not(HasSubstr("sk-secret")));
  }
}

TEST(VlmAdapter, ATimeoutIsReportedAsOne) {
  ScriptedServer slow(2, [](const ScriptedRequest&, int) {
    ScriptedReply reply = answer(kObjects);
    reply.delay = 1500ms;
    return reply;
  });
  VisionConfig config = config_for(slow);
  config.policy.request_timeout = 200ms;
  config.policy.max_retries = 1;
  try {
    describe_objects(config, kImage);
    ADD_FAILURE() << "accepted";
  } catch (const HttpError& error) {
    EXPECT_THAT(error.what(), HasSubstr("timed out"));
  }
}

TEST(VlmAdapter, RefusesNoConfigAndFilesThatAreNoImage) {
  EXPECT_THROW(describe_objects({}, kImage), std::invalid_argument);
  ScriptedServer server(1, [](const ScriptedRequest&, int) { return answer(kObjects); });
  const std::filesystem::path not_an_image =
      std::filesystem::path(LOST3DSG_TEST_DATA_DIR) / "png" / "README.md";
  try {
    describe_objects(config_for(server), not_an_image);
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("not a PNG or JPEG image"));
  }
  EXPECT_TRUE(server.requests().empty());
}

TEST(VlmAdapter, ObjectsArePairedWithTheMaskTheirBoxOverlapsMost) {
  const auto mask_at = [](int u0, int v0, int u1, int v1) {
    perception::Mask mask{100, 100, std::vector<std::uint8_t>(10000, 0)};
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) mask.pixels[static_cast<std::size_t>(v) * 100 + u] = 1;
    return mask;
  };
  std::vector<VisionObject> objects(3);
  objects[0].bbox_px = std::array<double, 4>{50, 50, 90, 90};
  objects[1].bbox_px = std::array<double, 4>{0, 0, 30, 30};
  // objects[2] has no box: no mask.
  const std::vector<int> paired = pair_with_masks(
      objects, {mask_at(2, 2, 28, 31), mask_at(55, 48, 88, 92), mask_at(0, 90, 5, 95)});
  EXPECT_EQ(paired, (std::vector<int>{1, 0, -1}));
}

}  // namespace
}  // namespace lost3dsg
