#include "eval/rgbd.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/similarity/colour.h"
#include "eval/catalogue.h"
#include "eval/random.h"
#include "eval/sim_visibility.h"

namespace lost3dsg::sim {

namespace {

enum RgbdStream : std::uint64_t { kPixelStream = 101, kMaskStream };

Eigen::Vector3d colour_of(const std::string& name) {
  const ColourParse parsed = parse_colour(name);
  if (!parsed.found()) return {0.5, 0.5, 0.5};
  const Rgb& rgb = parsed.colours.front().rgb;
  return {rgb.r, rgb.g, rgb.b};
}

// Dark (its colour `rgb`), metal or glass: a depth camera's light comes back weakly or not at
// all.
bool absorbs(const Entity& entity, const Eigen::Vector3d& rgb) {
  if (entity.look.material >= 0) {  // a kind may have no material
    const std::string& material = catalogue().materials[entity.look.material].front();
    for (const char* shiny : {"metal", "steel", "glass", "chrome", "aluminium"}) {
      if (material.find(shiny) != std::string::npos) return true;
    }
  }
  return rgb.dot(Eigen::Vector3d(0.2126, 0.7152, 0.0722)) < 0.12;
}

perception::Mask mask_of(const RgbdFrame& frame, int entity) {
  perception::Mask mask{frame.rows, frame.cols, std::vector<std::uint8_t>(frame.hit.size(), 0)};
  for (std::size_t i = 0; i < frame.hit.size(); ++i) mask.pixels[i] = frame.hit[i] == entity;
  return mask;
}

// `mask` grown by `pixels` in every direction (a square's dilation: the maximum over a window
// of 2 x pixels + 1, along the rows, then along the columns). By hand, not OpenCV's dilate:
// the simulator is part of lost3dsg, which loads no OpenCV (docs/architecture.md).
perception::Mask dilated(const perception::Mask& mask, int pixels) {
  const auto grow = [&](const std::vector<std::uint8_t>& in, bool along_rows) {
    std::vector<std::uint8_t> out(in.size(), 0);
    const int lines = along_rows ? mask.rows : mask.cols,
              length = along_rows ? mask.cols : mask.rows;
    for (int line = 0; line < lines; ++line) {
      const auto at = [&](int i) {
        return static_cast<std::size_t>(along_rows ? line * mask.cols + i : i * mask.cols + line);
      };
      int last_on = -1 - pixels;  // the nearest pixel on at or before i
      for (int i = 0; i < length; ++i) {
        if (in[at(i)]) last_on = i;
        if (i - last_on <= pixels) out[at(i)] = 1;
      }
      last_on = length + pixels;  // ... at or after i
      for (int i = length - 1; i >= 0; --i) {
        if (in[at(i)]) last_on = i;
        if (last_on - i <= pixels) out[at(i)] = 1;
      }
    }
    return out;
  };
  return {mask.rows, mask.cols, grow(grow(mask.pixels, true), false)};
}

// The segmenter's mask of an object whose exact pixels are `exact`: spilled over by a few
// pixels, or missing a side.
perception::Mask faulty_mask(const perception::Mask& exact, const RgbdFaults& faults,
                             Random& random) {
  if (random.chance(faults.partial_rate)) {
    // The pixels' box, inclusive (an object in view has pixels).
    const std::array<int, 4> box = *perception::pixel_box_of(exact);
    int u0 = box[0], v0 = box[1], u1 = box[2] - 1, v1 = box[3] - 1;
    const double cut = random.uniform(0.2, 0.5);  // of the box, from one side
    const int width = static_cast<int>(cut * (u1 - u0 + 1)),
              height = static_cast<int>(cut * (v1 - v0 + 1));
    switch (random.index(4)) {
      case 0:
        u0 += width;
        break;
      case 1:
        u1 -= width;
        break;
      case 2:
        v0 += height;
        break;
      default:
        v1 -= height;
        break;
    }
    perception::Mask mask = exact;
    for (int v = 0; v < exact.rows; ++v) {
      for (int u = 0; u < exact.cols; ++u) {
        if (u < u0 || u > u1 || v < v0 || v > v1)
          mask.pixels[static_cast<std::size_t>(v) * exact.cols + u] = 0;
      }
    }
    return mask;
  }
  const auto spread = static_cast<std::size_t>(std::max(0, faults.bleed_max - faults.bleed_min));
  const int bleed = faults.bleed_min + static_cast<int>(random.index(spread + 1));
  return bleed == 0 ? exact : dilated(exact, bleed);
}

// The segmenter: each object in view (in frame.hit) gets its mask with its faults; a merge
// takes in the pixels of an object the spilled mask touches, which then has no mask.
void segment(const World& world, const RgbdFaults& faults, std::uint64_t seed, RgbdFrame& frame) {
  std::vector<bool> seen(world.entities.size(), false);
  for (const int hit : frame.hit) {
    if (hit >= 0) seen[static_cast<std::size_t>(hit)] = true;
  }
  std::vector<int> in_view;
  for (std::size_t i = 0; i < world.entities.size(); ++i) {
    if (seen[i] && !world.entities[i].support) in_view.push_back(static_cast<int>(i));
  }
  std::vector<int> merged_away;
  for (const int entity : in_view) {
    if (std::find(merged_away.begin(), merged_away.end(), entity) != merged_away.end()) continue;
    Random mask_random(derive_seed(seed, kMaskStream, static_cast<std::uint64_t>(entity)));
    const perception::Mask exact = mask_of(frame, entity);
    perception::Mask mask = faulty_mask(exact, faults, mask_random);
    if (mask_random.chance(faults.merge_rate)) {
      const perception::Mask reach = dilated(exact, 3);
      for (const int other : in_view) {
        if (other == entity || frame.masks.count(other)) continue;
        const perception::Mask theirs = mask_of(frame, other);
        bool touching = false;
        for (std::size_t i = 0; i < theirs.pixels.size() && !touching; ++i) {
          touching = theirs.pixels[i] && reach.pixels[i];
        }
        if (!touching) continue;
        for (std::size_t i = 0; i < theirs.pixels.size(); ++i) mask.pixels[i] |= theirs.pixels[i];
        merged_away.push_back(other);
        break;
      }
    }
    frame.masks[entity] = std::move(mask);
  }
}

}  // namespace

RgbdFrame render_rgbd(const World& world, const Camera& camera, const RgbdFaults& faults,
                      double max_depth, std::uint64_t seed) {
  const Intrinsics& k = camera.intrinsics;
  const RenderedView view = render_view(world, camera, k.width, k.height, max_depth, 0.0);
  RgbdFrame frame{k.height, k.width, {}, {}, {}, view.hit};
  const std::size_t pixels = view.hit.size();
  frame.depth_mm.resize(pixels);
  frame.rgb.resize(3 * pixels);
  std::vector<bool> absorbing(world.entities.size());
  std::vector<Eigen::Vector3d> colours(world.entities.size());
  for (std::size_t i = 0; i < world.entities.size(); ++i) {
    colours[i] = colour_of(catalogue().colours[world.entities[i].look.colour].front());
    absorbing[i] = absorbs(world.entities[i], colours[i]);
  }
  Random random(derive_seed(seed, kPixelStream));
  static constexpr double kShade[3] = {0.85, 0.7, 1.0};  // faces along x, y, z
  for (std::size_t i = 0; i < pixels; ++i) {
    const int hit = view.hit[i];
    const int r = static_cast<int>(i) / k.width, c = static_cast<int>(i) % k.width;
    Eigen::Vector3d colour = hit >= 0          ? colours[static_cast<std::size_t>(hit)]
                             : hit == kHitWall ? Eigen::Vector3d(0.9, 0.89, 0.86)
                                               : Eigen::Vector3d(0.8, 0.78, 0.74);
    // Shading by the face's axis, and a pixel's brightness noise of about 1 %.
    colour = (colour * kShade[view.face[i]] * random.uniform(0.98, 1.02)).cwiseMin(1.0);
    for (int channel = 0; channel < 3; ++channel) {
      frame.rgb[3 * i + channel] = static_cast<std::uint8_t>(std::lround(colour[channel] * 255));
    }
    const double depth = view.depth.data[i];
    bool silhouette = false;
    for (const auto& [dr, dc] : {std::pair{0, 1}, {1, 0}, {0, -1}, {-1, 0}}) {
      const int rr = r + dr, cc = c + dc;
      if (rr < 0 || rr >= k.height || cc < 0 || cc >= k.width) continue;
      const std::size_t j = static_cast<std::size_t>(rr) * k.width + cc;
      silhouette =
          silhouette || (view.hit[j] != hit && std::abs(view.depth.data[j] - depth) > 0.05);
    }
    // Roughly normal noise (Irwin-Hall of four uniforms, unit variance): a quarter of the draws
    // of Random::normal for 300,000 pixels a frame.
    const double unit =
        (random.uniform() + random.uniform() + random.uniform() + random.uniform() - 2) *
        std::sqrt(3.0);
    const double noisy = depth + unit * faults.depth_noise * depth * depth;
    const bool dropped = (silhouette && random.chance(faults.edge_dropout)) ||
                         (hit >= 0 && absorbing[static_cast<std::size_t>(hit)] &&
                          random.chance(faults.dark_dropout));
    frame.depth_mm[i] = dropped || depth <= 0
                            ? 0
                            : static_cast<std::uint16_t>(std::clamp(noisy * 1000, 1.0, 65535.0));
  }
  segment(world, faults, seed, frame);
  return frame;
}

}  // namespace lost3dsg::sim
