#include "ingest/perception_module.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace lost3dsg {

namespace {

const perception::Module* load() {
  std::vector<std::string> paths;
  if (const char* chosen = std::getenv("LOST3DSG_PERCEPTION_MODULE"); chosen && *chosen) {
    paths.emplace_back(chosen);
  }
  // Installed: PREFIX/bin/lost3dsg finds PREFIX/LIBDIR/lost3dsg/, wherever PREFIX is.
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) paths.push_back((self.parent_path() / ".." / LOST3DSG_PERCEPTION_INSTALLED).string());
  paths.emplace_back(LOST3DSG_PERCEPTION_BUILD_PATH);
  std::string failures;
  for (const std::string& path : paths) {
    void* library = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) {
      failures += (failures.empty() ? " " : "; ") + std::string(dlerror());
      continue;
    }
    using Entry = const perception::Module* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(library, "lost3dsg_perception_module_v1"));
    if (entry == nullptr) {
      failures += (failures.empty() ? " " : "; ") + path + ": lacks lost3dsg_perception_module_v1";
      continue;
    }
    return entry();  // the library stays loaded for the rest of the process
  }
  throw std::runtime_error("cannot load the perception module, which turns masks into boxes:" +
                           failures);
}

}  // namespace

const perception::Module& perception_module() {
  static const perception::Module* module = load();  // a failure throws again on the next call
  return *module;
}

}  // namespace lost3dsg
