// lost3dsg embed [TEXT...] [--model-url URL --model NAME [--api-key-env VAR] | --config FILE]
// Prints one JSON line per text: {"model":...,"text":...,"embedding":[...]} (docs/embeddings.md).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>

#include "cli/commands.h"
#include "engine/tracking/similarity_models.h"
#include "engine/tracking/update_config.h"

namespace lost3dsg::cli {

namespace {

// Texts read from standard input are embedded and printed this many at a time, so that a long
// stream starts printing at once and is never held in memory whole.
constexpr std::size_t kStdinBatch = 64;

struct EmbedArgs {
  std::vector<std::string> texts;
  std::string model_url;
  std::string model;
  std::string api_key_env = ModelsConfig{}.embedding_api_key_env;
  std::string config_file;
};

// JSON text of a string; invalid UTF-8 bytes become U+FFFD rather than an error.
std::string json_string(const std::string& text) {
  return nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void print_embeddings(SentenceEncoder& encoder, std::span<const std::string> texts) {
  const std::vector<std::vector<float>> vectors = encoder.embed(texts);
  const std::string model = json_string(encoder.model_id());
  for (std::size_t t = 0; t < texts.size(); ++t) {
    std::string line =
        "{\"model\":" + model + ",\"text\":" + json_string(texts[t]) + ",\"embedding\":[";
    char number[32];
    for (std::size_t i = 0; i < vectors[t].size(); ++i) {
      std::snprintf(number, sizeof number, "%s%.6g", i == 0 ? "" : ",", vectors[t][i]);
      line += number;
    }
    line += "]}\n";
    std::fwrite(line.data(), 1, line.size(), stdout);
  }
  std::fflush(stdout);
}

int run_embed(const EmbedArgs& args) {
  ModelsConfig config = UpdateConfig::load("default", args.config_file).models;
  if (!args.model_url.empty()) {
    config.embedding_url = args.model_url;
    config.embedding_model = args.model;
    config.embedding_api_key_env = args.api_key_env;
  }
  std::unique_ptr<SentenceEncoder> encoder;
  try {
    encoder = sentence_encoder(config);
  } catch (const std::invalid_argument& error) {  // a bad --model-url or --model
    std::fprintf(stderr, "lost3dsg: error: %s\n", error.what());
    return 2;
  }
  if (!args.texts.empty()) {
    print_embeddings(*encoder, args.texts);
    return 0;
  }
  std::vector<std::string> batch;
  for (std::string line; std::getline(std::cin, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    batch.push_back(std::move(line));
    if (batch.size() == kStdinBatch) {
      print_embeddings(*encoder, batch);
      batch.clear();
    }
  }
  if (!batch.empty()) print_embeddings(*encoder, batch);
  return 0;
}

}  // namespace

void add_embed_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<EmbedArgs>();
  CLI::App* command = app.add_subcommand(
      "embed", "Print the sentence embedding of each text as a JSON line (model, text, embedding)");
  command->footer(
      "Without TEXT, reads one text per line from standard input. The offline model\n"
      "(all-MiniLM-L6-v2, 4-bit) is the default; --model-url uses an OpenAI-compatible\n"
      "/v1/embeddings server, --config the \"models\" group (or the flat embedding_* keys)\n"
      "of a scene update config.\n"
      "Example: lost3dsg embed \"a red ceramic mug\" --model-url http://127.0.0.1:8080 "
      "--model nomic-embed-text");
  command->add_option("TEXT", args->texts, "texts to embed (none: standard input)");
  auto* url = command->add_option("--model-url", args->model_url,
                                  "root of an OpenAI-compatible embedding server");
  auto* model = command->add_option("--model", args->model, "the server's model name");
  auto* key = command
                  ->add_option("--api-key-env", args->api_key_env,
                               "NAME of the environment variable holding the server's API key")
                  ->capture_default_str();
  auto* config = command
                     ->add_option("--config", args->config_file,
                                  "JSON config whose models group (embedding_url, "
                                  "embedding_model, embedding_api_key_env) names the model")
                     ->check(CLI::ExistingFile);
  url->needs(model);
  model->needs(url);
  key->needs(url);
  config->excludes(url);
  command->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_embed(*args); }); });
}

}  // namespace lost3dsg::cli
