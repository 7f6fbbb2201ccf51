// lost3dsg models status | convert : the offline models in the data folder.
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "cli/commands.h"
#include "engine/base/data_dir.h"
#include "engine/embedding/minilm.h"
#include "engine/similarity/word_vectors.h"
#include "engine/similarity/wordnet.h"

namespace lost3dsg::cli {

namespace {

namespace fs = std::filesystem;

struct ModelsArgs {
  bool force = false;
};

// Each model: its file, how to check it, and how to make it from the download.
struct ModelFile {
  const char* name;
  fs::path file;
  void (*check)(const fs::path&);
  void (*convert)();
};

std::vector<ModelFile> model_files() {
  return {
      {"word vectors (GloVe 6B 100d)", WordVectors::default_path(),
       [](const fs::path& file) {
         if (!WordVectors::load(file).read_from_index()) {
           throw std::runtime_error(WordVectors::index_path(file).string() + ": missing or stale");
         }
       },
       [] { convert_wink_json(default_wink_json_path(), WordVectors::default_path()); }},
      {"sentence model (all-MiniLM-L6-v2, 4-bit)", default_minilm_model_file(),
       [](const fs::path& file) { MiniLm::load(file); },
       [] { convert_minilm_onnx(default_minilm_onnx_dir(), default_minilm_model_file()); }},
  };
}

int run_status() {
  int missing = 0;
  std::printf("data folder: %s (set LOST3DSG_DATA to use another)\n", data_dir().c_str());
  for (const ModelFile& model : model_files()) {
    try {
      model.check(model.file);
      std::printf("ok       %s: %s\n", model.name, model.file.c_str());
    } catch (const std::exception& error) {
      ++missing;
      std::printf("MISSING  %s: %s\n", model.name, error.what());
    }
  }
  std::printf("%s  WordNet: %s\n", WordNet::shared_default() ? "ok     " : "MISSING",
              WordNet::default_dir().c_str());
  if (missing > 0) std::printf("run ./setup.sh (or: lost3dsg models convert) to make them\n");
  return missing > 0 ? 1 : 0;
}

int run_convert(const ModelsArgs& args) {
  for (const ModelFile& model : model_files()) {
    if (!args.force) {
      try {
        model.check(model.file);
        std::fprintf(stderr, "models: %s: present\n", model.file.c_str());
        continue;
      } catch (const std::exception&) {  // missing or damaged: convert again
      }
    }
    std::fprintf(stderr, "models: converting %s into %s\n", model.name, model.file.c_str());
    model.convert();
    model.check(model.file);
  }
  return 0;
}

}  // namespace

void add_models_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<ModelsArgs>();
  CLI::App* command = app.add_subcommand(
      "models",
      "Check or make the offline models in the data folder (status names it; docs/install.md)");
  command->require_subcommand(1);
  CLI::App* status =
      command->add_subcommand("status", "Check every model file (exit 1 if any is missing)");
  status->callback([&exit_status] { exit_status = guarded(run_status); });
  CLI::App* convert = command->add_subcommand(
      "convert", "Convert the downloads (scripts/fetch-models.sh) into the engine's model files");
  convert->add_flag("--force", args->force, "convert even if a valid file is present");
  convert->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_convert(*args); }); });
}

}  // namespace lost3dsg::cli
