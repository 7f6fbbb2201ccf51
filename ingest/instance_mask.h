// ingest/instance_mask.h: a detection's instance mask in the forms a segmenter writes it
// (docs/ingest-format.md, "Masks"): COCO's run-length encoding, as a compressed string or as a
// counts array, and a pixel box, the poorest fallback. PNG masks are read by the parser.
// COCO's runs: counts of pixels alternately off and on, the first off (0 when the mask starts
// on), over the image in column-major order (down the first column, then the next), summing to
// rows x cols. The compressed string (pycocotools' rleToString) writes each count in 5-bit groups,
// least significant first, as characters 48 + group, 0x20 set on every group but the last and the
// last's 0x10 the sign; from the fourth count on, the string holds the difference to the count two
// before. Pure functions; they never throw for any input.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/perception/perception.h"

namespace lost3dsg {

//! The counts of COCO's compressed string; nullopt, with `error` set, when it is malformed (a
//! character outside '0'..'o', a string that ends inside a count, a count beyond 2^31 - 1 or
//! below 0).
std::optional<std::vector<std::int64_t>> coco_counts(std::string_view text, std::string& error);

//! The rows x cols mask that COCO's runs `counts` make; nullopt, with `error` set, when a count
//! is negative or they do not sum to rows x cols.
std::optional<perception::Mask> mask_from_counts(const std::vector<std::int64_t>& counts, int rows,
                                                 int cols, std::string& error);

//! COCO's runs of `mask` (the inverse of mask_from_counts).
std::vector<std::int64_t> counts_of(const perception::Mask& mask);

//! COCO's compressed string of `counts` (the inverse of coco_counts), as pycocotools writes it.
std::string coco_string(const std::vector<std::int64_t>& counts);

//! The rows x cols mask on inside the pixel box [u_min, u_max) x [v_min, v_max), clipped to the
//! image.
perception::Mask mask_from_pixel_box(int rows, int cols, double u_min, double v_min, double u_max,
                                     double v_max);

}  // namespace lost3dsg
