// eval/rgbd.h: the simulator's RGB-D camera and segmenter (`lost3dsg sim --rgbd`,
// docs/evaluation.md "RGB-D streams"): a frame's depth and colour images and the instance masks
// of the objects in view, rendered from the world with the faults of real sensors and
// segmenters: depth noise growing with distance, depth missing at silhouettes and on dark or
// shiny objects, masks that bleed onto their surroundings or miss part of their object, and
// masks of two touching objects merged into one. Deterministic per seed.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "engine/base/frame.h"
#include "engine/perception/perception.h"
#include "eval/world.h"

namespace lost3dsg::sim {

struct RgbdFaults {
  double depth_noise = 0.0015;  //!< a pixel's depth sd is this x depth^2 (metres: 6 mm at 2 m)
  double edge_dropout = 0.5;    //!< P(a pixel at a silhouette reads 0)
  double dark_dropout = 0.3;    //!< P(a pixel of a dark, metal or glass object reads 0)
  int bleed_min = 2;            //!< a mask spills this many pixels over its object, or more
  int bleed_max = 6;            //!< ... up to this many
  double partial_rate = 0.15;   //!< P(a mask misses a side of its object instead)
  double merge_rate = 0.05;     //!< P(a mask also takes a touching object's pixels)
};

//! One frame of the RGB-D camera and its segmenter.
struct RgbdFrame {
  int rows = 0;
  int cols = 0;
  std::vector<std::uint16_t> depth_mm;  //!< 0: not measured
  std::vector<std::uint8_t> rgb;        //!< 3 samples a pixel
  //! The segmenter's mask of each object (entity index) with pixels in view; an object whose
  //! mask another took in (a merge) has none.
  std::map<int, perception::Mask> masks;
  std::vector<int> hit;  //!< per pixel: the entity seen, or kHitWall / kHitShell
};

//! The frame `camera` takes of `world` at the camera's resolution, with `faults`; `max_depth`:
//! farther reads 0. Supporting surfaces get no mask (their boxes come from the map or as boxes).
RgbdFrame render_rgbd(const World& world, const Camera& camera, const RgbdFaults& faults,
                      double max_depth, std::uint64_t seed);

}  // namespace lost3dsg::sim
