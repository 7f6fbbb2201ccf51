// cli/commands.h: every cli/cmd_*.cpp registers its subcommand here; main() builds the app.
// Contract: a command's run function returns the process exit status (docs/export-format.md):
// 0 success, 1 rejected input or failed query, 2 usage error. An exception escaping it is
// printed as "lost3dsg: error: <what>" and exits 1.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace lost3dsg::cli {

//! Adds one subcommand to `app`; its callback stores its exit status in `exit_status`.
using AddCommand = void (*)(CLI::App& app, int& exit_status);

//! Registers a subcommand; call from a namespace-scope initializer in the command's file:
//!   [[maybe_unused]] const bool registered = register_command("export", add_export_command);
bool register_command(const char* name, AddCommand add);

//! Runs `body` and maps its outcome to an exit status (exceptions: message, status 1).
int guarded(const std::function<int()>& body);

}  // namespace lost3dsg::cli
