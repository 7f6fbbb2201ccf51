// bench/perception_bench.cpp: one 640 x 480 RGB-D frame with 10 instance masks from its PNGs to
// boxes (Google Benchmark), as ingest reads it: the frame's line parsed, the depth and colour
// PNGs decoded, the masks' COCO strings decoded, and each mask through the perception module
// (erode, back-project, voxel grid, outlier filter, clusters, boxes, colour). Issue #15's budget:
// 15 ms on one core. The frame is the simulator's (sim --rgbd): a table of 10 objects seen from
// 1.5 m with the default faults, written once to a temporary folder.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "bench/table_scene.h"
#include "eval/scenario.h"
#include "ingest/frame_parser.h"
#include "ingest/instance_mask.h"

namespace lost3dsg {
namespace {

// The frame's line, its images written into `dir`.
std::string table_frame(const std::filesystem::path& dir) {
  const sim::World world = bench::table_world();
  const Camera camera = bench::table_camera();
  const sim::RgbdFrame frame = sim::render_rgbd(world, camera, {}, 6.0, 11);
  sim::png_sink(dir)(frame, "depth/0.png", "rgb/0.png");
  nlohmann::json detections = nlohmann::json::array();
  for (const auto& [entity, mask] : frame.masks) {
    detections.push_back(
        {{"label", bench::kTableKinds[entity - 1]},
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
