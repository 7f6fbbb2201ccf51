// bench/perception_bench.cpp: one 640 x 480 RGB-D frame with 10 instance masks from its PNGs to
// boxes (Google Benchmark), as ingest reads it: the frame's line parsed, the depth and colour
// PNGs decoded, the masks' COCO strings decoded, and each mask through the perception module
// (erode, back-project, voxel grid, outlier filter, clusters, boxes, colour). Issue #15's budget:
// 15 ms on one core. The frame is the simulator's (sim --rgbd): a table of 10 objects seen from
// 1.5 m with the default faults, written once to a temporary folder.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "eval/rgbd.h"
#include "eval/scenario.h"
#include "eval/sim_visibility.h"
#include "ingest/frame_parser.h"
#include "ingest/instance_mask.h"

namespace lost3dsg {
namespace {

// The frame's line, its images written into `dir`.
std::string table_frame(const std::filesystem::path& dir) {
  sim::World world;
  world.rooms.push_back({"kitchen", Box{{0, 0, 0}, {5, 5, 2.6}}});
  sim::Random random(7);
  sim::Entity table{"table-1", sim::random_appearance(sim::catalogue().kind("table"), 0, random),
                    true,      Box{{1.5, 2, 0}, {3.5, 3, 0.75}},
                    true,      -1};
  world.entities.push_back(table);
  const char* kinds[] = {"mug",   "book", "bottle", "apple", "bowl",
                         "phone", "can",  "vase",   "glass", "wallet"};
  for (int i = 0; i < 10; ++i) {
    const double x = 1.65 + 0.36 * (i % 5), y = 2.15 + 0.45 * (i / 5);
    world.entities.push_back({std::string(kinds[i]) + "-1",
                              sim::random_appearance(sim::catalogue().kind(kinds[i]), 0, random),
                              false, Box{{x, y, 0.75}, {x + 0.12, y + 0.12, 0.9}}, true, 0});
  }
  const Camera camera = sim::look_at({2.5, 0.9, 1.3}, {2.5, 2.5, 0.8}, {}, 0.3, 4.0);
  const sim::RgbdFrame frame = sim::render_rgbd(world, camera, {}, 6.0, 11);
  sim::png_sink(dir)(frame, "depth/0.png", "rgb/0.png");
  nlohmann::json detections = nlohmann::json::array();
  for (const auto& [entity, mask] : frame.masks) {
    detections.push_back(
        {{"label", kinds[entity - 1]},
         {"mask", {{"size", {mask.rows, mask.cols}}, {"counts", coco_string(counts_of(mask))}}}});
  }
  const Eigen::Quaterniond q(camera.world_T_camera.linear());
  const Eigen::Vector3d p = camera.world_T_camera.translation();
  return nlohmann::json{
      {"type", "frame"},
      {"seq", 1},
      {"stamp", 1.0},
      {"camera",
       {{"position", {p.x(), p.y(), p.z()}}, {"orientation", {q.x(), q.y(), q.z(), q.w()}}}},
      {"images",
       {{"depth", {{"path", "depth/0.png"}, {"scale", 0.001}}}, {"rgb", {{"path", "rgb/0.png"}}}}},
      {"detections", detections}}
      .dump();
}

void BM_FrameOfTenMasksToBoxes(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "lost3dsg-perception-bench";
  const std::string line = table_frame(dir);
  const ParseContext context{1, dir, {}, {}};
  std::size_t boxes = 0;
  for (auto _ : state) {
    auto parsed = parse_line(line, context);
    if (auto* error = std::get_if<InputError>(&parsed)) {
      state.SkipWithError(error->to_string().c_str());
      return;
    }
    boxes = std::get<Frame>(std::get<InputLine>(parsed)).detections.size();
    benchmark::DoNotOptimize(parsed);
  }
  state.counters["masks"] = static_cast<double>(boxes);
}
BENCHMARK(BM_FrameOfTenMasksToBoxes)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lost3dsg

BENCHMARK_MAIN();
