// lost3dsg-images: the pictures that need OpenCV, drawn for `lost3dsg` (cli/images.h) so that no
// other command loads it (docs/architecture.md, "Two programs"):
//   lost3dsg-images map DB FILE.png --revision R [--since S] [--camera-path] [--view-cones]
//   lost3dsg-images chart CHART.json FILE.png       (CHART.json: eval/chart.h's to_json)
// Exit status 0 when the file is written, 1 with "lost3dsg-images: error: ..." on standard
// error when it is not, 2 for arguments it does not take.
#include <charconv>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/draw/scene_drawing.h"
#include "engine/store/store.h"
#include "eval/plot.h"

namespace {

using namespace lost3dsg;

int usage() {
  std::fputs(
      "usage: lost3dsg-images map DB FILE.png --revision R [--since S] [--camera-path] "
      "[--view-cones]\n       lost3dsg-images chart CHART.json FILE.png\n",
      stderr);
  return 2;
}

std::int64_t revision_number(std::string_view option, const std::string& text) {
  std::int64_t number = -1;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), number);
  if (error != std::errc() || end != text.data() + text.size() || number < 0)
    throw std::invalid_argument(std::string(option) + ": not a revision: " + text);
  return number;
}

int draw_map(const std::vector<std::string>& args) {
  if (args.size() < 3) return usage();
  DrawOptions options;
  bool revision_given = false;
  for (std::size_t n = 3; n < args.size(); ++n) {
    if (args[n] == "--camera-path") {
      options.camera_path = true;
    } else if (args[n] == "--view-cones") {
      options.view_cones = true;
    } else if ((args[n] == "--revision" || args[n] == "--since") && n + 1 < args.size()) {
      const std::int64_t number = revision_number(args[n], args[n + 1]);
      if (args[n] == "--since") {
        options.since = number;
      } else {
        options.revision = number;
        revision_given = true;
      }
      ++n;
    } else {
      return usage();
    }
  }
  if (!revision_given) return usage();
  Store store = Store::open(args[1], OpenMode::kReadOnly);
  write_map(store, options, args[2]);
  return 0;
}

int draw_chart(const std::vector<std::string>& args) {
  if (args.size() != 3) return usage();
  std::ifstream in(args[1]);
  if (!in) throw std::runtime_error(args[1] + ": cannot read");
  sim::write_line_chart(sim::chart_from_json(nlohmann::json::parse(in)), args[2]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + std::min(argc, 1), argv + argc);
  try {
    if (!args.empty() && args[0] == "map") return draw_map(args);
    if (!args.empty() && args[0] == "chart") return draw_chart(args);
    return usage();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "lost3dsg-images: error: %s\n", error.what());
    return 1;
  }
}
