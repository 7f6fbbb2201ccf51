// bench/query_bench.cpp: costs of answering questions on a large scene (Google Benchmark), against
// the targets of docs/query-language.md, "Performance": at 10,000 objects and 1,000,000 node
// versions, `where is the red hammer` <= 20 ms with the phrase embedded, one node as of a past
// revision <= 2 ms, the whole scene at a past revision (`lost3dsg export --at-revision`) <= 100 ms.
//
// The database is written through the engine's own RevisionWriter (engine/store/scene_graph.h), as
// the scene update writes it, once: about 27 minutes on the 2-core development machine, 317 MB,
// kept as /tmp/lost3dsg-query-bench-<kSceneVersion>-schema<N>.db and reused by later runs (a new
// schema migration writes a new one; change kSceneVersion with the generator).
// The scene: 10 rooms of 10 surfaces; 10,000 objects of 40 labels, 9 colours, 8 materials and
// 2,880 descriptions (each node's description embedding stored, as the scene update stores it);
// 100 frames spawn them, then 98,989 frames of 10 changes each: 88 % seen again (box jitter),
// 8 % moved to another surface, 3 % marked uncertain (recovered when next changed), 1 % removed
// and replaced by a new object. That is 99,090 revisions and exactly 1,000,000 node versions.
// Observations (detections) are not written: no benchmarked question reads them.
// Needs the offline models (./setup.sh) for the semantic scorer and the description embeddings;
// without them the scene is built without embeddings and only the lexical scorer runs.
// Every benchmark answers once before it is timed, on a connection it keeps open (the figures of
// a long-running reader: the shell, a daemon, a planner holding a Store), read through the file
// (mapped:0, as the commands read) or memory-mapped (mapped:1, as the shell reads; see
// Store::map_into_memory). BM_ExportFreshConnection opens a new connection for every export, as
// a `lost3dsg export` process does.
//   build/bench/query_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/export/scene_export.h"
#include "engine/store/migrations.h"
#include "engine/store/scene_graph.h"
#include "engine/store/store.h"
#include "engine/tracking/similarity_models.h"
#include "query/executor.h"
#include "query/phrase_scorer.h"

namespace lost3dsg {
namespace {

namespace fs = std::filesystem;
using query::QueryEngine;

// Bump with any change of the generator below: the cached file is named after it.
constexpr const char* kSceneVersion = "v1";

constexpr int kRooms = 10;
constexpr int kSurfacesPerRoom = 10;
constexpr int kObjects = 10'000;
constexpr int kSpawnFrames = 100;
constexpr int kChangesPerFrame = 10;
constexpr std::int64_t kVersions = 1'000'000;
constexpr double kFirstStamp = 1765650000.0;

constexpr std::array<const char*, kRooms> kRoomNames = {
    "kitchen", "office",  "living room", "bedroom", "bathroom",
    "garage",  "hallway", "dining room", "laundry", "study"};
constexpr std::array<const char*, kSurfacesPerRoom> kSurfaceLabels = {
    "table", "desk",    "shelf", "counter",   "cabinet",
    "bench", "dresser", "stool", "sideboard", "workbench"};
constexpr std::array<const char*, 40> kLabels = {
    "hammer", "mug",    "book",  "bottle", "laptop",  "spoon",    "box",         "tape roll",
    "ruler",  "plate",  "bowl",  "cup",    "pen",     "scissors", "screwdriver", "wrench",
    "phone",  "remote", "lamp",  "vase",   "toy car", "ball",     "shoe",        "hat",
    "towel",  "sponge", "knife", "fork",   "glass",   "jar",      "can",         "bag",
    "keys",   "wallet", "clock", "plant",  "candle",  "notebook", "stapler",     "headphones"};
constexpr std::array<const char*, 9> kColours = {"red",    "blue", "green", "black",        "white",
                                                 "yellow", "gray", "brown", "red and brown"};
constexpr std::array<const char*, 8> kMaterials = {"wood",  "metal",  "plastic", "ceramic",
                                                   "glass", "fabric", "paper",   "wood and metal"};
constexpr std::array<const char*, 8> kDetails = {
    "with a scratched surface",   "with a blue logo",    "with a chipped edge",
    "with a sticker on the side", "with a worn handle",  "with a striped pattern",
    "with a small dent",          "that looks brand new"};

Box box_of(double x0, double y0, double z0, double x1, double y1, double z1) {
  Box box;
  box.min = {x0, y0, z0};
  box.max = {x1, y1, z1};
  return box;
}

EventRecord event(EventKind kind, std::string reason) {
  return {kind, std::move(reason), std::nullopt, nullptr};
}

//! Writes the scene described at the top of this file into `path`, revision by revision.
class SceneWriter {
 public:
  SceneWriter(Store& store, SentenceEncoder* sentences)
      : store_(store), sentences_(sentences), random_(20260513) {}

