// bench/draw_bench.cpp: the cost of the scene for people and planners (engine/draw/scene_drawing.h,
// engine/export/planner_export.h; Google Benchmark) against docs/planning.md's targets: the map of
// a 2,000-object scene in at most 200 ms, its planner JSON in at most 50 ms.
// The scene, written once per run through RevisionWriter into a temporary database: 100 rooms of
// 8 x 6 m on a 10 x 10 grid, each with 3 surfaces and 20 objects (15 on the surfaces, 5 on the
// floor, 1 in 20 uncertain), colours from a list of names; then 200 frames with a camera walking
// the rooms, for the camera path and view cones.
//   build/bench/draw_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <filesystem>
#include <random>
#include <string>

#include "engine/draw/scene_drawing.h"
#include "engine/export/planner_export.h"
#include "engine/store/scene_graph.h"
#include "engine/store/store.h"

namespace lost3dsg {
namespace {

namespace fs = std::filesystem;

constexpr int kGrid = 10;  // rooms per side
constexpr int kSurfacesPerRoom = 3;
constexpr int kObjectsPerRoom = 20;
constexpr int kFrames = 200;
const char* const kLabels[] = {"mug",  "book",   "bottle", "laptop", "hammer",   "bowl",
                               "lamp", "remote", "plant",  "clock",  "scissors", "tape roll"};
const char* const kColours[] = {"red",   "blue",  "green",         "black", "white",
                                "brown", "olive", "red and brown", "teal",  "unknown-ish"};

Box box_of(double x0, double y0, double z0, double x1, double y1, double z1) {
  Box box;
  box.min = {x0, y0, z0};
  box.max = {x1, y1, z1};
  return box;
}

EventRecord event(EventKind kind) { return {kind, "bench", std::nullopt, nullptr}; }

Node node_of(Layer layer, std::string label, const Box& box, std::optional<std::int64_t> parent) {
  Node node;
  node.layer = layer;
  node.label = std::move(label);
  node.box = box;
  node.parent_id = parent;
  return node;
}

//! The rooms, their surfaces and objects, in one revision.
void write_scene(Store& store) {
  std::mt19937 random(20260516);
  auto uniform = [&](double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(random);
  };
  RevisionInfo map;
  map.kind = "map";
  RevisionWriter writer(store, map);
  for (int r = 0; r < kGrid * kGrid; ++r) {
    const double x = 9.0 * (r % kGrid), y = 7.0 * (r / kGrid);
    Node room = node_of(Layer::kRoom, "room " + std::to_string(r), box_of(x, y, 0, x + 8, y + 6, 3),
                        std::nullopt);
    room.name = room.label;
    writer.spawn(room, event(EventKind::kMap));
    std::vector<Node> surfaces;
    for (int s = 0; s < kSurfacesPerRoom; ++s) {
      const double sx = x + 0.5 + 2.6 * s;
      surfaces.push_back(
          node_of(Layer::kSupport, "table", box_of(sx, y + 1, 0, sx + 2, y + 2.2, 0.75), room.id));
      writer.spawn(surfaces.back(), event(EventKind::kMap));
    }
    for (int o = 0; o < kObjectsPerRoom; ++o) {
      const Node* surface = o < 15 ? &surfaces[o % kSurfacesPerRoom] : nullptr;
      const Box area =
          surface != nullptr ? surface->box : box_of(x + 0.5, y + 3, 0, x + 7.5, y + 5.5, 0);
      const double size = uniform(0.05, 0.3);
      const double ox = uniform(area.min.x(), area.max.x() - size);
      const double oy = uniform(area.min.y(), area.max.y() - size);
      Node object = node_of(Layer::kObject, kLabels[(r + o) % std::size(kLabels)],
                            box_of(ox, oy, area.max.z(), ox + size, oy + size, area.max.z() + size),
                            surface != nullptr ? surface->id : room.id);
      object.color = kColours[(r * 7 + o) % std::size(kColours)];
      if ((r + o) % 20 == 0) object.state = NodeState::kUncertain;
      writer.spawn(object, event(EventKind::kSpawn));
    }
  }
  writer.commit();
}

//! kFrames frames, each with a camera a step further along the rooms, looking along +x.
void write_frames(Store& store) {
  Eigen::Matrix3d world_R_camera;
  world_R_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  for (int f = 0; f < kFrames; ++f) {
    RevisionInfo frame;
    frame.kind = "frame";
    frame.source = "bench";
    frame.seq = f + 1;
    frame.stamp = 1765650000.0 + f;
    frame.mode = Mode::kTracking;
    Camera camera;
    camera.world_T_camera = Eigen::Translation3d(0.45 * f, 3 + 7.0 * (f % kGrid), 1.2) *
                            Eigen::Quaterniond(world_R_camera);
    frame.camera = camera;
    RevisionWriter writer(store, frame);
    writer.commit();
  }
}

//! The scene's database, written before the first benchmark and removed at exit.
struct BenchScene {
  fs::path dir;
  fs::path db;
  BenchScene() {
    std::string pattern = (fs::temp_directory_path() / "lost3dsg-draw-bench-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir = pattern;
    db = dir / "scene.db";
    Store store = Store::open(db, OpenMode::kCreate);
    write_scene(store);
    write_frames(store);
  }
  ~BenchScene() {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }
};

const BenchScene& scene() {
  static const BenchScene bench_scene;
  return bench_scene;
}

DrawOptions head(Store& store, bool cameras) {
  DrawOptions options;
  options.revision = store.head_revision();
  options.camera_path = options.view_cones = cameras;
  return options;
}

//! The map's pixels: the scene read and drawn (state.range(0): with the cameras).
void BM_DrawMap(benchmark::State& state) {
  Store store = Store::open(scene().db, OpenMode::kReadOnly);
  const DrawOptions options = head(store, state.range(0) != 0);
  MapImage map;
  for (auto _ : state) benchmark::DoNotOptimize(map = draw_map(store, options));
  state.counters["cols"] = map.cols;
  state.counters["rows"] = map.rows;
}
BENCHMARK(BM_DrawMap)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

//! What `lost3dsg draw DB --map FILE.png` does after its start: open, read, draw, write the PNG.
void BM_WriteMapFreshConnection(benchmark::State& state) {
  const fs::path png = scene().dir / "map.png";
  for (auto _ : state) {
    Store store = Store::open(scene().db, OpenMode::kReadOnly);
    write_map(store, head(store, state.range(0) != 0), png);
  }
  state.counters["bytes"] = static_cast<double>(fs::file_size(png));
}
BENCHMARK(BM_WriteMapFreshConnection)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_SceneDot(benchmark::State& state) {
  Store store = Store::open(scene().db, OpenMode::kReadOnly);
  const DrawOptions options = head(store, false);
  for (auto _ : state) benchmark::DoNotOptimize(scene_dot(store, options));
}
BENCHMARK(BM_SceneDot)->Unit(benchmark::kMillisecond);

//! The planner JSON of the scene, as text (state.range(0): --max-tokens, 0 for none).
void BM_PlannerExport(benchmark::State& state) {
  Store store = Store::open(scene().db, OpenMode::kReadOnly);
  PlannerOptions options;
  options.revision = store.head_revision();
  if (state.range(0) > 0) options.max_tokens = state.range(0);
  std::string text;
  for (auto _ : state) benchmark::DoNotOptimize(text = export_planner(store, options).dump());
  state.counters["bytes"] = static_cast<double>(text.size());
}
BENCHMARK(BM_PlannerExport)->Arg(0)->Arg(4000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lost3dsg

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  lost3dsg::scene();  // written before any timing starts
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
