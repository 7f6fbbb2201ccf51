// engine/base/data_dir.h: where the model files live.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "engine/base/process.h"

namespace lost3dsg {

//! The data folder, the first of:
//!  1. $LOST3DSG_DATA if set and non-empty;
//!  2. <folder of the running program>/../share/lost3dsg/data if that folder exists: for a
//!     program installed in <prefix>/bin, <prefix>/share/lost3dsg/data, which the install makes
//!     (empty; docs/install.md). The program's path is running_program()'s;
//!  3. the checkout's data/ folder that setup.sh fills, fixed at build time
//!     (LOST3DSG_DEFAULT_DATA_DIR), so that programs in the build tree find it.
//! The folder may not exist; loaders report a missing file by its full path.
inline std::filesystem::path data_dir() {
  const char* env = std::getenv("LOST3DSG_DATA");
  if (env != nullptr && *env != '\0') return env;
  const std::filesystem::path program = running_program();
  if (!program.empty()) {
    std::filesystem::path installed =
        (program.parent_path() / ".." / "share" / "lost3dsg" / "data").lexically_normal();
    std::error_code error;
    if (std::filesystem::is_directory(installed, error)) return installed;
  }
  return LOST3DSG_DEFAULT_DATA_DIR;
}

}  // namespace lost3dsg