  void write() {
    write_map();
    const auto started = std::chrono::steady_clock::now();
    std::int64_t seq = 0;
    for (int frame = 0; frame < kSpawnFrames; ++frame) {
      RevisionWriter writer(store_, frame_info(++seq, kObjects / kSpawnFrames));
      for (int i = 0; i < kObjects / kSpawnFrames; ++i) {
        live_.push_back(new_object(seq));
        spawn(writer, live_.back());
      }
      writer.commit();
    }
    const std::int64_t frames = (kVersions - versions_) / kChangesPerFrame;
    for (std::int64_t frame = 0; frame < frames; ++frame) {
      RevisionWriter writer(store_, frame_info(++seq, kChangesPerFrame));
      for (std::size_t index : distinct_objects()) change(writer, index, seq);
      writer.commit();
      if ((frame + 1) % 10'000 == 0) {
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        std::cerr << "query_bench: " << frame + 1 << " of " << frames << " frames written ("
                  << seconds << " s)\n";
      }
    }
  }

 private:
  void write_map() {
    RevisionInfo map;
    map.kind = "map";
    RevisionWriter writer(store_, map);
    for (int r = 0; r < kRooms; ++r) {
      Node room;
      room.layer = Layer::kRoom;
      room.name = room.label = kRoomNames[r];
      room.box = box_of(10.0 * r, 0, 0, 10.0 * r + 8, 6, 3);
      writer.spawn(room, event(EventKind::kMap, "room of the map"));
      rooms_.push_back(room);
      for (int s = 0; s < kSurfacesPerRoom; ++s) {
        Node surface;
        surface.layer = Layer::kSupport;
        surface.label = kSurfaceLabels[s];
        surface.name = std::string(kRoomNames[r]) + " " + kSurfaceLabels[s];
        surface.parent_id = room.id;
        const double x = 10.0 * r + 0.2 + 1.6 * (s % 5), y = 0.5 + 3.0 * (s / 5);
        surface.box = box_of(x, y, 0, x + 1.2, y + 1.0, 0.75);
        writer.spawn(surface, event(EventKind::kMap, "surface of the map"));
        surfaces_.push_back(surface);
      }
    }
    versions_ += kRooms * (kSurfacesPerRoom + 1);
    writer.commit();
  }

  RevisionInfo frame_info(std::int64_t seq, int detections) {
    RevisionInfo info;
    info.kind = "frame";
    info.source = "bench";
    info.seq = seq;
    info.stamp = kFirstStamp + 0.5 * static_cast<double>(seq);
    info.mode = Mode::kTracking;
    info.n_detections = detections;
    return info;
  }

  double uniform(double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(random_);
  }
  std::size_t pick(std::size_t count) {
    return std::uniform_int_distribution<std::size_t>(0, count - 1)(random_);
  }

  //! A place for an object: on a surface (90 %), on a room's floor (9 %) or outside (1 %).
  void place(Node& node) {
    const double roll = uniform(0, 1);
    const Eigen::Vector3d size(uniform(0.05, 0.3), uniform(0.05, 0.3), uniform(0.03, 0.3));
    Eigen::Vector3d min;
    if (roll < 0.90) {
      const Node& surface = surfaces_[pick(surfaces_.size())];
      node.parent_id = surface.id;
      min = {uniform(surface.box.min.x(), surface.box.max.x() - size.x()),
             uniform(surface.box.min.y(), surface.box.max.y() - size.y()), surface.box.max.z()};
    } else if (roll < 0.99) {
      const Node& room = rooms_[pick(rooms_.size())];
      node.parent_id = room.id;
      min = {uniform(room.box.min.x(), room.box.max.x() - size.x()),
             uniform(room.box.min.y(), room.box.max.y() - size.y()), 0};
    } else {
      node.parent_id.reset();
      min = {uniform(0, 100), uniform(-10, -2), 0};
    }
    node.box.min = min;
    node.box.max = min + size;
  }

