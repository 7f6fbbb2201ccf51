// engine/image/png.h: PNG files read and written with libpng, for the images a frame refers to
// (depth, and next colour and masks) and the charts of the evaluation.
// libpng and not OpenCV's imgcodecs: Debian's imgcodecs pulls in GDAL and ~140 shared libraries
// whose loading cost every command 0.1 s of CPU at start, for two calls.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace lost3dsg::image {

//! A decoded PNG: rows x cols pixels of `channels` samples (1 grey, 2 grey + alpha, 3 RGB,
//! 4 RGBA) of `bits` (8 or 16) each, row-major, the top row first, the samples of a pixel
//! together. Palette images come as RGB; 1, 2 and 4-bit grey as 8-bit.
struct PngImage {
  int rows = 0;
  int cols = 0;
  int channels = 0;
  int bits = 0;
  std::vector<std::uint8_t> samples8;    //!< bits == 8
  std::vector<std::uint16_t> samples16;  //!< bits == 16, host byte order
};

//! The largest image read_png decodes: a limit on memory, checked before decoding.
inline constexpr std::int64_t kMaxPngPixels = 8192LL * 8192;

//! Reads `file`, a regular file (a FIFO or device is refused, never waited on). Throws
//! std::runtime_error naming the file: missing or unreadable, not a regular file, not a PNG,
//! damaged, or more than `max_pixels` pixels by its header (checked before decoding).
PngImage read_png(const std::filesystem::path& file, std::int64_t max_pixels = kMaxPngPixels);

//! How hard write_png_rgb8 compresses. kSmall: zlib's default level and libpng's choice of filter
//! per row. kFast: zlib's level 1 and the Sub filter on every row, for pictures made while someone
//! waits: on the map of a 2,000-object scene (1649 x 1368 pixels, bench/draw_bench.cpp) about
//! half the time, 12 % more bytes.
enum class PngCompression { kSmall, kFast };

//! Writes rows x cols 8-bit RGB pixels (row-major, the top row first) as a PNG. Throws
//! std::runtime_error naming the file when it cannot be written.
void write_png_rgb8(const std::filesystem::path& file, int rows, int cols, const std::uint8_t* rgb,
                    PngCompression compression = PngCompression::kSmall);

//! Writes rows x cols 16-bit grey pixels (row-major, the top row first, host byte order) as a
//! PNG: a depth image. Throws std::runtime_error naming the file when it cannot be written.
void write_png_grey16(const std::filesystem::path& file, int rows, int cols,
                      const std::uint16_t* samples,
                      PngCompression compression = PngCompression::kSmall);

}  // namespace lost3dsg::image
