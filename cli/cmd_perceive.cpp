// lost3dsg perceive IMAGE... [--mask FILE]... [--config FILE]
// Asks the configured vision-language model (models.vision_url, ingest/vlm_adapter.h) for the
// objects in each image and prints, per image, one JSON line {"image": ..., "detections": [...]}
// whose detections a frame line takes as they are (docs/ingest-format.md): label, color,
// material, description, and each object's mask (one of --mask, paired by overlap) or else the
// pixel box the model gave. The API key is read from the variable models.vision_api_key_env
// names and is never printed.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/image/png.h"
#include "ingest/vlm_adapter.h"

namespace lost3dsg::cli {

namespace {

struct PerceiveArgs {
  std::vector<std::string> images;
  std::vector<std::string> masks;
  ProfileOptions profile;
};

perception::Mask read_mask(const std::string& file) {
  image::PngImage png = image::read_png(file);
  if (png.bits != 8 || png.channels != 1) {
    throw std::runtime_error(file + ": a mask must be an 8-bit single-channel PNG");
  }
  return {png.rows, png.cols, std::move(png.samples8)};
}

int run_perceive(const PerceiveArgs& args) {
  const UpdateConfig config = args.profile.load();
  const ModelsConfig& models = config.models;
  VisionConfig vision;
  vision.base_url = models.vision_url;
  vision.model = models.vision_model;
  vision.api_key_env = models.vision_api_key_env;
  std::vector<perception::Mask> masks;
  for (const std::string& file : args.masks) masks.push_back(read_mask(file));
  if (!masks.empty() && args.images.size() != 1) {
    throw std::invalid_argument("--mask pairs masks with the objects of one image; " +
                                std::to_string(args.images.size()) + " were given");
  }
  for (const std::string& image : args.images) {
    const std::vector<VisionObject> objects = describe_objects(vision, image);
    const std::vector<int> paired = pair_with_masks(objects, masks);
    nlohmann::json detections = nlohmann::json::array();
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const VisionObject& o = objects[i];
      nlohmann::json d = {{"label", o.label}};
      for (const auto& [name, value] : {std::pair{"color", &o.color},
                                        {"material", &o.material},
                                        {"description", &o.description}}) {
        if (*value) d[name] = **value;
      }
      if (paired[i] >= 0) {
        d["mask"] = args.masks[static_cast<std::size_t>(paired[i])];
      } else if (o.bbox_px) {
        d["bbox_px"] = *o.bbox_px;
      }
      detections.push_back(d);
    }
    std::cout << nlohmann::json{{"image", image}, {"detections", detections}}.dump() << '\n';
  }
  return 0;
}

}  // namespace

void add_perceive_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<PerceiveArgs>();
  CLI::App* command = app.add_subcommand(
      "perceive", "Ask the configured vision-language model for the objects in images");
  command->footer(
      "Needs a config (--config FILE) with models.vision_url and models.vision_model: an\n"
      "OpenAI-compatible chat-completions server; its key in the environment variable that\n"
      "models.vision_api_key_env names (default LOST3DSG_VISION_API_KEY). Prints one JSON line\n"
      "per image: {\"image\": ..., \"detections\": [...]}, for a frame's \"detections\".\n"
      "Example: lost3dsg perceive rgb/000042.png --mask masks/000042_0.png --config vlm.json");
  command->add_option("images", args->images, "PNG or JPEG colour images")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--mask", args->masks, "a segmenter's mask (8-bit PNG) of the one image")
      ->check(CLI::ExistingFile);
  args->profile.add_to(*command);
  command->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_perceive(*args); }); });
}

}  // namespace lost3dsg::cli