  Node new_object(std::int64_t seq) {
    Node node;
    node.layer = Layer::kObject;
    node.label = kLabels[pick(kLabels.size())];
    node.color = kColours[pick(kColours.size())];
    node.material = kMaterials[pick(kMaterials.size())];
    node.description = *node.color + " " + node.label + " " + kDetails[pick(kDetails.size())];
    node.first_seen_seq = node.last_seen_seq = seq;
    node.observations = 1;
    place(node);
    return node;
  }

  void spawn(RevisionWriter& writer, Node& node) {
    writer.spawn(node, event(EventKind::kSpawn, "no live node like it"));
    ++versions_;
    if (sentences_ == nullptr) return;
    const std::vector<float>& vector = embedding(*node.description);
    writer.set_embedding(node.id, sentences_->model_id(), 1, vector);
  }

  //! The description's embedding, computed once per distinct text.
  const std::vector<float>& embedding(const std::string& text) {
    auto it = embeddings_.find(text);
    if (it == embeddings_.end()) {
      it = embeddings_.emplace(text, sentences_->embed(std::vector<std::string>{text}).front())
               .first;
    }
    return it->second;
  }

  std::vector<std::size_t> distinct_objects() {
    std::vector<std::size_t> chosen;
    while (chosen.size() < kChangesPerFrame) {
      const std::size_t index = pick(live_.size());
      if (std::find(chosen.begin(), chosen.end(), index) == chosen.end()) chosen.push_back(index);
    }
    return chosen;
  }

  //! One new version of the object at `index` (or its removal and a new object in its stead).
  void change(RevisionWriter& writer, std::size_t index, std::int64_t seq) {
    Node& node = live_[index];
    const double roll = uniform(0, 1);
    if (roll < 0.01) {
      writer.remove(node.id, event(EventKind::kRemove, "in view and not detected 3 times"));
      node = new_object(seq);
      spawn(writer, node);
      return;
    }
    if (node.state == NodeState::kUncertain) {
      node.state = NodeState::kPersistent;
      seen(node, seq);
      writer.update(node, event(EventKind::kRecover, "detected again where it was"));
    } else if (roll < 0.04) {
      node.state = NodeState::kUncertain;
      writer.update(node, event(EventKind::kUncertain, "in view and not detected"));
    } else if (roll < 0.12) {
      place(node);
      seen(node, seq);
      writer.update(node, event(EventKind::kMove, "moved: same identity, new place"));
    } else {
      const Eigen::Vector3d jitter(uniform(-0.005, 0.005), uniform(-0.005, 0.005), 0);
      node.box.min += jitter;
      node.box.max += jitter;
      seen(node, seq);
      writer.update(node, event(EventKind::kUpdate, "seen at its place"));
    }
    ++versions_;
  }

  static void seen(Node& node, std::int64_t seq) {
    node.last_seen_seq = seq;
    ++node.observations;
  }

