// eval/suites.h: the evaluation suites of docs/evaluation.md, on scenarios the simulator generates
// (eval/scenario.h) and scores through the engine (eval/run.h):
// - the paper suite: levels x seeds x profiles (the paper's Table 1 beside the paper's numbers),
//   the LSF ablation pooled over levels (Table 2) and the memory footprint of level 2, seed 1;
// - the noise suite: sweeps of the miss, paraphrase and unknown-attribute rates, pooled over
//   levels and seeds, as markdown tables, PNG line charts and JSON.
// Deterministic: the same options give the same tallies, tables and JSON, except wall times
// (Tally::seconds, the suites' seconds). Errors: std::runtime_error from running the engine or
// writing a file, std::invalid_argument for a level outside 1..4 or an unknown noise preset; a
// config the LSF ablation cannot reweigh (or whose ablated run fails) does not fail the paper
// suite: the ablation stops and says why in ablation_error.
// Thread safety: none; the suites run the engine (eval/run.h): one thread at a time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "eval/chart.h"
#include "eval/run.h"
#include "eval/scenario.h"
#include "eval/tally.h"

namespace lost3dsg::sim {

//! What a suite runs: for each level, seeds 1..seeds, every profile.
struct SuiteOptions {
  int seeds = 0;  //!< 0: the suite's default (paper 5, noise 3)
  std::vector<int> levels = {1, 2, 3};
  std::string noise = "default";  //!< a noise_preset() name: the scenarios' (the sweeps' base)
  std::vector<std::string> profiles = {"paper", "default"};  //!< UpdateConfig::builtin names
  bool ablation = true;     //!< paper: also the LSF ablation (Table 2)
  std::string plots;        //!< noise: write noise-<sweep>.png into this folder; empty: none
  ChartWriter write_chart;  //!< how the plots are drawn; needed with `plots`
};

//! Where a suite's report goes besides the output stream.
struct ReportOptions {
  bool json = false;     //!< one line of JSON on the stream instead of the markdown tables
  std::string json_out;  //!< also write the JSON report (indented) to this file; empty: none
};

//! Told the name of each scenario as its runs start (the noise suite prefixes the sweep and its
//! value: "miss-rate 0.10 level2-seed1"). May be empty.
using Progress = std::function<void(const std::string& what)>;

// ---- the paper suite --------------------------------------------------------------------------

struct PaperSuite {
  SuiteOptions options;
  int seeds = 0;                                               //!< the seeds actually run per level
  std::map<std::string, std::map<int, Tally>> table1;          //!< [profile][level]
  std::map<std::string, std::map<std::string, Tally>> table2;  //!< [profile][ablation variant]
  std::map<std::string, nlohmann::json> footprints;  //!< [profile]: footprint_json of level 2
  std::string ablation_error;  //!< why the ablation stopped; empty: it ran (or was not asked)
  double seconds = 0;
};

//! Runs the paper suite. Throws when a scenario cannot be generated or run.
PaperSuite run_paper_suite(const SuiteOptions& options, const Progress& progress = {});
//! {"suite": "paper", "seeds", "noise", "seconds", "table1", "table2", "footprint",
//! "ablation_error" (if any)}; tallies as Tally::to_json.
nlohmann::json to_json(const PaperSuite& suite);
//! Markdown: Table 1 and (with the ablation) Table 2 beside the paper's numbers, the footprint
//! table, and the count of scenarios with the time.
void print_paper_suite(std::ostream& out, const PaperSuite& suite);
//! Runs the suite, writes report.json_out, then prints the tables or the JSON to `out`.
void report_paper_suite(const SuiteOptions& options, const ReportOptions& report, std::ostream& out,
                        const Progress& progress = {});

// ---- the noise suite --------------------------------------------------------------------------

//! One axis of the noise sweep: every value, the others at the options' noise preset.
struct SweepResult {
  std::string name;  //!< the sim option: "miss-rate", "paraphrase-rate", "unknown-rate"
  std::vector<double> values;
  //! [profile]: (value, tally over levels and seeds), one per value and occurrence of the
  //! profile in SuiteOptions::profiles.
  std::map<std::string, std::vector<std::pair<double, Tally>>> by_profile;
  std::filesystem::path png;  //!< the plot written; empty without SuiteOptions::plots
};

struct NoiseSuite {
  SuiteOptions options;
  int seeds = 0;
  std::vector<SweepResult> sweeps;
  double seconds = 0;
};

//! Runs the sweeps in turn; with `tables`, writes each sweep's markdown table (and the link to
//! its plot) there as soon as the sweep is done. Throws when a scenario cannot be generated or
//! run, or a plot cannot be written.
NoiseSuite run_noise_suite(const SuiteOptions& options, const Progress& progress = {},
                           std::ostream* tables = nullptr);
//! {"suite": "noise", "seeds", "seconds", "sweeps": {sweep: {profile: [{"value", "tally"}]}}}.
nlohmann::json to_json(const NoiseSuite& suite);
//! Runs the suite (tables streamed to `out` unless report.json), writes report.json_out, then
//! prints the time or the JSON to `out`.
void report_noise_suite(const SuiteOptions& options, const ReportOptions& report, std::ostream& out,
                        const Progress& progress = {});

// ---- building blocks --------------------------------------------------------------------------

//! A generated scenario and its stream, parsed.
struct GeneratedRun {
  Scenario scenario;
  ParsedStream stream;
};
GeneratedRun generate_run(int level, std::uint64_t seed, const NoiseOptions& noise);

//! The truth's objects outside the support layer.
int object_count(const Truth& truth);

//! Writes report.dump(1) and a newline to `path` (nothing when `path` is empty). Throws
//! std::runtime_error naming the file when it cannot be written.
void write_json_report(const nlohmann::json& report, const std::string& path);

//! The noise preset `name`; throws std::invalid_argument naming it when there is none.
NoiseOptions suite_noise(const std::string& name);

}  // namespace lost3dsg::sim
