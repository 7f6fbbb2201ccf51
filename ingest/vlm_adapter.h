// ingest/vlm_adapter.h: the objects in a colour image, named by a vision-language model behind an
// OpenAI-compatible /v1/chat/completions server (llama.cpp, vLLM, Ollama, OpenAI...), for
// `lost3dsg perceive` (docs/perception.md, "A vision-language model"). Off unless the config
// names a server (models.vision_url); the key is read from the environment variable that
// models.vision_api_key_env names and never printed or logged.
// The request: the image as a data URL, a prompt after the paper's (its Figure 3) asking for
// strict JSON, temperature 0. The reply's message content must be {"objects": [...]}, each
// object with a non-empty "label" and the strings "color", "material", "description", and
// optionally "bbox": [u_min, v_min, u_max, v_max] in pixels; anything else is refused, naming
// the field. HTTP failures (timeouts, 429 with Retry-After, 5xx) are retried (http_client.h).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/embedding/http_client.h"
#include "engine/perception/perception.h"

namespace lost3dsg {

struct VisionConfig {
  std::string base_url;  //!< server root; requests go to <base_url>/v1/chat/completions
  std::string model;
  std::string api_key_env = "LOST3DSG_VISION_API_KEY";
  HttpPolicy policy;
  std::int64_t max_image_bytes = std::int64_t{20} << 20;  //!< larger images are refused
};

//! One object the model named.
struct VisionObject {
  std::string label;
  std::optional<std::string> color, material, description;  //!< nullopt: "", "unknown"
  std::optional<std::array<double, 4>> bbox_px;             //!< u_min, v_min, u_max, v_max
};

//! The objects of the model's reply `content` (the message's text; a ```json fence around it
//! is allowed). Throws std::runtime_error naming the field ("objects[2].label") and the reason.
std::vector<VisionObject> parse_vision_reply(const std::string& content);

//! Asks the model for the objects in `image` (a PNG or JPEG file). Throws std::invalid_argument
//! for a config without url or model, std::runtime_error naming the file when it cannot be read
//! or is too large, HttpError when the request fails for good, and parse_vision_reply's errors
//! prefixed with the server and the image.
std::vector<VisionObject> describe_objects(const VisionConfig& config,
                                           const std::filesystem::path& image);

//! Pairs objects with the segmenter's masks: each object with a pixel box takes the unused mask
//! whose pixels' box overlaps its box most (intersection over union above 0.1); the index of its
//! mask, or -1 when none.
std::vector<int> pair_with_masks(const std::vector<VisionObject>& objects,
                                 const std::vector<perception::Mask>& masks);

}  // namespace lost3dsg
