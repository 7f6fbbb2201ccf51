// The noise suite (eval/suites.h): sweeps of noise rates, as tables, plots and JSON.
#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "eval/format.h"
#include "eval/suites.h"

namespace lost3dsg::sim {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// One axis of the noise sweep.
struct Sweep {
  const char* name;  //!< the sim option
  std::vector<double> values;
  double NoiseOptions::*field = nullptr;
  double WordingNoise::*wording = nullptr;
};

const std::vector<Sweep>& sweeps() {
  static const std::vector<Sweep> kSweeps = {
      {"miss-rate", {0.0, 0.1, 0.2, 0.3, 0.4, 0.5}, &NoiseOptions::miss_rate, nullptr},
      {"paraphrase-rate", {0.0, 0.25, 0.5, 0.75, 1.0}, nullptr, &WordingNoise::paraphrase_rate},
      {"unknown-rate", {0.0, 0.1, 0.2, 0.3, 0.4}, nullptr, &WordingNoise::unknown_rate},
  };
  return kSweeps;
}

//! Every value of the sweep, over levels x seeds x profiles.
SweepResult run_sweep(const Sweep& sweep, const SuiteOptions& options, int seeds,
                      const Progress& progress) {
  SweepResult out{sweep.name, sweep.values, {}, {}};
  for (double value : sweep.values) {
    NoiseOptions noise = suite_noise(options.noise);
    if (sweep.field) noise.*sweep.field = value;
    if (sweep.wording) noise.wording.*sweep.wording = value;
    std::map<std::string, Tally> tallies;
    for (int level : options.levels)
      for (int seed = 1; seed <= seeds; ++seed) {
        const GeneratedRun g = generate_run(level, static_cast<std::uint64_t>(seed), noise);
        if (progress)
          progress(std::string(sweep.name) + " " + fixed(value, 2) + " " + g.scenario.name);
        for (const std::string& profile : options.profiles)
          tallies[profile].add(
              run_engine(g.stream, g.scenario.truth, UpdateConfig::builtin(profile), {}),
              object_count(g.scenario.truth));
      }
    for (const std::string& profile : options.profiles)
      out.by_profile[profile].emplace_back(value, tallies[profile]);
  }
  return out;
}

void print_sweep_table(std::ostream& out, const SweepResult& sweep, const SuiteOptions& options,
                       int seeds) {
  out << "\n## " << sweep.name << " (levels pooled, " << seeds << " seeds)\n\n| " << sweep.name
      << " |";
  for (const std::string& p : options.profiles) out << " `" << p << "` deletions / updates / F1 |";
  out << "\n|---|";
  for (std::size_t i = 0; i < options.profiles.size(); ++i) out << "---|";
  out << '\n';
  for (std::size_t i = 0; i < sweep.values.size(); ++i) {
    out << "| " << fixed(sweep.values[i], 2) << " |";
    for (const std::string& p : options.profiles) {
      const Tally& t = sweep.by_profile.at(p)[i].second;
      out << " " << rate(t.deletions) << " / " << rate(t.updates) << " / "
          << fixed(t.mean(t.final_f1)) << " |";
    }
    out << '\n';
  }
}

//! Deletions, updates and final F1 against the swept value: colour by metric, dashes for the
//! paper profile.
Chart sweep_chart(const SweepResult& sweep, const std::vector<std::string>& profiles) {
  Chart chart{"lost3dsg: metrics against " + sweep.name, sweep.name, "score", 0, 1, {}};
  const auto share = [](const Count& c) { return c.total ? double(c.hit) / c.total : 0.0; };
  for (const std::string& p : profiles) {
    Series deletions{p + " deletions", {}, p == "paper", 0};
    Series updates{p + " updates", {}, p == "paper", 1};
    Series f1{p + " final F1", {}, p == "paper", 2};
    for (const auto& [value, t] : sweep.by_profile.at(p)) {
      deletions.points.emplace_back(value, share(t.deletions));
      updates.points.emplace_back(value, share(t.updates));
      f1.points.emplace_back(value, t.mean(t.final_f1));
    }
    chart.series.push_back(deletions);
    chart.series.push_back(updates);
    chart.series.push_back(f1);
  }
  return chart;
}

}  // namespace

NoiseSuite run_noise_suite(const SuiteOptions& options, const Progress& progress,
                           std::ostream* tables) {
  if (!options.plots.empty() && !options.write_chart)
    throw std::invalid_argument("the noise suite's plots need SuiteOptions::write_chart");
  const auto start = std::chrono::steady_clock::now();
  NoiseSuite suite;
  suite.options = options;
  suite.seeds = options.seeds > 0 ? options.seeds : 3;
  for (const Sweep& sweep : sweeps()) {
    SweepResult& result =
        suite.sweeps.emplace_back(run_sweep(sweep, options, suite.seeds, progress));
    if (tables) print_sweep_table(*tables, result, options, suite.seeds);
    if (options.plots.empty()) continue;
    fs::create_directories(options.plots);
    result.png = fs::path(options.plots) / ("noise-" + result.name + ".png");
    options.write_chart(sweep_chart(result, options.profiles), result.png);
    if (tables) *tables << "\n![" << result.name << "](" << result.png.filename().string() << ")\n";
  }
  suite.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return suite;
}

json to_json(const NoiseSuite& suite) {
  json report = {{"suite", "noise"}, {"seeds", suite.seeds}, {"seconds", suite.seconds}};
  for (const SweepResult& sweep : suite.sweeps)
    for (const std::string& p : suite.options.profiles)
      for (const auto& [value, t] : sweep.by_profile.at(p))
        report["sweeps"][sweep.name][p].push_back({{"value", value}, {"tally", t.to_json()}});
  return report;
}

void report_noise_suite(const SuiteOptions& options, const ReportOptions& report, std::ostream& out,
                        const Progress& progress) {
  const NoiseSuite suite = run_noise_suite(options, progress, report.json ? nullptr : &out);
  const json result = to_json(suite);
  write_json_report(result, report.json_out);
  if (report.json) {
    out << result.dump() << '\n';
  } else {
    out << "\n" << fixed(suite.seconds, 0) << " s\n";
  }
}

}  // namespace lost3dsg::sim
