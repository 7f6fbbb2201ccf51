#include "ingest/vlm_adapter.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "ingest/frame_parser.h"

namespace lost3dsg {

namespace {

using nlohmann::json;

// After the paper's prompt (LOST-3DSG, Figure 3), with the JSON form spelt out.
constexpr const char* kPrompt =
    "You are the perception module of a mobile robot. List every distinct physical object you "
    "can see in the image, including furniture such as tables and shelves. For each object give: "
    "\"label\", a short common noun (\"mug\", \"table\"); \"color\", its main colour or colours "
    "in plain words; \"material\", what it is made of; \"description\", one short sentence with "
    "the details that tell it from similar objects; and \"bbox\", its box in pixels as [x_min, "
    "y_min, x_max, y_max]. Write \"unknown\" for what you cannot tell. Answer with JSON only, no "
    "other text, in the form {\"objects\": [{\"label\": ..., \"color\": ..., \"material\": ..., "
    "\"description\": ..., \"bbox\": [...]}]}.";

std::string base64(const std::string& bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const std::size_t n = bytes.size();
  const auto byte = [&](std::size_t i) { return i < n ? static_cast<std::uint8_t>(bytes[i]) : 0u; };
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const unsigned b0 = byte(i), b1 = byte(i + 1), b2 = byte(i + 2);
    out.push_back(kDigits[b0 >> 2]);
    out.push_back(kDigits[((b0 & 3) << 4) | (b1 >> 4)]);
    out.push_back(i + 1 < n ? kDigits[((b1 & 15) << 2) | (b2 >> 6)] : '=');
    out.push_back(i + 2 < n ? kDigits[b2 & 63] : '=');
  }
  return out;
}

// The text of an object's field, read as the ingest format reads attributes (known_attribute).
std::optional<std::string> text_field(const json& object, const std::string& name,
                                      const std::string& at) {
  const auto it = object.find(name);
  if (it == object.end() || it->is_null()) return std::nullopt;
  if (!it->is_string()) throw std::runtime_error(at + "." + name + ": must be a string");
  return known_attribute(it->get<std::string>());
}

}  // namespace

std::vector<VisionObject> parse_vision_reply(const std::string& content) {
  std::string text = content;
  if (const auto fence = text.find("```"); fence != std::string::npos) {  // ```json ... ```
    const auto start = text.find('\n', fence);
    const auto end = text.rfind("```");
    if (start != std::string::npos && end > start) text = text.substr(start + 1, end - start - 1);
  }
  const json reply = json::parse(text, nullptr, false);
  if (reply.is_discarded()) throw std::runtime_error("the reply is not JSON: " + excerpt(content));
  if (!reply.is_object() || !reply.contains("objects") || !reply["objects"].is_array()) {
    throw std::runtime_error("objects: the reply has no \"objects\" array: " + excerpt(content));
  }
  std::vector<VisionObject> objects;
  for (std::size_t i = 0; i < reply["objects"].size(); ++i) {
    const json& item = reply["objects"][i];
    const std::string at = "objects[" + std::to_string(i) + "]";
    if (!item.is_object()) throw std::runtime_error(at + ": must be an object");
    VisionObject object;
    const std::optional<std::string> label = text_field(item, "label", at);
    if (!label) throw std::runtime_error(at + ".label: required, a non-empty string");
    object.label = *label;
    object.color = text_field(item, "color", at);
    object.material = text_field(item, "material", at);
    object.description = text_field(item, "description", at);
    if (const auto box = item.find("bbox"); box != item.end() && !box->is_null()) {
      if (!box->is_array() || box->size() != 4 ||
          !std::all_of(box->begin(), box->end(), [](const json& x) { return x.is_number(); })) {
        throw std::runtime_error(at + ".bbox: must be [x_min, y_min, x_max, y_max] in pixels");
      }
      const std::array<double, 4> b{(*box)[0], (*box)[1], (*box)[2], (*box)[3]};
      if (!(b[2] > b[0] && b[3] > b[1])) {
        throw std::runtime_error(at + ".bbox: must have x_max > x_min and y_max > y_min");
      }
      object.bbox_px = b;
    }
    objects.push_back(std::move(object));
  }
  return objects;
}

