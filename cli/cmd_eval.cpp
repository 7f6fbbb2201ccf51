// lost3dsg eval --frames FILE --truth FILE [--profile P] [--config C] [--json]
// lost3dsg eval --suite paper|noise [--seeds N] ...
// Scores the engine on a scenario (docs/evaluation.md): the frames go through the real ingest and
// scene update into a fresh database in a temporary folder (removed afterwards unless --db
// names a file to keep); the scene is exported with provenance after every frame and, at the
// end, back in time at sampled seqs; eval/metrics computes the scores. --suite generates
// the scenarios itself (eval/scenario) and prints the paper's tables side by side with
// the paper's numbers, or sweeps noise levels and draws plots.
#include <sqlite3.h>
#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <unordered_map>

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/export/scene_export.h"
#include "engine/tracking/scene_update.h"
#include "eval/metrics.h"
#include "eval/plot.h"
#include "eval/scenario.h"
#include "eval/sim_visibility.h"
#include "engine/tracking/similarity_models.h"
#include "ingest/frame_parser.h"

namespace lost3dsg::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- one run --------------------------------------------------------------------------------

//! A frames stream, parsed and checked against the truth.
struct ParsedStream {
  std::vector<InputLine> lines;
  std::vector<sim::FrameView> views;
  sim::DetectionTruths truths;
};

//! Parses every line; the first invalid one refuses the whole stream (an evaluation of a partly
//! applied stream would be meaningless). Truth tags must name objects of the truth.
ParsedStream parse_stream(const std::vector<std::string>& texts, const std::string& name,
                          const fs::path& base_dir, const sim::Truth& truth) {
  ParsedStream out;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const std::int64_t line_no = static_cast<std::int64_t>(i) + 1;
    if (texts[i].find_first_not_of(" \t\r") == std::string::npos) continue;
    auto parsed = parse_line(texts[i], ParseContext{line_no, base_dir});
    if (auto* error = std::get_if<InputError>(&parsed))
      throw std::runtime_error(name + ": " + error->to_string());
    InputLine& line = std::get<InputLine>(parsed);
    if (auto* frame = std::get_if<Frame>(&line)) {
      for (std::size_t d = 0; d < frame->detections.size(); ++d) {
        const auto& tag = frame->detections[d].truth;
        if (!tag) continue;
        if (truth.find(*tag) < 0)
          throw std::runtime_error(name + ": line " + std::to_string(line_no) + ": detections[" +
                                   std::to_string(d) + "].truth: not an object of the truth " +
                                   "file (value: \"" + *tag + "\")");
        out.truths[{frame->seq, static_cast<int>(d)}] = *tag;
      }
      out.views.push_back({frame->seq, frame->camera, frame->depth});
    }
    out.lines.push_back(std::move(line));
  }
  return out;
}

std::vector<std::string> read_lines(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot be read");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(std::move(line));
  return lines;
}

//! A folder under the system's temporary directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "lost3dsg-eval-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

//! Bytes the database spends, by purpose (dbstat: record payload and whole pages).
struct Footprint {
  std::int64_t nodes = 0;  //!< surface and object nodes ever stored (rooms excluded)
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> tables;  //!< payload, pages
  std::int64_t file_bytes = 0;
  std::int64_t empty_file_bytes = 0;  //!< a fresh database: the schema alone
};

std::int64_t file_bytes(Store& store) {
  auto pages =
      store.db().prepare("SELECT page_count * page_size FROM pragma_page_count, pragma_page_size");
  return pages.step() ? pages.column_int(0) : 0;
}

Footprint measure_footprint(Store& store) {
  Footprint out;
  auto count = store.db().prepare("SELECT COUNT(*) FROM nodes WHERE layer <> 'room'");
  if (count.step()) out.nodes = count.column_int(0);
  auto stat = store.db().prepare(
      "SELECT s.name, SUM(s.payload), SUM(s.pgsize) FROM dbstat s GROUP BY s.name");
  while (stat.step()) out.tables[stat.column_text(0)] = {stat.column_int(1), stat.column_int(2)};
  out.file_bytes = file_bytes(store);
  const TempDir scratch;
  Store empty = Store::open(scratch.path() / "empty.db", OpenMode::kCreate);
  out.empty_file_bytes = file_bytes(empty);
  return out;
}

