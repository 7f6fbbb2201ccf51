#include "cli/images.h"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/base/process.h"

namespace lost3dsg::cli {

namespace {

namespace fs = std::filesystem;

//! lost3dsg-images beside the running program; throws when it is not there.
fs::path images_program() {
  const fs::path self = running_program();
  fs::path program = self.parent_path() / "lost3dsg-images";
  if (self.empty() || ::access(program.c_str(), X_OK) != 0)
    throw std::runtime_error("lost3dsg-images, which draws maps and charts, is not beside " +
                             (self.empty() ? std::string("lost3dsg") : self.string()) +
                             " (install both programs)");
  return program;
}

//! Runs lost3dsg-images with `args` for `file`; throws when it fails.
void run_images(std::vector<std::string> args, const fs::path& file) {
  const fs::path program = images_program();
  args.insert(args.begin(), "lost3dsg-images");
  const int status = run_program(program, args);
  if (status != 0)
    throw std::runtime_error(file.string() + ": not drawn (lost3dsg-images exit status " +
                             std::to_string(status) + ")");
}

}  // namespace

MapWriter map_writer() {
  return [](Store& store, const DrawOptions& options, const fs::path& file) {
    check_map_file(file);
    std::vector<std::string> args = {"map", store.path().string(), file.string(), "--revision",
                                     std::to_string(options.revision)};
    if (options.since) args.insert(args.end(), {"--since", std::to_string(*options.since)});
    if (options.camera_path) args.emplace_back("--camera-path");
    if (options.view_cones) args.emplace_back("--view-cones");
    run_images(std::move(args), file);
  };
}

sim::ChartWriter chart_writer() {
  return [](const sim::Chart& chart, const fs::path& png) {
    const TemporaryFile request(sim::to_json(chart).dump(), ".json");
    run_images({"chart", request.path().string(), png.string()}, png);
  };
}

}  // namespace lost3dsg::cli
