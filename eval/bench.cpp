#include "eval/bench.h"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/store/store.h"
#include "engine/tracking/scene_update.h"
#include "eval/temp_dir.h"
#include "ingest/ingest.h"

namespace lost3dsg::sim {

namespace {

double cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

//! Times one pass line by line: wall and CPU time of each line's processing, in windows.
class PassClock {
 public:
  explicit PassClock(std::int64_t window) : window_(std::max<std::int64_t>(1, window)) {}

  template <typename Body>
  void time_line(Body&& body) {
    const double cpu_start = cpu_seconds();
    const auto start = Clock::now();
    body();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    cpu_ += cpu_seconds() - cpu_start;
    latencies_.push_back(1e3 * seconds);
    window_seconds_ += seconds;
    if (static_cast<std::int64_t>(latencies_.size()) % window_ == 0) close_window();
  }

  IngestPass finish(std::int64_t frames) {
    if (static_cast<std::int64_t>(latencies_.size()) % window_ != 0) close_window();
    IngestPass pass;
    pass.frames = frames;
    pass.windows = std::move(windows_);
    for (double ms : latencies_) pass.wall_seconds += ms / 1e3;
    pass.cpu_seconds = cpu_;
    pass.frames_per_second =
        pass.wall_seconds > 0 ? static_cast<double>(frames) / pass.wall_seconds : 0;
    if (!latencies_.empty()) {
      std::sort(latencies_.begin(), latencies_.end());
      const auto at = [&](double share) {
        return latencies_[static_cast<std::size_t>(share *
                                                   static_cast<double>(latencies_.size() - 1))];
      };
      pass.latency_p50_ms = at(0.50);
      pass.latency_p99_ms = at(0.99);
      pass.latency_max_ms = latencies_.back();
    }
    return pass;
  }

 private:
  void close_window() {
    const auto lines = static_cast<std::int64_t>(latencies_.size());
    const std::int64_t first = windows_.empty() ? 1 : windows_.back().first_line + window_;
    const std::int64_t count = lines - first + 1;
    windows_.push_back(
        {first, count, window_seconds_ > 0 ? static_cast<double>(count) / window_seconds_ : 0});
    window_seconds_ = 0;
  }

  using Clock = std::chrono::steady_clock;
  std::int64_t window_;
  double cpu_ = 0, window_seconds_ = 0;
  std::vector<double> latencies_;
  std::vector<Window> windows_;
};

//! The stream's lines as the `replay`th replay (0: as they are): frame seqs and stamps shifted
//! past those of the replay before. Lines that are no frame stay as they are.
class Replays {
 public:
  explicit Replays(const std::vector<std::string>& lines) : lines_(lines) {
    double first_stamp = 0, last_stamp = 0;
    std::int64_t first_seq = 0, last_seq = 0, frames = 0;
    for (const std::string& line : lines) {
      const nlohmann::json frame = as_frame(line);
      if (frame.is_null()) continue;
      const std::int64_t seq = frame["seq"].get<std::int64_t>();
      const double stamp = frame["stamp"].get<double>();
      first_seq = frames == 0 ? seq : std::min(first_seq, seq);
      last_seq = frames == 0 ? seq : std::max(last_seq, seq);
      first_stamp = frames == 0 ? stamp : std::min(first_stamp, stamp);
      last_stamp = frames == 0 ? stamp : std::max(last_stamp, stamp);
      ++frames;
    }
    seq_span_ = last_seq - first_seq + 1;
    stamp_span_ = frames > 1 ? (last_stamp - first_stamp) * static_cast<double>(frames) /
                                   static_cast<double>(frames - 1)
                             : 1.0;
  }

  std::vector<std::string> replay(int k) const {
    if (k == 0) return lines_;
    std::vector<std::string> out;
    out.reserve(lines_.size());
    for (const std::string& line : lines_) {
      nlohmann::json frame = as_frame(line);
      if (frame.is_null()) {
        out.push_back(line);
        continue;
      }
      frame["seq"] = frame["seq"].get<std::int64_t>() + k * seq_span_;
      frame["stamp"] = frame["stamp"].get<double>() + k * stamp_span_;
      out.push_back(frame.dump());
    }
    return out;
  }

