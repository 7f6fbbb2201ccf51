// The paper suite (eval/suites.h): Table 1, the LSF ablation of Table 2, the footprint.
#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>

#include "eval/format.h"
#include "eval/suites.h"

namespace lost3dsg::sim {

namespace {

using nlohmann::json;

//! The LSF ablation of the paper's Table 2: which components keep their weight.
struct Ablation {
  const char* name;
  bool label, colour, material, description;
  double paper_deletions, paper_updates;  //!< the paper's numbers, averaged over levels
};
constexpr Ablation kAblations[] = {
    {"full LSF", true, true, true, true, 0.778, 0.944},
    {"without label", false, true, true, true, 0.556, 0.889},
    {"without description", true, true, true, false, 0.667, 0.667},
    {"without colour and material", true, false, false, true, 0.667, 0.778},
    {"description only", false, false, false, true, 0.444, 0.833},
    {"label only", true, false, false, false, 0.333, 0.556},
};

//! The weight of one LSF component ("label", ...) in a config's JSON: flat ("weight_label") or
//! nested by group ("lsf": {"weights": {"label": ...}}); nullopt when neither.
std::optional<double> weight_in(const json& config, const std::string& component) {
  const std::string flat = "weight_" + component;
  if (config.contains(flat)) return config[flat].get<double>();
  const json::json_pointer nested("/lsf/weights/" + component);
  if (config.contains(nested)) return config[nested].get<double>();
  return std::nullopt;
}

//! `base` with the dropped components' weights set to 0 and the others renormalised to sum 1.
UpdateConfig ablated(const UpdateConfig& base, const Ablation& a) {
  const json config = base.to_json();
  const char* components[] = {"label", "colour", "material", "description"};
  const bool kept[] = {a.label, a.colour, a.material, a.description};
  double weights[4], sum = 0;
  for (int i = 0; i < 4; ++i) {
    const std::optional<double> weight = weight_in(config, components[i]);
    if (!weight)
      throw std::runtime_error(std::string("the engine's config has no \"weight_") + components[i] +
                               "\": the LSF ablation needs the four weights");
    weights[i] = *weight;
    if (kept[i]) sum += weights[i];
  }
  if (sum <= 0) throw std::runtime_error(std::string("ablation \"") + a.name + "\": all weights 0");
  json overrides = json::object();  // flat keys: with_overrides takes them in either format
  for (int i = 0; i < 4; ++i)
    overrides[std::string("weight_") + components[i]] = kept[i] ? weights[i] / sum : 0.0;
  return UpdateConfig::with_overrides(base, overrides);
}

struct PaperLevel {
  int level, objects;
  Count detections, deletions, updates;
};
constexpr PaperLevel kPaperTable1[] = {
    {1, 3, {3, 3}, {3, 3}, {3, 3}},
    {2, 21, {20, 21}, {2, 3}, {1, 1}},
    {3, 9, {2, 3}, {2, 3}, {13, 14}},
};

//! The entry under `key`, or an empty one (for profiles or levels that have no runs).
template <typename Map>
const typename Map::mapped_type& entry_at(const Map& map, const typename Map::key_type& key) {
  static const typename Map::mapped_type kNone;
  const auto it = map.find(key);
  return it == map.end() ? kNone : it->second;
}

//! Every ablation variant of `base` on one scenario, into suite.table2; the full LSF is `full`,
//! already run. The first config that cannot be ablated stops the ablation for good.
void run_ablations(const GeneratedRun& g, int objects, const std::string& profile,
                   const UpdateConfig& base, const RunOutput& full, PaperSuite& suite) {
  const RunSettings settings;
  for (const Ablation& a : kAblations) {
    try {
      const UpdateConfig config = ablated(base, a);
      suite.table2[profile][a.name].add(
          a.label && a.colour && a.material && a.description
              ? full
              : run_engine(g.stream, g.scenario.truth, config, settings),
          objects);
    } catch (const std::runtime_error& error) {
      suite.ablation_error = error.what();
      break;
    }
  }
}

void print_table1(std::ostream& out, const PaperSuite& suite) {
  const SuiteOptions& o = suite.options;
  out << "## Table 1: detections, deletions, updates per level\n\n"
      << "Simulated: " << suite.seeds << " seeds per level (seeds 1.." << suite.seeds
      << "), noise preset \"" << o.noise << "\"; hit/total summed over seeds, F1 averaged. "
      << "Paper: one run on a TIAGo robot.\n\n"
      << "| level | source | objects | detections | deletions | updates | updates same id | "
         "false deletions | final F1 | history F1 |\n"
      << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const PaperLevel& paper : kPaperTable1) {
    if (std::find(o.levels.begin(), o.levels.end(), paper.level) == o.levels.end()) continue;
    out << "| " << paper.level << " | paper | " << paper.objects << " | " << cell(paper.detections)
        << " | " << cell(paper.deletions) << " | " << cell(paper.updates) << " | - | - | - | - |\n";
    for (const std::string& profile : o.profiles) {
      const Tally& t = entry_at(entry_at(suite.table1, profile), paper.level);
      out << "| " << paper.level << " | sim, `" << profile << "` | " << fixed(t.mean(t.objects), 1)
          << " | " << cell(t.detections) << " | " << cell(t.deletions) << " | " << cell(t.updates)
          << " | " << cell(t.same_id) << " | " << t.false_deletions << " | "
          << fixed(t.mean(t.final_f1), 3) << " | " << fixed(t.mean(t.history_f1), 3) << " |\n";
    }
  }
}

void print_table2(std::ostream& out, const PaperSuite& suite) {
  const std::vector<std::string>& profiles = suite.options.profiles;
  out << "\n## Table 2: LSF ablation (deletions / updates, pooled over levels)\n\n";
  if (!suite.ablation_error.empty()) {
    out << "Not available: " << suite.ablation_error << "\n";
    return;
  }
  out << "| LSF | paper |";
  for (const std::string& profile : profiles) out << " sim, `" << profile << "` |";
  for (const std::string& profile : profiles) out << " final F1, `" << profile << "` |";
  out << "\n|---|---|";
  for (std::size_t i = 0; i < 2 * profiles.size(); ++i) out << "---|";
  out << '\n';
  for (const Ablation& a : kAblations) {
    out << "| " << a.name << " | " << fixed(a.paper_deletions) << " / " << fixed(a.paper_updates)
        << " |";
    const std::string name = a.name;
    for (const std::string& profile : profiles) {
      const Tally& t = entry_at(entry_at(suite.table2, profile), name);
      out << " " << rate(t.deletions) << " / " << rate(t.updates) << " |";
    }
    for (const std::string& profile : profiles) {
      const Tally& t = entry_at(entry_at(suite.table2, profile), name);
      out << " " << fixed(t.mean(t.final_f1)) << " |";
    }
    out << '\n';
  }
}

void print_footprints(std::ostream& out, const std::map<std::string, json>& footprints) {
  out << "\n## Memory footprint (level 2, seed 1): bytes per stored node\n\n"
      << "Record payload per node ever stored (removed ones included), by what it serves; "
         "file growth: (database file - empty database) / nodes.\n\n"
      << "| store |";
  for (const auto& [profile, f] : footprints) out << " `" << profile << "` |";
  out << "\n|---|";
  for (std::size_t i = 0; i < footprints.size(); ++i) out << "---|";
  out << "\n";
  const std::pair<const char*, const char*> rows[] = {
      {"graph: nodes, boxes (R*Tree), attribute votes", "graph"},
      {"node embeddings (one description vector per node)", "node_embeddings"},
      {"text embedding cache (one vector per distinct description)", "embedding_cache"},
      {"history: versions, observations, events, revisions", "history"},
      {"all tables", "all"},
      {"file growth", "file_growth"}};
  for (const auto& [label, key] : rows) {
    out << "| " << label << " |";
    for (const auto& [profile, f] : footprints)
      out << " " << fixed(f["bytes_per_object"][key].get<double>(), 0) << " |";
    out << "\n";
  }
  out << "| nodes stored |";
  for (const auto& [profile, f] : footprints) out << " " << f["nodes"].get<int>() << " |";
  out << "\n\nThe paper: 157 B per object for its scene graph; 641 MB of per-voxel CLIP "
         "features for the dense baseline of the same map.\n";
}

}  // namespace