  Store& store_;
  SentenceEncoder* sentences_;
  std::mt19937_64 random_;
  std::vector<Node> rooms_, surfaces_, live_;
  std::int64_t versions_ = 0;
  std::map<std::string, std::vector<float>> embeddings_;
};

//! The offline models, or none when they are not installed (then: lexical only, no embeddings).
const SimilarityModels* models() {
  static const std::unique_ptr<SimilarityModels> loaded =
      []() -> std::unique_ptr<SimilarityModels> {
    try {
      return std::make_unique<SimilarityModels>(SimilarityModels::load_default());
    } catch (const std::exception& error) {
      std::cerr << "query_bench: no semantic scorer (" << error.what() << ")\n";
      return nullptr;
    }
  }();
  return loaded.get();
}

//! The scene's file, written on first use by this or an earlier run.
const fs::path& scene_path() {
  static const fs::path path = [] {
    const std::string name = std::string("lost3dsg-query-bench-") + kSceneVersion + "-schema" +
                             std::to_string(latest_schema_version()) +
                             (models() != nullptr ? "" : "-no-embeddings") + ".db";
    const fs::path file = fs::temp_directory_path() / name;
    if (fs::exists(file)) return file;
    const fs::path partial = file.string() + ".partial";
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(partial.string() + suffix);
    std::cerr << "query_bench: writing " << file << " (once; minutes)\n";
    const auto started = std::chrono::steady_clock::now();
    {
      Store store = Store::open(partial, OpenMode::kCreate);
      // Only for this throwaway file: no fsync at WAL checkpoints.
      store.db().exec("PRAGMA synchronous = OFF");
      SceneWriter(store, models() != nullptr ? models()->sentences() : nullptr).write();
    }
    fs::rename(partial, file);
    std::cerr << "query_bench: written in "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()
              << " s\n";
    return file;
  }();
  return path;
}

enum class Scorer { kSemantic, kLexical };

const query::PhraseScorer* scorer_or_skip(benchmark::State& state, Scorer which) {
  static const query::LexicalScorer lexical;
  static const std::unique_ptr<query::PhraseScorer> semantic =
      models() != nullptr ? query::make_scorer("semantic") : nullptr;
  if (which == Scorer::kLexical) return &lexical;
  if (semantic == nullptr) state.SkipWithError("offline models missing: run ./setup.sh");
  return semantic.get();
}

//! A revision in the middle of the history: most nodes have versions before and after it.
std::int64_t middle_revision(Store& store) { return store.head_revision() / 2; }

//! The scene opened read-only, as the commands open it; memory-mapped when the benchmark's
//! argument "mapped" is 1, as the shell keeps it (Store::map_into_memory).
Store open_scene(const benchmark::State& state) {
  Store store = Store::open(scene_path(), OpenMode::kReadOnly);
  if (state.range(0) == 1) store.map_into_memory();
  return store;
}

// Adds a "min" statistic to --benchmark_repetitions runs: on a shared machine the fastest run is
// the best estimate of the uncontended time.
void with_min(benchmark::internal::Benchmark* b) {
  b->ComputeStatistics(
      "min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
  b->Unit(benchmark::kMillisecond);
}

//! Runs a benchmark on a connection that reads through the file and on one memory-mapped.
void read_or_mapped(benchmark::internal::Benchmark* b) { b->ArgName("mapped")->Arg(0)->Arg(1); }

//! One question, answered from a read-only connection as `lost3dsg query` opens it. "{mid}"
//! in the text stands for the middle revision.
void BM_Ask(benchmark::State& state, Scorer which, std::string text) {
  const query::PhraseScorer* scorer = scorer_or_skip(state, which);
  if (scorer == nullptr) return;
  Store store = open_scene(state);
  if (const std::size_t at = text.find("{mid}"); at != std::string::npos)
    text.replace(at, 5, std::to_string(middle_revision(store)));
  QueryEngine engine(store, *scorer);
  std::size_t results = engine.ask(text).results.size();  // warm-up: pages mapped in
  for (auto _ : state) results = engine.ask(text).results.size();
  state.counters["results"] = static_cast<double>(results);
  state.SetLabel(text);
}
BENCHMARK_CAPTURE(BM_Ask, red_hammer_semantic, Scorer::kSemantic, "where is the red hammer")
    ->Apply(with_min)
    ->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_Ask, red_hammer_lexical, Scorer::kLexical, "where is the red hammer")
    ->Apply(with_min)
    ->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_Ask, blue_logo_semantic, Scorer::kSemantic,
                  "where is the mug with the blue logo")
    ->Apply(with_min)
    ->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_Ask, count_mugs_semantic, Scorer::kSemantic, "how many mugs are there")
    ->Apply(with_min)
    ->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_Ask, near_laptop_semantic, Scorer::kSemantic, "what is near the laptop")
    ->Apply(with_min)
    ->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_Ask, list_objects_past, Scorer::kLexical, "list objects at revision {mid}")
    ->Apply(with_min)
    ->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_Ask, red_hammer_past_semantic, Scorer::kSemantic,
                  "where was the red hammer at revision {mid}")
    ->Apply(with_min)
    ->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_Ask, red_hammer_past_lexical, Scorer::kLexical,
                  "where was the red hammer at revision {mid}")
    ->Apply(with_min)
    ->Apply(read_or_mapped);

