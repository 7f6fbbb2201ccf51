// eval/bench.h: `lost3dsg bench`, the ingest throughput of a stream measured against what SQLite
// alone can do with it (issue #19; docs/performance.md).
// Three runs on one stream, one after the other in one process, each into a fresh database in a
// temporary folder with the store's settings (WAL, synchronous NORMAL):
//  - uncached: every description is new to the embedding cache (the sentence model runs);
//  - cached: the same frames again into a database whose embedding cache the first run filled
//    (what a robot re-ingesting or replaying pays; the figure the targets name);
//  - baseline: no engine at all: each line is parsed by the same JSON parser and as many rows as
//    the cached run stored per frame are inserted by prepared statements, one transaction per
//    frame. Our cached throughput is reported as a fraction of it.
// With `repeat` > 1 the cached and baseline passes replay the stream that many times, each
// replay's seqs and stamps shifted past the last (the robot going round the same world again):
// history grows while the world does not, which is what per-frame cost must be flat in. The
// uncached pass runs the stream once (later replays would hit the cache).
// Figures are those of this machine at this moment; they are compared within one run only, and
// never asserted by a test.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/tracking/update_config.h"
#include "eval/chart.h"

namespace lost3dsg::sim {

struct BenchOptions {
  std::string name;                //!< the stream's name in the report
  std::vector<std::string> lines;  //!< the stream (frames.jsonl), map line included
  std::filesystem::path base_dir;  //!< depth image paths are relative to it
  UpdateConfig config;             //!< the scene update profile
  int repeat = 1;                  //!< replays of the stream in the cached and baseline passes
  std::int64_t window = 10000;     //!< lines per throughput window of the cached pass
};

//! Throughput over consecutive lines of a pass.
struct Window {
  std::int64_t first_line = 0;  //!< 1-based, counted over all replays
  std::int64_t lines = 0;
  double frames_per_second = 0;
};

//! One pass of a stream into a database. Times are those of the lines' processing (a replay's
//! lines are prepared outside them).
struct IngestPass {
  std::int64_t frames = 0;  //!< lines applied
  double wall_seconds = 0, cpu_seconds = 0;
  std::vector<Window> windows;
  double frames_per_second = 0;  //!< frames / wall_seconds
  //! Wall time per frame line (parse, scene update, commit), milliseconds.
  double latency_p50_ms = 0, latency_p99_ms = 0, latency_max_ms = 0;
};

struct BenchReport {
  std::string name;
  std::int64_t lines = 0;  //!< of the stream, once
  int repeat = 1;
  IngestPass uncached, cached, baseline;
  double rows_per_frame = 0;        //!< rows the cached run left per frame (the baseline's)
  double cached_over_baseline = 0;  //!< cached.frames_per_second / baseline's
  std::int64_t live_objects = 0;    //!< at the end of the cached run
  std::int64_t database_bytes = 0;  //!< the cached run's file, checkpointed
  double bytes_per_frame = 0;       //!< database_bytes without the embedding cache / frames
  std::map<std::string, std::int64_t> table_bytes;  //!< per table and index (SQLite's dbstat)
  std::int64_t peak_rss_kb = 0;                     //!< of this process, all runs
};

//! Runs the three passes. Throws std::runtime_error when a pass cannot write its database.
BenchReport run_bench(const BenchOptions& options);

nlohmann::json to_json(const BenchReport& report);
//! The report for people: one row per pass, then the ratio, sizes and memory.
std::string to_text(const BenchReport& report);
//! Frames per second of the cached pass's windows against the line they start at.
Chart throughput_chart(const BenchReport& report);

}  // namespace lost3dsg::sim
