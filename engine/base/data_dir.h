// engine/base/data_dir.h: where the model files live.
#pragma once

#include <cstdlib>
#include <filesystem>

namespace lost3dsg {

//! The data folder: $LOST3DSG_DATA if set and non-empty, else the checkout's data/ folder that
//! setup.sh fills. The folder may not exist; loaders report a missing file by its full path.
inline std::filesystem::path data_dir() {
  const char* env = std::getenv("LOST3DSG_DATA");
  if (env != nullptr && *env != '\0') return env;
  return LOST3DSG_DEFAULT_DATA_DIR;
}

}  // namespace lost3dsg
