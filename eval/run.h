// eval/run.h: scores the engine on one scenario (docs/evaluation.md). The frames go through the
// real parser (ingest/frame_parser.h) and scene update into a fresh database, in a temporary
// folder unless RunSettings::keep_db names a new file to keep; the scene is exported with
// provenance after every applied frame and, at the end, back in time at sampled seqs, and
// eval/metrics.h computes the report. The same stream, truth and config always give the same
// report (only RunOutput::seconds varies).
// Errors: std::runtime_error with a message for people: an invalid line (the first one refuses
// the whole stream), a truth tag naming no object of the truth, an unreadable file, a database
// that already exists, a missing model.
// Thread safety: none. run_engine shares the default models and their embedding memo across all
// runs of the process; call it from one thread at a time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "engine/base/frame.h"
#include "engine/tracking/update_config.h"
#include "eval/footprint.h"
#include "eval/metrics.h"
#include "eval/sim_visibility.h"
#include "eval/truth.h"

namespace lost3dsg::sim {

//! A frames stream, parsed and checked against the truth.
struct ParsedStream {
  std::vector<InputLine> lines;
  std::vector<FrameView> views;
  DetectionTruths truths;
};

//! Parses every line of `texts` (blank lines are skipped) within `limits`, its masks made boxes
//! with `perception` (those of the run's configuration, as ingest applies them); `name` prefixes
//! the messages and `base_dir` resolves relative paths in the lines. Throws std::runtime_error
//! for the first invalid line, or a detection whose truth tag names no object of `truth`.
ParsedStream parse_stream(const std::vector<std::string>& texts, const std::string& name,
                          const std::filesystem::path& base_dir, const Truth& truth,
                          const InputLimits& limits = {},
                          const perception::Settings& perception = {});

//! parse_stream of a frames.jsonl file, named by its path, relative paths from its folder.
//! Throws std::runtime_error when it cannot be read, or as parse_stream does.
ParsedStream read_stream(const std::filesystem::path& frames, const Truth& truth,
                         const InputLimits& limits = {},
                         const perception::Settings& perception = {});

struct RunSettings {
  int history_samples = 16;       //!< seqs at which time travel is scored
  bool footprint = false;         //!< also measure the database's bytes (eval/footprint.h)
  std::filesystem::path keep_db;  //!< empty: a temporary database; else a new file, kept
};

//! How close the stream's object boxes lie to the true boxes (docs/perception.md): per detection
//! with a truth tag, not of a surface, the corner error is the larger of the distances between
//! its min corners and between its max corners (which fix all eight); the true box is the
//! object's as of the detection's frame.
//! Its colours: of the same detections, those with a colour, and of them those whose colour is
//! within the similarity bar of the true colour (the LSF's colour term, RGB distance, at least
//! kColourBar). On a stream of RGB-D frames without colours (sim --rgbd --unknown-rate 1) every
//! colour is measured from the pixels (docs/perception.md).
struct BoxAccuracy {
  std::int64_t detections = 0;
  double median = 0;  //!< metres
  double p95 = 0;
  std::int64_t coloured = 0;
  std::int64_t colour_agrees = 0;
};
inline constexpr double kColourBar = 0.75;

//! The box accuracy of the stream's detections against `truth`.
BoxAccuracy box_accuracy(const ParsedStream& stream, const Truth& truth);

struct RunOutput {
  Report report;
  BoxAccuracy boxes;
  std::int64_t frames = 0;  //!< frames applied
  double seconds = 0;       //!< wall time of the run
  std::optional<Footprint> footprint;
};

//! Runs the engine with `config` on the stream and scores the result against `truth` (its
//! events' missing in_view_seqs are filled in from the frames). Throws std::runtime_error when
//! settings.keep_db exists, or when the engine or time travel fails.
RunOutput run_engine(const ParsedStream& stream, Truth truth, const UpdateConfig& config,
                     const RunSettings& settings);

//! The report as a table for people: "scenario ... profile ... frames ...", then one row per
//! metric (and bytes per object with a footprint).
void print_run(std::ostream& out, const RunOutput& run, const std::string& profile);

//! The report as `eval --json` prints it: metrics.h's to_json(report, truth) plus profile,
//! frames, seconds, config and, with a footprint, footprint.
nlohmann::json run_json(const RunOutput& run, const Truth& truth, const UpdateConfig& config);

}  // namespace lost3dsg::sim
