#include "eval/run.h"

#include "engine/similarity/colour.h"

#include <map>

#include <chrono>
#include <fstream>
#include <iomanip>
#include <span>
#include <stdexcept>
#include <unordered_map>
#include <variant>

#include "engine/export/scene_export.h"
#include "engine/tracking/scene_update.h"
#include "engine/tracking/similarity_models.h"
#include "eval/format.h"
#include "eval/temp_dir.h"
#include "ingest/frame_parser.h"

namespace lost3dsg::sim {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::string> read_lines(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot be read");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(std::move(line));
  return lines;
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

//! Applies every line, exports the scene after every applied frame and at sampled seqs
//! afterwards; measures the footprint if asked. Returns the frames applied.
std::int64_t record_run(const ParsedStream& stream, const UpdateConfig& config,
                        const RunSettings& settings, const fs::path& db_path, RunRecord& run,
                        std::optional<Footprint>& footprint) {
  std::int64_t frames = 0;
  Store store = Store::open(db_path, OpenMode::kCreate);
  SceneUpdater updater(store, config, SharedModels::instance().models());
  std::vector<std::int64_t> seqs;
  for (const InputLine& line : stream.lines) {
    const ApplyResult result = updater.apply(line);
    const Frame* frame = std::get_if<Frame>(&line);
    if (!frame || result.outcome != ApplyResult::Outcome::kApplied) continue;
    run.live[frame->seq] =
        snapshot_from_export(export_scene(store, ExportOptions{result.revision, true}));
    seqs.push_back(frame->seq);
    ++frames;
  }
  for (std::int64_t seq : sample_seqs(seqs, settings.history_samples)) {
    const std::optional<std::int64_t> revision = store.revision_at_seq(seq);
    if (!revision)
      throw std::runtime_error("time travel: no revision at seq " + std::to_string(seq));
    run.history[seq] = snapshot_from_export(export_scene(store, ExportOptions{*revision, true}));
  }
  if (settings.footprint) footprint = measure_footprint(store);
  return frames;
}

}  // namespace

ParsedStream parse_stream(const std::vector<std::string>& texts, const std::string& name,
                          const fs::path& base_dir, const Truth& truth, const InputLimits& limits,
                          const perception::Settings& perception) {
  ParsedStream out;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const std::int64_t line_no = static_cast<std::int64_t>(i) + 1;
    if (texts[i].find_first_not_of(" \t\r") == std::string::npos) continue;
    auto parsed = parse_line(texts[i], ParseContext{line_no, base_dir, limits, perception});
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

BoxAccuracy box_accuracy(const ParsedStream& stream, const Truth& truth) {
  // The events of each object in seq order: its box at a frame is its last event's at or before.
  std::map<std::string, std::vector<const TruthEvent*>> events;
  for (const TruthEvent& event : truth.events) {
    if (event.kind != EventKind::kRemove) events[event.id].push_back(&event);
  }
  std::vector<double> errors;
  std::pair<std::int64_t, std::int64_t> colours;  // with a colour, agreeing
  for (const InputLine& line : stream.lines) {
    const auto* frame = std::get_if<Frame>(&line);
    if (!frame) continue;
    for (std::size_t d = 0; d < frame->detections.size(); ++d) {
      const Detection& detection = frame->detections[d];
      const int object = detection.truth ? truth.find(*detection.truth) : -1;
      if (object < 0 || truth.objects[static_cast<std::size_t>(object)].support) continue;
      const TruthEvent* latest = nullptr;
      for (const TruthEvent* event : events[*detection.truth]) {
        if (event->seq > frame->seq) break;
        latest = event;
      }
      if (!latest) continue;
      errors.push_back(std::max((detection.box.min - latest->box.min).norm(),
                                (detection.box.max - latest->box.max).norm()));
      const ColourParse seen = parse_colour(detection.color.value_or(""));
      const ColourParse truth_colour =
          parse_colour(truth.objects[static_cast<std::size_t>(object)].color);
      if (!seen.found() || !truth_colour.found()) continue;
      ++colours.first;
      colours.second += *colour_set_similarity(seen.colours, truth_colour.colours,
                                               ColourMetric::rgb_euclidean) >= kColourBar;
    }
  }
  BoxAccuracy accuracy;
  accuracy.coloured = colours.first;
  accuracy.colour_agrees = colours.second;
  accuracy.detections = static_cast<std::int64_t>(errors.size());
  if (errors.empty()) return accuracy;
  std::sort(errors.begin(), errors.end());
  const auto at = [&](double fraction) {
    return errors[std::min(errors.size() - 1, static_cast<std::size_t>(fraction * errors.size()))];
  };
  accuracy.median = at(0.5);
  accuracy.p95 = at(0.95);
  return accuracy;
}

ParsedStream read_stream(const fs::path& frames, const Truth& truth, const InputLimits& limits,
                         const perception::Settings& perception) {
  return parse_stream(read_lines(frames), frames.string(), frames.parent_path(), truth, limits,
                      perception);
}

RunOutput run_engine(const ParsedStream& stream, Truth truth, const UpdateConfig& config,
                     const RunSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  fill_in_view_seqs(truth, stream.views);
  std::optional<TempDir> temp;
  fs::path db_path = settings.keep_db;
  if (db_path.empty()) {
    temp.emplace();
    db_path = temp->path() / "eval.db";
  } else if (fs::exists(db_path)) {
    throw std::runtime_error(db_path.string() + ": exists; eval needs a fresh database");
  }
  RunOutput out;
  RunRecord run;
  run.detections = stream.truths;
  out.frames = record_run(stream, config, settings, db_path, run, out.footprint);
  out.report = evaluate(truth, run);
  out.boxes = box_accuracy(stream, truth);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

void print_run(std::ostream& out, const RunOutput& run, const std::string& profile) {
  const Report& r = run.report;
  auto score = [](const Score& s) {
    return "P " + fixed(s.precision) + "  R " + fixed(s.recall) + "  F1 " + fixed(s.f1) + "  (tp " +
           std::to_string(s.tp) + ", fp " + std::to_string(s.fp) + ", fn " + std::to_string(s.fn) +
           ")";
  };
  out << "scenario " << r.scenario << "  profile " << profile << "  frames " << run.frames << "  ("
      << fixed(run.seconds, 1) << " s)\n";
  out << std::left;
  auto row = [&](const char* name, const Count& c) {
    out << "  " << std::setw(20) << name << std::setw(9) << ratio(c) << rate(c) << '\n';
  };
  row("detections", r.detections);
  row("support detections", r.support_detections);
  row("deletions", r.deletions);
  row("updates", r.updates);
  row("updates same id", r.updates_same_id);
  out << "  " << std::setw(20) << "false deletions" << r.false_deletions
      << " (an unmoved object lost its last node)\n";
  row("found in 3 frames", r.found_within_3_frames);
  row("found in 3 (clear)", r.found_within_3_clear);
  row("kept while occluded", r.kept_while_occluded);
  const Purity& purity = r.identity_purity;
  out << "  " << std::setw(20) << "identity purity"
      << "min " << fixed(purity.min) << "  pooled " << fixed(purity.pooled) << "  ("
      << purity.below_target << " of " << purity.nodes << " nodes below " << fixed(kPurityTarget, 2)
      << ", " << kPurityMinObservations << "+ observations each)\n";
  out << "  " << std::setw(20) << "box corner error"
      << "median " << fixed(run.boxes.median * 100, 1) << " cm  95th "
      << fixed(run.boxes.p95 * 100, 1) << " cm  (" << run.boxes.detections
      << " object detections)\n";
  const Count colours{static_cast<int>(run.boxes.colour_agrees),
                      static_cast<int>(run.boxes.coloured)};
  out << "  " << std::setw(20) << "colour agreement" << std::setw(9) << ratio(colours)
      << rate(colours) << "  (colour term >= " << fixed(kColourBar, 2) << " with the truth's)\n";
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

json run_json(const RunOutput& run, const Truth& truth, const UpdateConfig& config) {
  json out = to_json(run.report, truth);
  out["profile"] = config.profile;
  out["frames"] = run.frames;
  out["seconds"] = run.seconds;
  out["box_corner_error"] = {
      {"detections", run.boxes.detections}, {"median", run.boxes.median}, {"p95", run.boxes.p95}};
  out["colour_agreement"] = {{"coloured", run.boxes.coloured}, {"agrees", run.boxes.colour_agrees}};
  out["config"] = config.to_json();
  if (run.footprint) out["footprint"] = footprint_json(*run.footprint);
  return out;
}

}  // namespace lost3dsg::sim
