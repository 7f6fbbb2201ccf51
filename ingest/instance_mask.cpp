#include "ingest/instance_mask.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lost3dsg {

std::optional<std::vector<std::int64_t>> coco_counts(std::string_view text, std::string& error) {
  constexpr int kMaxGroups = 7;  // 35 bits: any count of an image within our limits fits
  constexpr std::int64_t kMaxCount = std::numeric_limits<std::int32_t>::max();
  std::vector<std::int64_t> counts;
  std::size_t at = 0;
  while (at < text.size()) {
    std::int64_t value = 0;
    int groups = 0;
    bool more = true;
    while (more) {
      if (at == text.size()) {
        error = "ends inside a count";
        return std::nullopt;
      }
      const int c = static_cast<unsigned char>(text[at]) - 48;
      if (c < 0 || c > 63) {
        error = "holds '" + std::string(1, text[at]) + "' at " + std::to_string(at) +
                ", not a character of COCO's encoding ('0' to 'o')";
        return std::nullopt;
      }
      if (groups == kMaxGroups) {
        error = "holds a count of more than " + std::to_string(kMaxGroups) + " characters";
        return std::nullopt;
      }
      value |= static_cast<std::int64_t>(c & 0x1f) << (5 * groups);
      more = (c & 0x20) != 0;
      ++at;
      ++groups;
      if (!more && (c & 0x10) != 0) value -= std::int64_t{1} << (5 * groups);  // the sign
    }
    if (counts.size() > 2) value += counts[counts.size() - 2];
    if (value < 0 || value > kMaxCount) {
      error = "makes count " + std::to_string(counts.size()) + " " + std::to_string(value) +
              ", outside 0..2^31-1";
      return std::nullopt;
    }
    counts.push_back(value);
  }
  return counts;
}

std::optional<perception::Mask> mask_from_counts(const std::vector<std::int64_t>& counts, int rows,
                                                 int cols, std::string& error) {
  const std::int64_t total = std::int64_t{rows} * cols;
  std::int64_t sum = 0;
  for (const std::int64_t count : counts) {
    if (count < 0) {
      error = "holds a negative count";
      return std::nullopt;
    }
    sum += count;
    if (sum > total) break;
  }
  if (sum != total) {
    error = "counts sum to " + std::to_string(sum) + (sum > total ? " or more" : "") +
            " pixels, not rows x cols = " + std::to_string(total);
    return std::nullopt;
  }
  perception::Mask mask{rows, cols, std::vector<std::uint8_t>(static_cast<std::size_t>(total), 0)};
  std::int64_t index = 0;  // column-major
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (i % 2 == 1) {
      for (std::int64_t k = index; k < index + counts[i]; ++k) {
        mask.pixels[static_cast<std::size_t>((k % rows) * cols + k / rows)] = 1;
      }
    }
    index += counts[i];
  }
  return mask;
}

std::vector<std::int64_t> counts_of(const perception::Mask& mask) {
  std::vector<std::int64_t> counts;
  bool on = false;
  std::int64_t run = 0;
  for (int c = 0; c < mask.cols; ++c) {
    for (int r = 0; r < mask.rows; ++r) {
      const bool pixel = mask.pixels[static_cast<std::size_t>(r) * mask.cols + c] != 0;
      if (pixel != on) {
        counts.push_back(run);
        run = 0;
        on = pixel;
      }
      ++run;
    }
  }
  counts.push_back(run);
  return counts;
}

std::string coco_string(const std::vector<std::int64_t>& counts) {
  std::string text;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    std::int64_t value = i > 2 ? counts[i] - counts[i - 2] : counts[i];
    bool more = true;
    while (more) {
      int group = static_cast<int>(value & 0x1f);
      value >>= 5;  // arithmetic: a negative value ends in -1
      more = (group & 0x10) != 0 ? value != -1 : value != 0;
      if (more) group |= 0x20;
      text.push_back(static_cast<char>(group + 48));
    }
  }
  return text;
}

perception::Mask mask_from_pixel_box(int rows, int cols, double u_min, double v_min, double u_max,
                                     double v_max) {
  perception::Mask mask{rows, cols,
                        std::vector<std::uint8_t>(static_cast<std::size_t>(rows) * cols, 0)};
  const auto clip = [](double x, int limit) {
    return static_cast<int>(std::clamp(std::ceil(x), 0.0, static_cast<double>(limit)));
  };
  const int u0 = clip(u_min, cols), u1 = clip(u_max, cols);
  const int v0 = clip(v_min, rows), v1 = clip(v_max, rows);
  for (int v = v0; v < v1; ++v) {
    std::fill_n(mask.pixels.begin() + static_cast<std::ptrdiff_t>(v) * cols + u0,
                std::max(0, u1 - u0), std::uint8_t{1});
  }
  return mask;
}

}  // namespace lost3dsg