// What each table (with its indexes) holds, for bytes per object.
enum Purpose { kGraph, kNodeEmbeddings, kEmbeddingCache, kHistory, kOther, kPurposes };
Purpose purpose_of(const std::string& table) {
  auto starts = [&](const char* prefix) { return table.rfind(prefix, 0) == 0; };
  if (starts("node_embeddings")) return kNodeEmbeddings;
  if (starts("embeddings") || starts("sqlite_autoindex_embeddings")) return kEmbeddingCache;
  if (starts("node_versions") || starts("observations") || starts("events") ||
      starts("revisions") || starts("sqlite_autoindex_observations") ||
      starts("sqlite_autoindex_node_versions"))
    return kHistory;
  if (starts("node") || starts("sqlite_autoindex_node")) return kGraph;  // nodes, boxes, votes
  return kOther;
}

json footprint_json(const Footprint& f) {
  std::int64_t sums[kPurposes] = {};
  json tables = json::object();
  for (const auto& [name, bytes] : f.tables) {
    tables[name] = {{"payload", bytes.first}, {"pages", bytes.second}};
    sums[purpose_of(name)] += bytes.first;
  }
  std::int64_t all = 0;
  for (std::int64_t sum : sums) all += sum;
  const double n = f.nodes > 0 ? static_cast<double>(f.nodes) : 1.0;
  return {{"nodes", f.nodes},
          {"file_bytes", f.file_bytes},
          {"empty_file_bytes", f.empty_file_bytes},
          {"bytes_per_object",
           {{"graph", sums[kGraph] / n},
            {"node_embeddings", sums[kNodeEmbeddings] / n},
            {"embedding_cache", sums[kEmbeddingCache] / n},
            {"history", sums[kHistory] / n},
            {"all", all / n},
            {"file_growth", static_cast<double>(f.file_bytes - f.empty_file_bytes) / n}}},
          {"tables", tables}};
}

//! The default models, loaded once per process, with sentence embeddings remembered across runs:
//! a suite replays the same texts through a dozen fresh databases, and embedding them is most
//! of the engine's time. Each text is embedded on its own, so that a vector never depends on
//! which texts shared its batch (runs stay bit-identical whatever ran before). Every database
//! still stores the vectors it uses (the engine's own cache), so footprints are unchanged.
class SharedModels final : public SentenceEncoder {
 public:
  static SharedModels& instance() {
    static SharedModels shared;
    return shared;
  }
  SimilarityModels models() { return SimilarityModels(defaults_.lexicon(), this); }

  const std::string& model_id() const override { return model().model_id(); }
  int dimension() const override { return model().dimension(); }
  std::vector<std::vector<float>> embed(std::span<const std::string> texts) override {
    std::vector<std::vector<float>> out;
    out.reserve(texts.size());
    for (const std::string& text : texts) {
      auto it = memo_.find(text);
      if (it == memo_.end())
        it = memo_.emplace(text, std::move(model().embed(std::span(&text, 1)).at(0))).first;
      out.push_back(it->second);
    }
    return out;
  }

 private:
  SharedModels() : defaults_(SimilarityModels::load_default()) {}
  SentenceEncoder& model() const {
    if (!defaults_.sentences()) throw std::runtime_error("no sentence model loaded");
    return *defaults_.sentences();
  }
  SimilarityModels defaults_;
  std::unordered_map<std::string, std::vector<float>> memo_;
};

struct RunOutput {
  sim::Report report;
  std::int64_t frames = 0;
  double seconds = 0;
  std::optional<Footprint> footprint;
};

struct RunSettings {
  int history_samples = 16;
  bool footprint = false;
  fs::path keep_db;  //!< empty: a temporary database
};

