// lost3dsg eval --frames FILE --truth FILE [--profile P] [--config C] [--json]
// lost3dsg eval --suite paper|noise [--seeds N] ...
// Scores the engine on a scenario (spec/eval.md): the frames go through the real ingest and
// scene update into a fresh database in a temporary folder (removed afterwards unless --db
// names a file to keep); the scene is exported with provenance after every frame and, at the
// end, back in time at sampled seqs; engine/sim/metrics computes the scores. --suite generates
// the scenarios itself (engine/sim/scenario) and prints the paper's tables side by side with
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

#include "cli/commands.h"
#include "cli/options.h"
#include "engine/scene_export.h"
#include "engine/scene_update.h"
#include "engine/sim/metrics.h"
#include "engine/sim/scenario.h"
#include "engine/sim/visibility.h"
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
  std::int64_t nodes = 0;  //!< surface and object nodes stored (rooms excluded)
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> tables;  //!< payload, pages
  std::int64_t file_bytes = 0;
};

Footprint measure_footprint(Store& store) {
  Footprint out;
  auto count = store.db().prepare("SELECT COUNT(*) FROM nodes WHERE layer <> 'room'");
  if (count.step()) out.nodes = count.column_int(0);
  auto stat = store.db().prepare(
      "SELECT s.name, SUM(s.payload), SUM(s.pgsize) FROM dbstat s GROUP BY s.name");
  while (stat.step()) out.tables[stat.column_text(0)] = {stat.column_int(1), stat.column_int(2)};
  auto pages = store.db().prepare(
      "SELECT page_count * page_size FROM pragma_page_count, "
      "pragma_page_size");
  if (pages.step()) out.file_bytes = pages.column_int(0);
  return out;
}

// Which tables (and their indexes) hold what, for bytes per object.
enum class Purpose { kGraph, kEmbeddings, kHistory, kOther };
Purpose purpose_of(const std::string& table) {
  auto starts = [&](const char* prefix) { return table.rfind(prefix, 0) == 0; };
  if (starts("nodes") || starts("node_boxes") || starts("sqlite_autoindex_nodes"))
    return Purpose::kGraph;
  if (starts("embeddings") || starts("sqlite_autoindex_embeddings")) return Purpose::kEmbeddings;
  if (starts("node_versions") || starts("observations") || starts("events") ||
      starts("revisions") || starts("sqlite_autoindex_node_versions"))
    return Purpose::kHistory;
  return Purpose::kOther;
}

json footprint_json(const Footprint& f) {
  std::int64_t sums[4] = {0, 0, 0, 0};
  json tables = json::object();
  for (const auto& [name, bytes] : f.tables) {
    tables[name] = {{"payload", bytes.first}, {"pages", bytes.second}};
    sums[static_cast<int>(purpose_of(name))] += bytes.first;
  }
  const double n = f.nodes > 0 ? static_cast<double>(f.nodes) : 1.0;
  return {{"nodes", f.nodes},
          {"file_bytes", f.file_bytes},
          {"bytes_per_object",
           {{"graph", sums[0] / n},
            {"with_embeddings", (sums[0] + sums[1]) / n},
            {"with_embeddings_and_history", (sums[0] + sums[1] + sums[2]) / n},
            {"file", static_cast<double>(f.file_bytes) / n}}},
          {"tables", tables}};
}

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
    SceneUpdater updater(store, config);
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
  out << "  " << std::setw(20) << "final" << score(r.final) << '\n';
  out << "  " << std::setw(20) << "final (objects)" << score(r.final_objects) << '\n';
  out << "  " << std::setw(20) << "history F1" << fixed(r.history_f1) << " over "
      << r.history.size() << " seqs (" << r.history_consistent << " equal to the live scene)\n";
  if (run.footprint) {
    const json f = footprint_json(*run.footprint);
    const json& b = f["bytes_per_object"];
    out << "  " << std::setw(20) << "bytes per object"
        << "graph " << fixed(b["graph"], 0) << ", + embeddings " << fixed(b["with_embeddings"], 0)
        << ", + history " << fixed(b["with_embeddings_and_history"], 0) << ", file "
        << fixed(b["file"], 0) << " (" << run.footprint->nodes << " nodes)\n";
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

// ---- the command ----------------------------------------------------------------------------

struct EvalArgs {
  std::string frames, truth, db;
  ProfileOptions profile;
  bool json = false, footprint = false;
  int history_samples = 16;
};

void add_eval_command(CLI::App& app, int& exit_status) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* command = app.add_subcommand(
      "eval", "Score the engine on a scenario (frames + ground truth) with spec/eval.md's metrics");
  command->footer(
      "The frames are ingested into a fresh database in a temporary folder, removed afterwards\n"
      "(--db keeps it). Metrics: detections, deletions, updates, updates_same_id, final P/R/F1\n"
      "and history F1 (time travel at sampled seqs); see docs/evaluation.md.\n"
      "Example: lost3dsg sim --level 2 --seed 7 --out /tmp/l2 &&\n"
      "         lost3dsg eval --frames /tmp/l2/frames.jsonl --truth /tmp/l2/truth.json --json");
  command->add_option("--frames", args->frames, "frames.jsonl (spec/frames.md, with truth tags)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--truth", args->truth, "truth.json (spec/eval.md)")
      ->required()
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
  command->callback([args, &exit_status] {
    exit_status = guarded([&] {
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
