// eval/scenario.h: generates a scenario (docs/evaluation.md): a world of rooms, surfaces and
// catalogue objects, a camera path (exploration of every surface, then tracking with moves,
// removals and new objects, in and out of view, then a final revisit of every surface), and
// what a noisy perception stack reports on that path: the frames of docs/ingest-format.md (a `map`
// line first; detections carry `truth`) and the ground truth (truth.h).
// Deterministic: the same options give byte-identical output on every platform. The world and
// the camera path depend on (level, seed) only, the noise on its own streams, so that a noise
// sweep keeps the same world and path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/base/frame.h"
#include "eval/catalogue.h"
#include "eval/rgbd.h"
#include "eval/truth.h"

namespace lost3dsg::sim {

struct NoiseOptions {
  WordingNoise wording;         //!< label, colour, material, description wording
  double miss_rate = 0.10;      //!< a visible instance is not detected
  double false_rate = 0.05;     //!< expected false detections ("truth": null) per frame
  double box_jitter = 0.02;     //!< sd of the box centre per axis, metres
  double size_jitter = 0.05;    //!< sd of the box size, relative
  double depth_noise = 0.01;    //!< sd of a depth cell, relative
  double depth_dropout = 0.02;  //!< a depth cell reads 0 (not measured)
  double min_visible = 0.3;     //!< visible fraction of an instance needed to detect it
};

//! Named noise levels: "none", "low", "default", "high"; nullopt for another name.
std::optional<NoiseOptions> noise_preset(std::string_view name);
nlohmann::json to_json(const NoiseOptions& noise);

struct ScenarioOptions {
  int level = 1;  //!< 1, 2, 3 or 4 (docs/evaluation.md)
  std::uint64_t seed = 0;
  NoiseOptions noise;
  int depth_cols = 32;  //!< 0: frames carry no depth grid
  int depth_rows = 24;
  bool surfaces_in_map = false;  //!< also list the surfaces in the map line
  Intrinsics intrinsics;         //!< 640 x 480, f = 525
  double near = 0.3;             //!< camera range, metres
  double far = 4.0;
  //! RGB-D frames: each frame's depth and colour images (images.depth, images.rgb, written by
  //! the sink of generate_scenario) and the objects' detections as instance masks (COCO's
  //! run-length strings) instead of boxes; surfaces keep their boxes, false detections are
  //! pixel boxes. No depth grid.
  bool rgbd = false;
  RgbdFaults rgbd_faults;
};

//! Receives each RGB-D frame as it is made, with the paths its line gives its images
//! (relative to the stream's folder).
using RgbdSink = std::function<void(const RgbdFrame& frame, const std::string& depth_path,
                                    const std::string& rgb_path)>;

struct Scenario {
  std::string name;                //!< "level2-seed7"
  std::vector<std::string> lines;  //!< frames.jsonl: the map line, then one line per frame
  Truth truth;
};

//! Generates the scenario. Throws std::invalid_argument for a level other than 1..4, a rate
//! outside [0, 1], or RGB-D frames without a sink.
Scenario generate_scenario(const ScenarioOptions& options, const RgbdSink& sink = {});

//! A sink that writes the images as PNGs into `dir` (depth/NNNNNN.png, rgb/NNNNNN.png).
RgbdSink png_sink(const std::filesystem::path& dir);

//! Writes dir/frames.jsonl and dir/truth.json (creating dir). Throws std::runtime_error naming
//! the file on failure.
void write_scenario(const Scenario& scenario, const std::filesystem::path& dir);

}  // namespace lost3dsg::sim
