// End to end: `lost3dsg perceive` asks a scripted chat-completions server on 127.0.0.1 for the
// objects of an image and prints detections a frame takes, paired with the segmenter's mask.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/scripted_server.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::quoted;
using testing::run_command;
using testing::ScriptedReply;
using testing::ScriptedRequest;
using testing::ScriptedServer;
using testing::TempDir;

const std::filesystem::path kPngs = std::filesystem::path(LOST3DSG_TEST_DATA_DIR) / "png";

TEST(PerceiveCli, PrintsTheModelsObjectsWithTheMaskTheirBoxOverlaps) {
  ScriptedServer server(1, [](const ScriptedRequest&, int) {
    ScriptedReply reply;
    const std::string content =
        R"({"objects": [{"label": "phone", "color": "black", "material": "plastic", )"
        R"("description": "a black phone", "bbox": [0, 0, 1, 2]}, {"label": "cup", "bbox": [3, 3, 5, 5]}]})";
    reply.body = json{{"choices", {{{"message", {{"content", content}}}}}}}.dump();
    return reply;
  });
  TempDir dir;
  {
    std::ofstream config(dir / "vlm.json");
    config << json{{"models", {{"vision_url", server.base_url()}, {"vision_model", "m"}}}}.dump();
  }
  const auto result =
      run_command("LOST3DSG_VISION_API_KEY=sk-never-shown " + quoted(LOST3DSG_BINARY) +
                  " perceive " + quoted(kPngs / "rgb_2x2.png") + " --mask " +
                  quoted(kPngs / "mask_2x2.png") + " --config " + quoted(dir / "vlm.json"));
  ASSERT_EQ(result.status, 0) << result.err;
  const json line = json::parse(result.out);
  EXPECT_EQ(line["image"], (kPngs / "rgb_2x2.png").string());
  ASSERT_EQ(line["detections"].size(), 2u);
  EXPECT_EQ(line["detections"][0]["label"], "phone");
  EXPECT_EQ(line["detections"][0]["mask"], (kPngs / "mask_2x2.png").string());
  EXPECT_FALSE(line["detections"][0].contains("bbox_px"));
  EXPECT_EQ(line["detections"][1]["bbox_px"], json::array({3, 3, 5, 5}));
  EXPECT_EQ(server.requests().at(0).headers.at("authorization"), "Bearer sk-never-shown");
  EXPECT_THAT(result.out + result.err, Not(HasSubstr("sk-never-shown")));
}

TEST(PerceiveCli, WithoutAModelItSaysWhatToConfigure) {
  const auto result =
      run_command(quoted(LOST3DSG_BINARY) + " perceive " + quoted(kPngs / "rgb_2x2.png"));
  EXPECT_EQ(result.status, 1);
  EXPECT_THAT(result.err, HasSubstr("models.vision_url"));
}

}  // namespace
}  // namespace lost3dsg