 private:
  //! The line as JSON when it is a frame with a numeric seq and stamp; null otherwise.
  static nlohmann::json as_frame(const std::string& line) {
    nlohmann::json value = nlohmann::json::parse(line, nullptr, false);
    const bool frame = value.is_object() && value.value("type", "") == "frame" &&
                       value.contains("seq") && value["seq"].is_number_integer() &&
                       value.contains("stamp") && value["stamp"].is_number();
    return frame ? value : nlohmann::json();
  }

  const std::vector<std::string>& lines_;
  std::int64_t seq_span_ = 1;
  double stamp_span_ = 1;
};

//! Ingests the stream's `replays` into `store`, as `lost3dsg ingest` does.
IngestPass ingest_pass(Store& store, const BenchOptions& options, const Replays& replays,
                       int count) {
  SceneUpdater updater(store, options.config);
  StreamIngester ingester(store, updater, IngestOptions{options.name, options.base_dir, false, 0},
                          IngestCallbacks{});
  PassClock clock(options.window);
  std::int64_t line_no = 0;
  for (int k = 0; k < count; ++k) {
    for (const std::string& line : replays.replay(k))
      clock.time_line([&] { ingester.consume(line, line.size(), ++line_no); });
  }
  return clock.finish(ingester.summary().applied);
}

//! Ordinary tables of the scene (not the embedding cache, not SQLite's, not an R*Tree's shadow
//! tables, which its virtual table stands for).
std::vector<std::string> scene_tables(Database& db) {
  std::vector<std::string> virtual_tables, tables;
  auto stmt = db.prepare(
      "SELECT name, sql LIKE 'CREATE VIRTUAL%' FROM sqlite_schema WHERE type = 'table' AND name "
      "NOT LIKE 'sqlite_%' AND name <> 'embeddings' ORDER BY name");
  while (stmt.step()) (stmt.column_int(1) ? virtual_tables : tables).push_back(stmt.column_text(0));
  std::erase_if(tables, [&](const std::string& table) {
    return std::any_of(virtual_tables.begin(), virtual_tables.end(),
                       [&](const std::string& v) { return table.rfind(v + "_", 0) == 0; });
  });
  tables.insert(tables.end(), virtual_tables.begin(), virtual_tables.end());
  return tables;
}

std::int64_t scene_rows(Database& db) {
  std::int64_t rows = 0;
  for (const std::string& table : scene_tables(db)) {
    auto count = db.prepare("SELECT count(*) FROM \"" + table + "\"");
    count.step();
    rows += count.column_int(0);
  }
  return rows;
}

//! The embedding cache's table and indexes: what a replay shares with the first ingest.
std::vector<std::string> cache_objects(Database& db) {
  std::vector<std::string> out;
  auto stmt = db.prepare("SELECT name FROM sqlite_schema WHERE tbl_name = 'embeddings'");
  while (stmt.step()) out.push_back(stmt.column_text(0));
  return out;
}

// The baseline reads what it inserts leniently: it measures SQLite, not validation.
std::string text_member(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return {};
  auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

double coordinate(const nlohmann::json& object, const char* key, int axis) {
  if (!object.is_object()) return 0;
  auto it = object.find(key);
  if (it == object.end() || !it->is_array() || it->size() <= static_cast<std::size_t>(axis))
    return 0;
  const nlohmann::json& value = (*it)[static_cast<std::size_t>(axis)];
  return value.is_number() ? value.get<double>() : 0;
}

//! The baseline: the same lines parsed by the same parser, `rows_per_frame` rows of their
//! detections inserted per line by one prepared statement, one transaction per line.
IngestPass baseline_pass(const std::filesystem::path& path, const BenchOptions& options,
                         const Replays& replays, int count, std::int64_t rows_per_frame) {
  Database db = Database::open(path, Database::Mode::kReadWriteCreate);
  db.exec("PRAGMA journal_mode = WAL");
  db.exec("PRAGMA synchronous = NORMAL");
  db.exec(
      "CREATE TABLE rows (id INTEGER PRIMARY KEY, line INTEGER NOT NULL, k INTEGER NOT NULL, "
      "label TEXT, description TEXT, min_x REAL, min_y REAL, min_z REAL, max_x REAL, max_y REAL, "
      "max_z REAL)");
  Statement insert = db.prepare(
      "INSERT INTO rows (line, k, label, description, min_x, min_y, min_z, max_x, max_y, max_z) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  PassClock clock(options.window);
  std::int64_t line_no = 0;
  for (int k = 0; k < count; ++k) {
    for (const std::string& line : replays.replay(k)) {
      ++line_no;
      clock.time_line([&] {
        const nlohmann::json parsed = nlohmann::json::parse(line, nullptr, false);
        static const nlohmann::json kNone = nlohmann::json::array();
        const nlohmann::json& detections =
            parsed.is_object() && parsed.contains("detections") ? parsed["detections"] : kNone;
        Transaction transaction(db);
        for (std::int64_t row = 0; row < rows_per_frame; ++row) {
          insert.bind(1, line_no).bind(2, row);
          if (detections.is_array() && !detections.empty()) {
            const nlohmann::json& d = detections[static_cast<std::size_t>(row) % detections.size()];
            insert.bind(3, text_member(d, "label")).bind(4, text_member(d, "description"));
            for (int axis = 0; axis < 3; ++axis) {
              insert.bind(5 + axis, coordinate(d, "min", axis));
              insert.bind(8 + axis, coordinate(d, "max", axis));
            }
          } else {
            for (int column = 3; column <= 10; ++column) insert.bind_null(column);
          }
          insert.run();
          insert.reset();
        }
        transaction.commit();
      });
    }
  }
  return clock.finish(line_no);
}

std::int64_t peak_rss_kb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

nlohmann::json pass_json(const IngestPass& pass) {
  nlohmann::json windows = nlohmann::json::array();
  for (const Window& w : pass.windows)
    windows.push_back({{"first_line", w.first_line},
                       {"lines", w.lines},
                       {"frames_per_second", w.frames_per_second}});
  return {
      {"frames", pass.frames},
      {"windows", windows},
      {"wall_seconds", pass.wall_seconds},
      {"cpu_seconds", pass.cpu_seconds},
      {"frames_per_second", pass.frames_per_second},
      {"latency_ms",
       {{"p50", pass.latency_p50_ms}, {"p99", pass.latency_p99_ms}, {"max", pass.latency_max_ms}}}};
}

}  // namespace

BenchReport run_bench(const BenchOptions& options) {
  BenchReport report;
  report.name = options.name;
  report.lines = static_cast<std::int64_t>(options.lines.size());
  report.repeat = std::max(1, options.repeat);
  const Replays replays(options.lines);
  TempDir dir;
  const std::filesystem::path uncached_db = dir.path() / "uncached.db";
  const std::filesystem::path cached_db = dir.path() / "cached.db";
  {
    Store store = Store::open(uncached_db, OpenMode::kCreate);
    report.uncached = ingest_pass(store, options, replays, 1);
  }
  {
    Store store = Store::open(cached_db, OpenMode::kCreate);
    Statement attach = store.db().prepare("ATTACH ?1 AS filled");
    attach.bind(1, uncached_db.string()).run();
    store.db().exec("INSERT INTO embeddings SELECT * FROM filled.embeddings");
    store.db().exec("DETACH filled");
    report.cached = ingest_pass(store, options, replays, report.repeat);
    Database& db = store.db();
    db.exec("PRAGMA wal_checkpoint(TRUNCATE)");
    const std::int64_t frames = std::max<std::int64_t>(report.cached.frames, 1);
    report.rows_per_frame = static_cast<double>(scene_rows(db)) / static_cast<double>(frames);
    auto live = db.prepare(
        "SELECT count(*) FROM nodes WHERE layer = 'object' AND state IN ('persistent', "
        "'uncertain')");
    live.step();
    report.live_objects = live.column_int(0);
    report.database_bytes = store.file_bytes();
    for (const auto& [name, space] : store.space_by_table()) report.table_bytes[name] = space.pages;
    std::int64_t scene_bytes = report.database_bytes;
    if (!report.table_bytes.empty()) {
      const std::vector<std::string> cache = cache_objects(db);
      scene_bytes = 0;
      for (const auto& [name, bytes] : report.table_bytes)
        if (std::find(cache.begin(), cache.end(), name) == cache.end()) scene_bytes += bytes;
    }
    report.bytes_per_frame = static_cast<double>(scene_bytes) / static_cast<double>(frames);
  }
  report.baseline = baseline_pass(dir.path() / "baseline.db", options, replays, report.repeat,
                                  std::max<std::int64_t>(1, std::llround(report.rows_per_frame)));
  report.cached_over_baseline =
      report.baseline.frames_per_second > 0
          ? report.cached.frames_per_second / report.baseline.frames_per_second
          : 0;
  report.peak_rss_kb = peak_rss_kb();
  return report;
}

nlohmann::json to_json(const BenchReport& report) {
  return {{"format", "lost3dsg.bench/1"},
          {"stream", report.name},
          {"lines", report.lines},
          {"repeat", report.repeat},
          {"uncached", pass_json(report.uncached)},
          {"cached", pass_json(report.cached)},
          {"baseline", pass_json(report.baseline)},
          {"rows_per_frame", report.rows_per_frame},
          {"cached_over_baseline", report.cached_over_baseline},
          {"live_objects", report.live_objects},
          {"database_bytes", report.database_bytes},
          {"bytes_per_frame", report.bytes_per_frame},
          {"table_bytes", report.table_bytes},
          {"peak_rss_kb", report.peak_rss_kb}};
}

std::string to_text(const BenchReport& report) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "bench: %s, %lld lines x %d, %lld live objects at the end\n",
                report.name.c_str(), static_cast<long long>(report.lines), report.repeat,
                static_cast<long long>(report.live_objects));
  out += line;
  out += "pass      frames   wall s    cpu s  frames/s   p50 ms   p99 ms   max ms\n";
  for (const auto& [name, pass] :
       {std::pair<const char*, const IngestPass&>{"uncached", report.uncached},
        {"cached", report.cached},
        {"baseline", report.baseline}}) {
    std::snprintf(line, sizeof line, "%-8s %7lld %8.2f %8.2f %9.0f %8.3f %8.3f %8.3f\n", name,
                  static_cast<long long>(pass.frames), pass.wall_seconds, pass.cpu_seconds,
                  pass.frames_per_second, pass.latency_p50_ms, pass.latency_p99_ms,
                  pass.latency_max_ms);
    out += line;
  }
  std::snprintf(
      line, sizeof line,
      "cached / baseline: %.2f (the baseline parses each line and inserts %lld rows, "
      "one transaction per line)\n",
      report.cached_over_baseline,
      static_cast<long long>(std::max<std::int64_t>(1, std::llround(report.rows_per_frame))));
  out += line;
  std::snprintf(
      line, sizeof line,
      "database: %.1f MB, %.0f B per frame without the embedding cache; peak RSS %.0f MB\n",
      static_cast<double>(report.database_bytes) / 1e6, report.bytes_per_frame,
      static_cast<double>(report.peak_rss_kb) / 1024.0);
  out += line;
  const std::vector<Window>& windows = report.cached.windows;
  if (windows.size() > 1) {
    // The last window may be short; the flatness reading compares full ones.
    const Window& first = windows.front();
    const Window& last = windows.back().lines == first.lines || windows.size() < 3
                             ? windows.back()
                             : windows[windows.size() - 2];
    std::snprintf(
        line, sizeof line,
        "cached over the run: %zu windows of %lld lines; first %.0f frames/s, last full "
        "%.0f frames/s (%.2f of the first)\n",
        windows.size(), static_cast<long long>(first.lines), first.frames_per_second,
        last.frames_per_second,
        first.frames_per_second > 0 ? last.frames_per_second / first.frames_per_second : 0);
    out += line;
  }
  std::vector<std::pair<std::int64_t, std::string>> largest;
  for (const auto& [name, bytes] : report.table_bytes) largest.emplace_back(bytes, name);
  std::sort(largest.rbegin(), largest.rend());
  if (!largest.empty()) {
    out += "largest:";
    for (std::size_t i = 0; i < std::min<std::size_t>(6, largest.size()); ++i) {
      std::snprintf(line, sizeof line, "%s %s %.1f MB", i == 0 ? "" : ",",
                    largest[i].second.c_str(), static_cast<double>(largest[i].first) / 1e6);
      out += line;
    }
    out += "\n";
  }
  return out;
}

Chart throughput_chart(const BenchReport& report) {
  Chart chart;
  chart.title = report.name + " x " + std::to_string(report.repeat) + ": cached ingest";
  chart.x_label = "line";
  chart.y_label = "frames per second";
  Series series;
  series.name = "cached, per window of lines";
  double top = 0;
  for (const Window& w : report.cached.windows) {
    series.points.emplace_back(static_cast<double>(w.first_line), w.frames_per_second);
    top = std::max(top, w.frames_per_second);
  }
  chart.y_max = top > 0 ? 1.25 * top : 1;
  chart.series.push_back(std::move(series));
  return chart;
}

}  // namespace lost3dsg::sim
