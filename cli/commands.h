// cli/commands.h: the subcommands, one per cli/cmd_*.cpp; main() adds them all to the app.
// Contract: a command's run function returns the process exit status (docs/export-format.md):
// 0 success, 1 rejected input or failed query, 2 usage error. An exception escaping it is
// printed as "lost3dsg: error: <what>" and exits 1.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace lost3dsg::cli {

//! Each adds one subcommand to `app`; its callback stores its exit status in `exit_status`.
//! A new command: its file, a line here and a line in main.cpp's list.
void add_bench_command(CLI::App& app, int& exit_status);
void add_check_command(CLI::App& app, int& exit_status);
void add_compact_command(CLI::App& app, int& exit_status);
void add_daemon_command(CLI::App& app, int& exit_status);
void add_draw_command(CLI::App& app, int& exit_status);
void add_embed_command(CLI::App& app, int& exit_status);
void add_eval_command(CLI::App& app, int& exit_status);
void add_export_command(CLI::App& app, int& exit_status);
void add_history_command(CLI::App& app, int& exit_status);
void add_import_command(CLI::App& app, int& exit_status);
void add_ingest_command(CLI::App& app, int& exit_status);
void add_models_command(CLI::App& app, int& exit_status);
void add_perceive_command(CLI::App& app, int& exit_status);
void add_query_command(CLI::App& app, int& exit_status);
void add_shell_command(CLI::App& app, int& exit_status);
void add_sim_command(CLI::App& app, int& exit_status);
void add_similarity_command(CLI::App& app, int& exit_status);

//! Runs `body` and maps its outcome to an exit status (exceptions: message, status 1).
int guarded(const std::function<int()>& body);

}  // namespace lost3dsg::cli
