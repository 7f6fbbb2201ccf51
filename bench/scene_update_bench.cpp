// bench/scene_update_bench.cpp: per-frame latency of the scene update (Google Benchmark), with
// 1,000 and 100,000 objects in the store. Issue #4's budget: 1 ms at 1,000, 20 ms at 100,000,
// excluding embedding: every description of the measured frames is already in the database's
// embedding cache, so the sentence model never runs inside the timed loop.
// The store: objects on a 2 m grid (30 kinds x 2 colours x 20 details: 1,200 descriptions,
// each shared by one object in 1,200), spawned through the engine's
// own updater in exploration frames; then a tracking frame of 10 detections of a cluster of
// 10 objects that a camera watches (updates, the pruning check over every node in range, the
// revision's transaction). Databases are cached in /tmp (LOST3DSG_BENCH_DIR overrides).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <string>

#include "engine/tracking/scene_update.h"
#include "engine/tracking/similarity_models.h"

namespace lost3dsg {
namespace {

const char* kKinds[] = {"mug",      "book",   "bottle", "laptop", "keyboard", "apple",
                        "bowl",     "hammer", "wallet", "remote", "glass",    "plate",
                        "phone",    "lamp",   "towel",  "sponge", "can",      "vase",
                        "scissors", "ruler",  "spoon",  "fork",   "knife",    "box",
                        "pen",      "plant",  "clock",  "shoe",   "banana",   "teddy bear"};
const char* kColours[] = {"red", "blue"};
const char* kDetails[] = {
    "a chipped edge",       "a barcode sticker", "a faded logo",          "a small crack",
    "a name written on it", "a striped pattern", "a scratch on one side", "a round base",
    "a metal clip",         "a missing cap",     "a paper label",         "a dark stain",
    "a rubber grip",        "a floral print",    "a matte finish",        "a bent corner",
    "a price tag",          "a glossy top",      "a short cord",          "two holes"};

Detection object_at(int index, const Eigen::Vector3d& centre) {
  Detection d;
  const int kind = index % 30, variant = (index / 30) % 2, detail = (index / 60) % 20;
  d.label = kKinds[kind];
  d.color = kColours[variant];
  d.material = "plastic";
  d.description =
      std::string(kColours[variant]) + " plastic " + kKinds[kind] + " with " + kDetails[detail];
  d.box = {centre - Eigen::Vector3d(0.05, 0.05, 0.05), centre + Eigen::Vector3d(0.05, 0.05, 0.05)};
  d.confidence = 0.9;
  d.layer = Layer::kObject;
  return d;
}

// The watched cluster: 10 objects 1.5 m in front of a camera at the origin looking along +x.
Eigen::Vector3d cluster_centre(int i) { return {1.5, -0.45 + 0.1 * i, 0.5}; }

Camera watching_camera() {
  Camera camera;
  Eigen::Matrix3d world_R_camera;
  world_R_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  camera.world_T_camera = Eigen::Translation3d(0, 0, 0.5) * Eigen::Quaterniond(world_R_camera);
  return camera;
}

std::filesystem::path database_for(int objects, SimilarityModels& models) {
  const char* dir = std::getenv("LOST3DSG_BENCH_DIR");
  const std::filesystem::path path =
      std::filesystem::path(dir ? dir : "/tmp") /
      ("lost3dsg-scene-update-bench-v2-" + std::to_string(objects) + ".db");
  if (std::filesystem::exists(path)) return path;
  const std::filesystem::path building = path.string() + ".building";
  std::filesystem::remove(building);
  {
    Store store = Store::open(building, OpenMode::kCreate);
    SceneUpdater updater(store, UpdateConfig::builtin("default"), models);
    Frame frame;
    frame.mode = Mode::kExploration;
    for (int i = 0; i < 10; ++i) frame.detections.push_back(object_at(i, cluster_centre(i)));
    updater.apply(frame);
    // The rest on a 2 m grid from 10 m away: out of the camera's 4 m range.
    const int side = static_cast<int>(std::ceil(std::sqrt(objects - 10)));
    frame.detections.clear();
    for (int i = 10; i < objects; ++i) {
      const int k = i - 10;
      frame.detections.push_back(object_at(i, {10.0 + 2.0 * (k % side), 2.0 * (k / side), 0.5}));
      if (frame.detections.size() == 200 || i + 1 == objects) {
        ++frame.seq;
        updater.apply(frame);
        frame.detections.clear();
      }
    }
  }
  std::filesystem::rename(building, path);
  return path;
}

// One tracking frame after another of the watched cluster. `jitter`: standard deviation (metres)
// of the noise added to every box coordinate of every frame, as a real detector's boxes move; 0:
// the same boxes every frame, so sightings change no node and write no version.
void run_tracking_frames(benchmark::State& state, double jitter) {
  SimilarityModels models;
  try {
    models = SimilarityModels::load_default();
  } catch (const std::exception& error) {
    state.SkipWithError(error.what());
    return;
  }
  const int objects = static_cast<int>(state.range(0));
  const std::filesystem::path original = database_for(objects, models);
  const std::filesystem::path copy = original.string() + ".run";
  std::filesystem::copy_file(original, copy, std::filesystem::copy_options::overwrite_existing);
  {
    Store store = Store::open(copy, OpenMode::kExisting);
    SceneUpdater updater(store, UpdateConfig::builtin("default"), models);
    Frame frame;
    frame.mode = Mode::kTracking;
    frame.camera = watching_camera();
    frame.seq = 1'000'000;
    for (int i = 0; i < 10; ++i) frame.detections.push_back(object_at(i, cluster_centre(i)));
    const std::vector<Detection> exact = frame.detections;
    std::mt19937 random(7);
    std::normal_distribution<double> noise(0, jitter);
    for (auto _ : state) {
      ++frame.seq;
      if (jitter > 0) {
        state.PauseTiming();
        for (std::size_t i = 0; i < exact.size(); ++i) {
          for (int axis = 0; axis < 3; ++axis) {
            frame.detections[i].box.min[axis] = exact[i].box.min[axis] + noise(random);
            frame.detections[i].box.max[axis] = exact[i].box.max[axis] + noise(random);
          }
        }
        state.ResumeTiming();
      }
      updater.apply(frame);
    }
    state.counters["objects"] = objects;
  }
  std::filesystem::remove(copy);
  std::filesystem::remove(copy.string() + "-wal");
  std::filesystem::remove(copy.string() + "-shm");
}
void TrackingFrame(benchmark::State& state) { run_tracking_frames(state, 0); }
void TrackingFrameJittered(benchmark::State& state) { run_tracking_frames(state, 0.005); }
BENCHMARK(TrackingFrame)
    ->Arg(1'000)
    ->Arg(100'000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(TrackingFrameJittered)
    ->Arg(1'000)
    ->Arg(100'000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace lost3dsg

BENCHMARK_MAIN();