RunOutput run_engine(const ParsedStream& stream, sim::Truth truth, const UpdateConfig& config,
                     const RunSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  sim::fill_in_view_seqs(truth, stream.views);
  std::optional<TempDir> temp;
  fs::path db_path = settings.keep_db;
  if (db_path.empty()) {
    temp.emplace();
    db_path = temp->path() / "eval.db";
  } else if (fs::exists(db_path)) {
    throw std::runtime_error(db_path.string() + ": exists; eval needs a fresh database");
  }
  RunOutput out;
  sim::RunRecord run;
  run.detections = stream.truths;
  {
    Store store = Store::open(db_path, OpenMode::kCreate);
    SceneUpdater updater(store, config, SharedModels::instance().models());
    std::vector<std::int64_t> seqs;
    for (const InputLine& line : stream.lines) {
      const ApplyResult result = updater.apply(line);
      const Frame* frame = std::get_if<Frame>(&line);
      if (!frame || result.outcome != ApplyResult::Outcome::kApplied) continue;
      run.live[frame->seq] =
          sim::snapshot_from_export(export_scene(store, ExportOptions{result.revision, true}));
      seqs.push_back(frame->seq);
      ++out.frames;
    }
    for (std::int64_t seq : sim::sample_seqs(seqs, settings.history_samples)) {
      const std::optional<std::int64_t> revision = store.revision_at_seq(seq);
      if (!revision)
        throw std::runtime_error("time travel: no revision at seq " + std::to_string(seq));
      run.history[seq] =
          sim::snapshot_from_export(export_scene(store, ExportOptions{*revision, true}));
    }
    if (settings.footprint) out.footprint = measure_footprint(store);
  }
  out.report = sim::evaluate(truth, run);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// ---- printing -------------------------------------------------------------------------------

std::string ratio(const sim::Count& c) {
  return std::to_string(c.hit) + "/" + std::to_string(c.total);
}

std::string fixed(double value, int digits = 3) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

std::string rate(const sim::Count& c) { return c.total ? fixed(double(c.hit) / c.total) : "-"; }

void print_report(std::ostream& out, const RunOutput& run, const std::string& profile) {
  const sim::Report& r = run.report;
  auto score = [](const sim::Score& s) {
    return "P " + fixed(s.precision) + "  R " + fixed(s.recall) + "  F1 " + fixed(s.f1) + "  (tp " +
           std::to_string(s.tp) + ", fp " + std::to_string(s.fp) + ", fn " + std::to_string(s.fn) +
           ")";
  };
  out << "scenario " << r.scenario << "  profile " << profile << "  frames " << run.frames << "  ("
      << fixed(run.seconds, 1) << " s)\n";
  out << std::left;
  auto row = [&](const char* name, const sim::Count& c) {
    out << "  " << std::setw(20) << name << std::setw(9) << ratio(c) << rate(c) << '\n';
  };
  row("detections", r.detections);
  row("support detections", r.support_detections);
  row("deletions", r.deletions);
  row("updates", r.updates);
  row("updates same id", r.updates_same_id);
  out << "  " << std::setw(20) << "false deletions" << r.false_deletions
      << " (an unmoved object lost its last node)\n";
  out << "  " << std::setw(20) << "final" << score(r.final) << '\n';
  out << "  " << std::setw(20) << "final (objects)" << score(r.final_objects) << '\n';
  out << "  " << std::setw(20) << "history F1" << fixed(r.history_f1) << " over "
      << r.history.size() << " seqs (" << r.history_consistent << " equal to the live scene)\n";
  if (run.footprint) {
    const json f = footprint_json(*run.footprint);
    const json& b = f["bytes_per_object"];
    out << "  " << std::setw(20) << "bytes per object"
        << "graph " << fixed(b["graph"], 0) << ", node embeddings "
        << fixed(b["node_embeddings"], 0) << ", embedding cache " << fixed(b["embedding_cache"], 0)
        << ", history " << fixed(b["history"], 0) << "; file growth " << fixed(b["file_growth"], 0)
        << " (" << run.footprint->nodes << " nodes)\n";
  }
}

json run_json(const RunOutput& run, const sim::Truth& truth, const UpdateConfig& config) {
  json out = sim::to_json(run.report, truth);
  out["profile"] = config.profile;
  out["frames"] = run.frames;
  out["seconds"] = run.seconds;
  out["config"] = config.to_json();
  if (run.footprint) out["footprint"] = footprint_json(*run.footprint);
  return out;
}

// ---- suites: the paper's tables and noise sweeps ----------------------------------------------

//! Sums over runs: counts add up, F1s average.
struct Tally {
  sim::Count detections, deletions, updates, same_id;
  double final_f1 = 0, history_f1 = 0, objects = 0, seconds = 0;
  int false_deletions = 0;
  int runs = 0;

  void add(const RunOutput& run, int object_count) {
    const sim::Report& r = run.report;
    auto plus = [](sim::Count& into, const sim::Count& c) {
      into.hit += c.hit;
      into.total += c.total;
    };
    plus(detections, r.detections);
    plus(deletions, r.deletions);
    plus(updates, r.updates);
    plus(same_id, r.updates_same_id);
    false_deletions += r.false_deletions;
    final_f1 += r.final.f1;
    history_f1 += r.history_f1;
    objects += object_count;
    seconds += run.seconds;
    ++runs;
  }
  double mean(double sum) const { return runs ? sum / runs : 0; }
  json to_json() const {
    return {{"runs", runs},
            {"objects", mean(objects)},
            {"detections", {{"hit", detections.hit}, {"total", detections.total}}},
            {"deletions", {{"hit", deletions.hit}, {"total", deletions.total}}},
            {"updates", {{"hit", updates.hit}, {"total", updates.total}}},
            {"updates_same_id", {{"hit", same_id.hit}, {"total", same_id.total}}},
            {"false_deletions", false_deletions},
            {"final_f1", mean(final_f1)},
            {"history_f1", mean(history_f1)},
            {"seconds", seconds}};
  }
};

std::string cell(const sim::Count& c) {
  return c.total ? ratio(c) + " (" + fixed(double(c.hit) / c.total, 2) + ")" : "-";
}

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

//! `base` with the dropped components' weights set to 0 and the others renormalised to sum 1.
UpdateConfig ablated(const UpdateConfig& base, const Ablation& a) {
  const json config = base.to_json();
  const char* keys[] = {"weight_label", "weight_colour", "weight_material", "weight_description"};
  const bool kept[] = {a.label, a.colour, a.material, a.description};
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    if (!config.contains(keys[i]))
      throw std::runtime_error(std::string("the engine's config has no \"") + keys[i] +
                               "\": the LSF ablation needs the four weights");
    if (kept[i]) sum += config[keys[i]].get<double>();
  }
  if (sum <= 0) throw std::runtime_error(std::string("ablation \"") + a.name + "\": all weights 0");
  json overrides = json::object();
  for (int i = 0; i < 4; ++i)
    overrides[keys[i]] = kept[i] ? config[keys[i]].get<double>() / sum : 0.0;
  return UpdateConfig::with_overrides(base, overrides);
}

