// lost3dsg eval --frames FILE --truth FILE [--profile P] [--config C] [--json]
// lost3dsg eval --suite paper|noise [--seeds N] ...
// The command line of the evaluation (docs/evaluation.md): its options, their checks, and calls
// into eval/: eval/run.h scores one scenario (a fresh database in a temporary folder unless --db
// names a new file to keep), eval/suites.h runs the paper's tables and the noise sweeps.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/images.h"
#include "cli/options.h"
#include "eval/run.h"
#include "eval/suites.h"
#include "eval/truth.h"

namespace lost3dsg::cli {

namespace {

struct EvalArgs {
  std::string frames, truth, db;
  ProfileOptions profile;
  bool json = false, footprint = false;
  int history_samples = 16;
  std::string suite;  //!< "paper", "noise"; empty: one scenario
  sim::SuiteOptions suite_options;
  std::string json_out;
};

void progress(const std::string& what) { std::fprintf(stderr, "eval: %s\n", what.c_str()); }

int run_suite(const EvalArgs& args) {
  const sim::ReportOptions report{args.json, args.json_out};
  sim::SuiteOptions options = args.suite_options;
  options.write_chart = chart_writer();
  if (args.suite == "paper")
    sim::report_paper_suite(options, report, std::cout, progress);
  else
    sim::report_noise_suite(options, report, std::cout, progress);
  return 0;
}

int run_scenario(const EvalArgs& args) {
  const UpdateConfig config = args.profile.load();
  const sim::Truth truth = sim::read_truth_file(args.truth);
  const sim::ParsedStream stream =
      sim::read_stream(args.frames, truth, config.input, config.perception);
  sim::RunSettings settings;
  settings.history_samples = args.history_samples;
  settings.footprint = args.footprint;
  settings.keep_db = args.db;
  const sim::RunOutput run = sim::run_engine(stream, truth, config, settings);
  if (args.json) {
    std::cout << sim::run_json(run, truth, config).dump() << '\n';
  } else {
    sim::print_run(std::cout, run, config.profile);
  }
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* command = app.add_subcommand(
      "eval",
      "Score the engine on a scenario (frames + ground truth) with docs/evaluation.md's metrics");
  command->footer(
      "The frames are ingested into a fresh database in a temporary folder, removed afterwards\n"
      "(--db keeps it). Metrics: detections, deletions, updates, updates_same_id, final P/R/F1\n"
      "and history F1 (time travel at sampled seqs); see docs/evaluation.md.\n"
      "--suite paper generates levels 1..3 over several seeds, runs the paper and default\n"
      "profiles and the LSF ablation, and prints the paper's Table 1 and Table 2 beside the\n"
      "paper's numbers; --suite noise sweeps the miss, paraphrase and unknown-attribute\n"
      "rates (--plots DIR: PNGs).\n"
      "Examples: lost3dsg sim --level 2 --seed 7 --out /tmp/l2 &&\n"
      "          lost3dsg eval --frames /tmp/l2/frames.jsonl --truth /tmp/l2/truth.json --json\n"
      "          lost3dsg eval --suite paper --seeds 5");
  auto* frames = command
                     ->add_option("--frames", args->frames,
                                  "frames.jsonl (docs/ingest-format.md, with truth tags)")
                     ->check(CLI::ExistingFile);
  auto* truth = command->add_option("--truth", args->truth, "truth.json (docs/evaluation.md)")
                    ->check(CLI::ExistingFile);
  args->profile.add_to(*command);
  command->add_flag("--json", args->json, "print the report as JSON");
  command->add_flag("--footprint", args->footprint, "also measure bytes per stored object");
  command
      ->add_option("--history-samples", args->history_samples,
                   "seqs at which time travel is scored")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  command->add_option("--db", args->db, "keep the database in this new file");
  auto* suite =
      command->add_option("--suite", args->suite, "run generated scenarios instead: paper or noise")
          ->check(CLI::IsMember({"paper", "noise"}));
  suite->excludes(frames)->excludes(truth);
  // A suite compares built-in profiles (--profiles): a profile or thresholds of one run would
  // be ignored there, so they are refused.
  suite->excludes(command->get_option("--profile"))->excludes(command->get_option("--config"));
  command
      ->add_option("--seeds", args->suite_options.seeds,
                   "suite: seeds per level (paper 5, noise 3)")
      ->check(CLI::Range(1, 1000));
  command->add_option("--levels", args->suite_options.levels, "suite: levels")
      ->check(CLI::Range(1, 3))
      ->delimiter(',');
  command->add_option("--noise", args->suite_options.noise, "suite: noise preset of the scenarios")
      ->check(CLI::IsMember({"none", "low", "default", "high"}))
      ->capture_default_str();
  command->add_option("--profiles", args->suite_options.profiles, "suite: profiles to compare")
      ->delimiter(',');
  command->add_flag("!--no-ablation", args->suite_options.ablation,
                    "suite paper: skip the LSF ablation");
  command->add_option("--plots", args->suite_options.plots,
                      "suite noise: write PNG plots into this folder");
  command->add_option("--json-out", args->json_out, "suite: also write the JSON report here");
  command->callback([args, &exit_status] {
    if (args->suite.empty() && (args->frames.empty() || args->truth.empty()))
      throw CLI::RequiredError("--frames and --truth (or --suite)");
    exit_status =
        guarded([&] { return args->suite.empty() ? run_scenario(*args) : run_suite(*args); });
  });
}

}  // namespace lost3dsg::cli