std::vector<VisionObject> describe_objects(const VisionConfig& config,
                                           const std::filesystem::path& image) {
  if (config.base_url.empty() || config.model.empty()) {
    throw std::invalid_argument(
        "no vision-language model: set models.vision_url and models.vision_model in the config "
        "(docs/perception.md)");
  }
  refuse_secrets_in_url(config.base_url, config.api_key_env, "vision model", "vision_api_key_env");
  std::error_code error;
  const auto size = std::filesystem::file_size(image, error);
  if (error || !std::filesystem::is_regular_file(image)) {
    throw std::runtime_error(image.string() + ": cannot be read (not a regular file)");
  }
  if (static_cast<std::int64_t>(size) > config.max_image_bytes) {
    throw std::runtime_error(image.string() + ": " + std::to_string(size) +
                             " bytes, more than the " + std::to_string(config.max_image_bytes) +
                             " a request may carry");
  }
  std::ifstream in(image, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  if (!in && !in.eof()) throw std::runtime_error(image.string() + ": cannot be read");
  const bool png = bytes.starts_with("\x89PNG");
  const bool jpeg = bytes.starts_with("\xff\xd8\xff");
  if (!png && !jpeg) throw std::runtime_error(image.string() + ": not a PNG or JPEG image");
  const json request = {{"model", config.model},
                        {"temperature", 0},
                        {"response_format", {{"type", "json_object"}}},
                        {"messages",
                         {{{"role", "system"}, {"content", kPrompt}},
                          {{"role", "user"},
                           {"content",
                            {{{"type", "text"}, {"text", "List the objects in this image."}},
                             {{"type", "image_url"},
                              {"image_url",
                               {{"url", std::string("data:image/") + (png ? "png" : "jpeg") +
                                            ";base64," + base64(bytes)}}}}}}}}}};
  const std::string endpoint = normalised_base(config.base_url) + "/v1/chat/completions";
  const std::string where = "vision model " + url_without_secrets(endpoint) + " ('" + config.model +
                            "'), " + image.string() + ": ";
  JsonPoster poster(endpoint, config.policy, api_key_from(config.api_key_env), config.api_key_env);
  const HttpReply reply = poster.post(request.dump(), where);
  const json answer = json::parse(reply.body, nullptr, false);
  const json* content = nullptr;
  if (answer.is_object() && answer.contains("choices") && answer["choices"].is_array() &&
      !answer["choices"].empty() && answer["choices"][0].is_object() &&
      answer["choices"][0].contains("message") && answer["choices"][0]["message"].is_object()) {
    const json& message = answer["choices"][0]["message"];
    if (message.contains("content") && message["content"].is_string())
      content = &message["content"];
  }
  if (content == nullptr) {
    throw std::runtime_error(
        where + "malformed reply: no choices[0].message.content string: " + excerpt(reply.body));
  }
  try {
    return parse_vision_reply(content->get<std::string>());
  } catch (const std::runtime_error& failure) {
    throw std::runtime_error(where + failure.what());
  }
}

std::vector<int> pair_with_masks(const std::vector<VisionObject>& objects,
                                 const std::vector<perception::Mask>& masks) {
  // Each mask's pixel box (u_min, v_min, u_max, v_max), empty masks none.
  std::vector<std::optional<std::array<double, 4>>> boxes;
  for (const perception::Mask& mask : masks) {
    const std::optional<std::array<int, 4>> box = perception::pixel_box_of(mask);
    boxes.push_back(box ? std::optional(std::array<double, 4>{1.0 * (*box)[0], 1.0 * (*box)[1],
                                                              1.0 * (*box)[2], 1.0 * (*box)[3]})
                        : std::nullopt);
  }
  const auto iou = [](const std::array<double, 4>& a, const std::array<double, 4>& b) {
    const double w = std::min(a[2], b[2]) - std::max(a[0], b[0]);
    const double h = std::min(a[3], b[3]) - std::max(a[1], b[1]);
    if (w <= 0 || h <= 0) return 0.0;
    const double both = w * h;
    return both / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - both);
  };
  // Greedy on the best overlaps first: each object and each mask at most once.
  struct Candidate {
    double overlap;
    int object, mask;
  };
  std::vector<Candidate> candidates;
  for (std::size_t o = 0; o < objects.size(); ++o) {
    if (!objects[o].bbox_px) continue;
    for (std::size_t m = 0; m < boxes.size(); ++m) {
      if (!boxes[m]) continue;
      const double overlap = iou(*objects[o].bbox_px, *boxes[m]);
      if (overlap > 0.1) candidates.push_back({overlap, static_cast<int>(o), static_cast<int>(m)});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.overlap > b.overlap; });
  std::vector<int> paired(objects.size(), -1);
  std::vector<bool> used(masks.size(), false);
  for (const Candidate& c : candidates) {
    if (paired[static_cast<std::size_t>(c.object)] >= 0 || used[static_cast<std::size_t>(c.mask)])
      continue;
    paired[static_cast<std::size_t>(c.object)] = c.mask;
    used[static_cast<std::size_t>(c.mask)] = true;
  }
  return paired;
}

}  // namespace lost3dsg