struct PaperLevel {
  int level, objects;
  sim::Count detections, deletions, updates;
};
constexpr PaperLevel kPaperTable1[] = {
    {1, 3, {3, 3}, {3, 3}, {3, 3}},
    {2, 21, {20, 21}, {2, 3}, {1, 1}},
    {3, 9, {2, 3}, {2, 3}, {13, 14}},
};

struct SuiteArgs {
  std::string suite;
  int seeds = 0;  //!< 0: the suite's default
  std::vector<int> levels = {1, 2, 3};
  std::string noise = "default";
  std::vector<std::string> profiles = {"paper", "default"};
  bool ablation = true;
  std::string plots;
  bool json = false;
  std::string json_out;  //!< also write the JSON report here
};

void write_json_report(const json& report, const SuiteArgs& args) {
  if (args.json_out.empty()) return;
  std::ofstream file(args.json_out, std::ios::binary | std::ios::trunc);
  file << report.dump(1) << '\n';
  if (!file) throw std::runtime_error(args.json_out + ": cannot be written");
}

int object_count(const sim::Truth& truth) {
  int n = 0;
  for (const sim::TruthObject& o : truth.objects) n += !o.support;
  return n;
}

struct Generated {
  sim::Scenario scenario;
  ParsedStream stream;
};

Generated generate(int level, std::uint64_t seed, const sim::NoiseOptions& noise) {
  sim::ScenarioOptions options;
  options.level = level;
  options.seed = seed;
  options.noise = noise;
  Generated out{sim::generate_scenario(options), {}};
  out.stream = parse_stream(out.scenario.lines, out.scenario.name, {}, out.scenario.truth);
  return out;
}