//! Where one node was at the middle revision: its version, room and surface then.
void BM_NodeAtRevision(benchmark::State& state) {
  const query::PhraseScorer* scorer = scorer_or_skip(state, Scorer::kLexical);
  Store store = open_scene(state);
  const std::int64_t revision = middle_revision(store);
  std::vector<std::int64_t> alive;  // the objects alive then
  auto ids =
      store.db().prepare("SELECT n.id " + Store::versions_alive_at(VersionsAccess::kByNode, "?1") +
                         " AND n.layer = 'object'");
  ids.bind(1, revision);
  while (ids.step()) alive.push_back(ids.column_int(0));
  QueryEngine engine(store, *scorer);
  for (std::int64_t id : alive) engine.node_at(id, revision);  // warm-up: pages mapped in
  std::size_t step = 0, found = 0;
  for (auto _ : state) {
    // Another node each time, so that no cache line stays hot for the next lookup.
    const std::int64_t id = alive[(step++ * 7919) % alive.size()];
    found += engine.node_at(id, revision).has_value() ? 1 : 0;
  }
  if (found != step) state.SkipWithError("a node alive at the revision was not found");
}
BENCHMARK(BM_NodeAtRevision)->Apply(with_min)->Apply(read_or_mapped)->Unit(benchmark::kMicrosecond);

//! The whole scene at a revision as `lost3dsg export --at-revision R` prints it (JSON text), at
//! `fraction` of the history (0.5: the middle).
void BM_ExportAtRevision(benchmark::State& state, double fraction) {
  Store store = open_scene(state);
  const auto revision =
      static_cast<std::int64_t>(fraction * static_cast<double>(store.head_revision()));
  std::size_t bytes = export_scene_json(store, {revision, false}).size();  // warm-up
  for (auto _ : state) bytes = export_scene_json(store, {revision, false}).size();
  state.counters["bytes"] = static_cast<double>(bytes);
  state.SetLabel("revision " + std::to_string(revision));
}
BENCHMARK_CAPTURE(BM_ExportAtRevision, early, 0.1)->Apply(with_min)->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_ExportAtRevision, middle, 0.5)->Apply(with_min)->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_ExportAtRevision, late, 0.9)->Apply(with_min)->Apply(read_or_mapped);
BENCHMARK_CAPTURE(BM_ExportAtRevision, head, 1.0)->Apply(with_min)->Apply(read_or_mapped);

//! The same at the middle revision from a connection opened for it, as a `lost3dsg export`
//! process reads (mapped:0; the process also takes about 0.2 s to start). Mapped, every page
//! read is a page fault the first time.
void BM_ExportFreshConnection(benchmark::State& state) {
  const std::int64_t revision = [] {
    Store store = Store::open(scene_path(), OpenMode::kReadOnly);
    return middle_revision(store);
  }();
  for (auto _ : state) {
    Store store = open_scene(state);
    benchmark::DoNotOptimize(export_scene_json(store, {revision, false}));
  }
}
BENCHMARK(BM_ExportFreshConnection)->Apply(with_min)->Apply(read_or_mapped);

//! The same as a JSON tree (export_scene(): eval, tests, --pretty), at the middle revision.
void BM_ExportTree(benchmark::State& state) {
  Store store = Store::open(scene_path(), OpenMode::kReadOnly);
  const std::int64_t revision = middle_revision(store);
  benchmark::DoNotOptimize(export_scene(store, {revision, false}));  // warm-up
  for (auto _ : state) benchmark::DoNotOptimize(export_scene(store, {revision, false}));
}
BENCHMARK(BM_ExportTree)->Apply(with_min);

}  // namespace
}  // namespace lost3dsg

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  lost3dsg::scene_path();  // written before any timing starts
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