PaperSuite run_paper_suite(const SuiteOptions& options, const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  PaperSuite suite;
  suite.options = options;
  suite.seeds = options.seeds > 0 ? options.seeds : 5;
  const NoiseOptions noise = suite_noise(options.noise);
  RunSettings settings;
  for (int level : options.levels) {
    for (int seed = 1; seed <= suite.seeds; ++seed) {
      const GeneratedRun g = generate_run(level, static_cast<std::uint64_t>(seed), noise);
      if (progress) progress(g.scenario.name);
      const int objects = object_count(g.scenario.truth);
      for (const std::string& profile : options.profiles) {
        const UpdateConfig base = UpdateConfig::builtin(profile);
        settings.footprint = level == 2 && seed == 1;
        const RunOutput run = run_engine(g.stream, g.scenario.truth, base, settings);
        suite.table1[profile][level].add(run, objects);
        if (run.footprint) suite.footprints[profile] = footprint_json(*run.footprint);
        if (options.ablation && suite.ablation_error.empty())
          run_ablations(g, objects, profile, base, run, suite);
      }
    }
  }
  suite.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return suite;
}

json to_json(const PaperSuite& suite) {
  json report = {{"suite", "paper"},
                 {"seeds", suite.seeds},
                 {"noise", suite.options.noise},
                 {"seconds", suite.seconds}};
  for (const auto& [profile, levels] : suite.table1)
    for (const auto& [level, tally] : levels)
      report["table1"][profile][std::to_string(level)] = tally.to_json();
  for (const auto& [profile, variants] : suite.table2)
    for (const auto& [name, tally] : variants) report["table2"][profile][name] = tally.to_json();
  report["footprint"] = suite.footprints;
  if (!suite.ablation_error.empty()) report["ablation_error"] = suite.ablation_error;
  return report;
}

void print_paper_suite(std::ostream& out, const PaperSuite& suite) {
  print_table1(out, suite);
  if (suite.options.ablation) print_table2(out, suite);
  if (!suite.footprints.empty()) print_footprints(out, suite.footprints);
  out << "\n"
      << suite.seeds * suite.options.levels.size() << " scenarios in " << fixed(suite.seconds, 0)
      << " s\n";
}

void report_paper_suite(const SuiteOptions& options, const ReportOptions& report, std::ostream& out,
                        const Progress& progress) {
  const PaperSuite suite = run_paper_suite(options, progress);
  const json result = to_json(suite);
  write_json_report(result, report.json_out);
  if (report.json) {
    out << result.dump() << '\n';
  } else {
    print_paper_suite(out, suite);
  }
}

}  // namespace lost3dsg::sim
