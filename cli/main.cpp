#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli/commands.h"

namespace lost3dsg::cli {

namespace {
struct Registration {
  const char* name;
  AddCommand add;
};
std::vector<Registration>& registry() {
  static std::vector<Registration> all;
  return all;
}
}  // namespace

bool register_command(const char* name, AddCommand add) {
  registry().push_back({name, add});
  return true;
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "lost3dsg: error: %s\n", error.what());
    return 1;
  }
}

}  // namespace lost3dsg::cli

int main(int argc, char** argv) {
  using namespace lost3dsg::cli;
  // SQLite allocates and frees ~90 KB per write statement (its statement journal bitmap); with
  // glibc's default 128 KB trim threshold every free shrank the heap and the next statement grew
  // it again. Keeping 64 MB made ingest 5x faster (10.4 s -> 2.1 s for 1,000 frames).
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  CLI::App app{"lost3dsg: a persistent spatio-semantic scene graph database for robots"};
  // LOST3DSG_VERSION: the project's version in CMakeLists.txt (cmake/install.cmake).
  app.set_version_flag("--version", "lost3dsg " LOST3DSG_VERSION);
  app.require_subcommand(1);
  auto commands = registry();
  std::sort(commands.begin(), commands.end(), [](const Registration& a, const Registration& b) {
    return std::string(a.name) < b.name;
  });
  int exit_status = 0;
  for (const Registration& command : commands) command.add(app, exit_status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    // CLI11 reports --help as a "success" parse error; usage errors exit 2 (docs/export-format.md).
    int status = app.exit(error);
    return status == 0 ? 0 : 2;
  }
  return exit_status;
}