void progress(const std::string& what) { std::fprintf(stderr, "eval: %s\n", what.c_str()); }

int run_paper_suite(const SuiteArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const int seeds = args.seeds > 0 ? args.seeds : 5;
  const sim::NoiseOptions noise = *sim::noise_preset(args.noise);
  // tallies[profile][level] for Table 1, ablation[profile][variant] pooled over levels.
  std::map<std::string, std::map<int, Tally>> table1;
  std::map<std::string, std::map<std::string, Tally>> table2;
  std::map<std::string, json> footprints;
  std::string ablation_error;
  RunSettings settings;
  for (int level : args.levels) {
    for (int seed = 1; seed <= seeds; ++seed) {
      const Generated g = generate(level, static_cast<std::uint64_t>(seed), noise);
      progress(g.scenario.name);
      const int objects = object_count(g.scenario.truth);
      for (const std::string& profile : args.profiles) {
        const UpdateConfig base = UpdateConfig::builtin(profile);
        settings.footprint = level == 2 && seed == 1;
        const RunOutput run = run_engine(g.stream, g.scenario.truth, base, settings);
        table1[profile][level].add(run, objects);
        if (run.footprint) footprints[profile] = footprint_json(*run.footprint);
        settings.footprint = false;
        if (!args.ablation || !ablation_error.empty()) continue;
        for (const Ablation& a : kAblations) {
          try {
            const UpdateConfig config = ablated(base, a);
            table2[profile][a.name].add(
                a.label && a.colour && a.material && a.description
                    ? run
                    : run_engine(g.stream, g.scenario.truth, config, settings),
                objects);
          } catch (const std::runtime_error& error) {
            ablation_error = error.what();
            break;
          }
        }
      }
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  json report = {{"suite", "paper"}, {"seeds", seeds}, {"noise", args.noise}, {"seconds", seconds}};
  for (auto& [profile, levels] : table1)
    for (auto& [level, tally] : levels)
      report["table1"][profile][std::to_string(level)] = tally.to_json();
  for (auto& [profile, variants] : table2)
    for (auto& [name, tally] : variants) report["table2"][profile][name] = tally.to_json();
  report["footprint"] = footprints;
  if (!ablation_error.empty()) report["ablation_error"] = ablation_error;
  write_json_report(report, args);
  if (args.json) {
    std::cout << report.dump() << '\n';
    return 0;
  }

  std::ostream& out = std::cout;
  out << "## Table 1: detections, deletions, updates per level\n\n"
      << "Simulated: " << seeds << " seeds per level (seeds 1.." << seeds << "), noise preset \""
      << args.noise << "\"; hit/total summed over seeds, F1 averaged. Paper: one run on a "
      << "TIAGo robot.\n\n"
      << "| level | source | objects | detections | deletions | updates | updates same id | "
         "false deletions | final F1 | history F1 |\n"
      << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const PaperLevel& paper : kPaperTable1) {
    if (std::find(args.levels.begin(), args.levels.end(), paper.level) == args.levels.end())
      continue;
    out << "| " << paper.level << " | paper | " << paper.objects << " | " << cell(paper.detections)
        << " | " << cell(paper.deletions) << " | " << cell(paper.updates) << " | - | - | - | - |\n";
    for (const std::string& profile : args.profiles) {
      const Tally& t = table1[profile][paper.level];
      out << "| " << paper.level << " | sim, `" << profile << "` | " << fixed(t.mean(t.objects), 1)
          << " | " << cell(t.detections) << " | " << cell(t.deletions) << " | " << cell(t.updates)
          << " | " << cell(t.same_id) << " | " << t.false_deletions << " | "
          << fixed(t.mean(t.final_f1), 3) << " | " << fixed(t.mean(t.history_f1), 3) << " |\n";
    }
  }
  if (args.ablation) {
    out << "\n## Table 2: LSF ablation (deletions / updates, pooled over levels)\n\n";
    if (!ablation_error.empty()) {
      out << "Not available: " << ablation_error << "\n";
    } else {
      out << "| LSF | paper |";
      for (const std::string& profile : args.profiles) out << " sim, `" << profile << "` |";
      for (const std::string& profile : args.profiles) out << " final F1, `" << profile << "` |";
      out << "\n|---|---|";
      for (std::size_t i = 0; i < 2 * args.profiles.size(); ++i) out << "---|";
      out << '\n';
      for (const Ablation& a : kAblations) {
        out << "| " << a.name << " | " << fixed(a.paper_deletions) << " / "
            << fixed(a.paper_updates) << " |";
        for (const std::string& profile : args.profiles) {
          const Tally& t = table2[profile][a.name];
          out << " " << rate(t.deletions) << " / " << rate(t.updates) << " |";
        }
        for (const std::string& profile : args.profiles) {
          const Tally& t = table2[profile][a.name];
          out << " " << fixed(t.mean(t.final_f1)) << " |";
        }
        out << '\n';
      }
    }
  }
  if (!footprints.empty()) {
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
  out << "\n" << seeds * args.levels.size() << " scenarios in " << fixed(seconds, 0) << " s\n";
  return 0;
}

// One axis of the noise sweep.
struct Sweep {
  const char* name;  //!< the sim option
  std::vector<double> values;
  double sim::NoiseOptions::*field = nullptr;
  double sim::WordingNoise::*wording = nullptr;
};

int run_noise_suite(const SuiteArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  const int seeds = args.seeds > 0 ? args.seeds : 3;
  const Sweep sweeps[] = {
      {"miss-rate", {0.0, 0.1, 0.2, 0.3, 0.4, 0.5}, &sim::NoiseOptions::miss_rate, nullptr},
      {"paraphrase-rate",
       {0.0, 0.25, 0.5, 0.75, 1.0},
       nullptr,
       &sim::WordingNoise::paraphrase_rate},
      {"unknown-rate", {0.0, 0.1, 0.2, 0.3, 0.4}, nullptr, &sim::WordingNoise::unknown_rate},
  };
  json report = {{"suite", "noise"}, {"seeds", seeds}};
  std::ostream& out = std::cout;
  for (const Sweep& sweep : sweeps) {
    std::map<std::string, std::vector<std::pair<double, Tally>>> by_profile;
    for (double value : sweep.values) {
      sim::NoiseOptions noise = *sim::noise_preset(args.noise);
      if (sweep.field) noise.*sweep.field = value;
      if (sweep.wording) noise.wording.*sweep.wording = value;
      std::map<std::string, Tally> tallies;
      for (int level : args.levels)
        for (int seed = 1; seed <= seeds; ++seed) {
          const Generated g = generate(level, static_cast<std::uint64_t>(seed), noise);
          progress(std::string(sweep.name) + " " + fixed(value, 2) + " " + g.scenario.name);
          for (const std::string& profile : args.profiles)
            tallies[profile].add(
                run_engine(g.stream, g.scenario.truth, UpdateConfig::builtin(profile), {}),
                object_count(g.scenario.truth));
        }
      for (const std::string& profile : args.profiles)
        by_profile[profile].emplace_back(value, tallies[profile]);
    }
    if (!args.json) {
      out << "\n## " << sweep.name << " (levels pooled, " << seeds << " seeds)\n\n| " << sweep.name
          << " |";
      for (const std::string& p : args.profiles) out << " `" << p << "` deletions / updates / F1 |";
      out << "\n|---|";
      for (std::size_t i = 0; i < args.profiles.size(); ++i) out << "---|";
      out << '\n';
      for (std::size_t i = 0; i < sweep.values.size(); ++i) {
        out << "| " << fixed(sweep.values[i], 2) << " |";
        for (const std::string& p : args.profiles) {
          const Tally& t = by_profile[p][i].second;
          out << " " << rate(t.deletions) << " / " << rate(t.updates) << " / "
              << fixed(t.mean(t.final_f1)) << " |";
        }
        out << '\n';
      }
    }
    sim::Chart chart{
        std::string("lost3dsg: metrics against ") + sweep.name, sweep.name, "score", 0, 1, {}};
    for (const std::string& p : args.profiles) {
      // Colour by metric, dashes for the paper profile.
      sim::Series deletions{p + " deletions", {}, p == "paper", 0};
      sim::Series updates{p + " updates", {}, p == "paper", 1};
      sim::Series f1{p + " final F1", {}, p == "paper", 2};
      for (const auto& [value, t] : by_profile[p]) {
        const auto share = [](const sim::Count& c) {
          return c.total ? double(c.hit) / c.total : 0.0;
        };
        deletions.points.emplace_back(value, share(t.deletions));
        updates.points.emplace_back(value, share(t.updates));
        f1.points.emplace_back(value, t.mean(t.final_f1));
        report["sweeps"][sweep.name][p].push_back({{"value", value}, {"tally", t.to_json()}});
      }
      chart.series.push_back(deletions);
      chart.series.push_back(updates);
      chart.series.push_back(f1);
    }
    if (!args.plots.empty()) {
      fs::create_directories(args.plots);
      const fs::path png = fs::path(args.plots) / (std::string("noise-") + sweep.name + ".png");
      sim::write_line_chart(chart, png);
      if (!args.json) out << "\n![" << sweep.name << "](" << png.filename().string() << ")\n";
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report["seconds"] = seconds;
  write_json_report(report, args);
  if (args.json) {
    out << report.dump() << '\n';
  } else {
    out << "\n" << fixed(seconds, 0) << " s\n";
  }
  return 0;
}

// ---- the command ----------------------------------------------------------------------------

struct EvalArgs {
  std::string frames, truth, db;
  ProfileOptions profile;
  bool json = false, footprint = false;
  int history_samples = 16;
  SuiteArgs suite;
};

void add_eval_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* command = app.add_subcommand(
      "eval", "Score the engine on a scenario (frames + ground truth) with docs/evaluation.md's metrics");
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
  auto* frames =
      command
          ->add_option("--frames", args->frames, "frames.jsonl (docs/ingest-format.md, with truth tags)")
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
  auto* suite = command
                    ->add_option("--suite", args->suite.suite,
                                 "run generated scenarios instead: paper or noise")
                    ->check(CLI::IsMember({"paper", "noise"}));
  suite->excludes(frames)->excludes(truth);
  command->add_option("--seeds", args->suite.seeds, "suite: seeds per level (paper 5, noise 3)")
      ->check(CLI::Range(1, 1000));
  command->add_option("--levels", args->suite.levels, "suite: levels")
      ->check(CLI::Range(1, 3))
      ->delimiter(',');
  command->add_option("--noise", args->suite.noise, "suite: noise preset of the scenarios")
      ->check(CLI::IsMember({"none", "low", "default", "high"}))
      ->capture_default_str();
  command->add_option("--profiles", args->suite.profiles, "suite: profiles to compare")
      ->delimiter(',');
  command->add_flag("!--no-ablation", args->suite.ablation, "suite paper: skip the LSF ablation");
  command->add_option("--plots", args->suite.plots,
                      "suite noise: write PNG plots into this folder");
  command->add_option("--json-out", args->suite.json_out, "suite: also write the JSON report here");
  command->callback([args, &exit_status] {
    if (args->suite.suite.empty() && (args->frames.empty() || args->truth.empty()))
      throw CLI::RequiredError("--frames and --truth (or --suite)");
    exit_status = guarded([&] {
      if (!args->suite.suite.empty()) {
        args->suite.json = args->json;
        return args->suite.suite == "paper" ? run_paper_suite(args->suite)
                                            : run_noise_suite(args->suite);
      }
      const UpdateConfig config = args->profile.load();
      const sim::Truth truth = sim::read_truth_file(args->truth);
      const fs::path frames(args->frames);
      const ParsedStream stream =
          parse_stream(read_lines(frames), frames.string(), frames.parent_path(), truth);
      RunSettings settings;
      settings.history_samples = args->history_samples;
      settings.footprint = args->footprint;
      settings.keep_db = args->db;
      const RunOutput run = run_engine(stream, truth, config, settings);
      if (args->json) {
        std::cout << run_json(run, truth, config).dump() << '\n';
      } else {
        print_report(std::cout, run, config.profile);
      }
      return 0;
    });
  });
}

[[maybe_unused]] const bool registered = register_command("eval", add_eval_command);

}  // namespace

}  // namespace lost3dsg::cli
