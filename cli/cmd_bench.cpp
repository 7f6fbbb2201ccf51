// lost3dsg bench [--frames FILE | --level L --seed S] [--json]: ingest throughput, uncached and
// cached, against SQLite alone (eval/bench.h; docs/performance.md).
#include <fstream>
#include <iostream>

#include "cli/commands.h"
#include "cli/images.h"
#include "cli/options.h"
#include "eval/bench.h"
#include "eval/scenario.h"

namespace lost3dsg::cli {

namespace {

struct BenchArgs {
  std::string frames;
  int level = 4;
  unsigned long long seed = 1;
  bool json = false;
  int repeat = 1;
  std::int64_t window = 10000;
  std::string plot;
  ProfileOptions profile;
};

int run_bench_command(const BenchArgs& args) {
  sim::BenchOptions options;
  options.config = args.profile.load();
  options.repeat = args.repeat;
  options.window = args.window;
  if (!args.frames.empty()) {
    std::ifstream in(args.frames, std::ios::binary);
    if (!in) throw std::runtime_error(args.frames + ": cannot read");
    for (std::string line; std::getline(in, line);) options.lines.push_back(std::move(line));
    options.name = args.frames;
    options.base_dir = std::filesystem::path(args.frames).parent_path();
  } else {
    sim::ScenarioOptions scenario;
    scenario.level = args.level;
    scenario.seed = args.seed;
    sim::Scenario generated = sim::generate_scenario(scenario);
    options.lines = std::move(generated.lines);
    options.name = generated.name;
  }
  const sim::BenchReport report = sim::run_bench(options);
  if (!args.plot.empty()) chart_writer()(throughput_chart(report), args.plot);
  std::cout << (args.json ? to_json(report).dump(2) + "\n" : to_text(report));
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* command = app.add_subcommand(
      "bench",
      "Measure ingest throughput on a stream: uncached, cached, and against SQLite alone "
      "(docs/performance.md)");
  auto* frames =
      command->add_option("--frames", args->frames, "JSON Lines stream (default: a simulated one)");
  frames->check(CLI::ExistingFile);
  command->add_option("--level", args->level, "level of the simulated stream")
      ->check(CLI::Range(1, 4))
      ->excludes(frames);
  command->add_option("--seed", args->seed, "seed of the simulated stream")->excludes(frames);
  command->add_flag("--json", args->json, "print the report as JSON");
  command
      ->add_option("--repeat", args->repeat,
                   "replay the stream this many times in the cached and baseline passes, seqs "
                   "and stamps shifted (history grows, the world does not)")
      ->check(CLI::Range(1, 100000));
  command->add_option("--window", args->window, "lines per throughput window (default 10000)")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40));
  command->add_option("--plot", args->plot,
                      "draw the cached pass's frames/s per window as a PNG (by lost3dsg-images)");
  args->profile.add_to(*command);
  command->footer(
      "Three passes into fresh databases in a temporary folder: every description new, the same "
      "frames with the embedding cache filled, and a baseline that parses each line and inserts "
      "as many rows per frame by prepared statements, one transaction per frame. No figure is a "
      "pass or fail: compare them within one run.");
  command->callback(
      [args, &exit_status] { exit_status = guarded([&] { return run_bench_command(*args); }); });
}

}  // namespace lost3dsg::cli
