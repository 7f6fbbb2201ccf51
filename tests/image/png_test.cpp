// engine/image/png.h: PNGs read and written, and every defect a clear error naming the file.
#include "engine/image/png.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace lost3dsg::image {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kPngs = std::filesystem::path(LOST3DSG_TEST_DATA_DIR) / "png";

std::string error_of(const std::filesystem::path& file) {
  try {
    read_png(file);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(Png, ASixteenBitGreyImageReadsAsItsSamplesInHostOrder) {
  const PngImage image = read_png(kPngs / "depth_4x3_16bit.png");
  EXPECT_EQ(image.rows, 3);
  EXPECT_EQ(image.cols, 4);
  EXPECT_EQ(image.channels, 1);
  EXPECT_EQ(image.bits, 16);
  ASSERT_EQ(image.samples16.size(), 12u);
  EXPECT_TRUE(image.samples8.empty());
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const int expected = r == 1 && c == 2 ? 0 : 1000 * (r + 1) + c;
      EXPECT_EQ(image.samples16[r * 4 + c], expected) << "row " << r << " column " << c;
    }
  }
}

TEST(Png, AnRgbImageWrittenReadsBackPixelForPixel) {
  testing::TempDir dir;
  const std::vector<std::uint8_t> rgb = {255, 0, 0,   0, 255, 0, 7,   8,   9,
                                         0,   0, 255, 1, 2,   3, 255, 255, 255};
  for (PngCompression compression : {PngCompression::kSmall, PngCompression::kFast}) {
    write_png_rgb8(dir / "out.png", 2, 3, rgb.data(), compression);
    const PngImage image = read_png(dir / "out.png");
    EXPECT_EQ(image.rows, 2);
    EXPECT_EQ(image.cols, 3);
    EXPECT_EQ(image.channels, 3);
    EXPECT_EQ(image.bits, 8);
    EXPECT_EQ(image.samples8, rgb);
  }
}

TEST(Png, EveryDefectIsAnErrorNamingTheFile) {
  testing::TempDir dir;
  testing::write_file(dir / "text.png", "not an image at all");
  EXPECT_THAT(error_of(dir / "missing.png"), HasSubstr("missing.png: cannot open"));
  EXPECT_THAT(error_of(dir / "text.png"), HasSubstr("text.png: not a PNG file"));
  EXPECT_THAT(error_of(kPngs / "truncated.png"), HasSubstr("truncated.png: not a readable PNG"));
  EXPECT_THAT(error_of(kPngs / "huge_header.png"),
              HasSubstr("huge_header.png: not a readable PNG"));
  EXPECT_THAT(error_of(kPngs / "too_many_pixels.png"),
              HasSubstr("too_many_pixels.png: 9000 x 9000 pixels, more than"));
  const std::uint8_t pixel[3] = {1, 2, 3};
  EXPECT_THROW(write_png_rgb8(dir / "no-folder" / "x.png", 1, 1, pixel), std::runtime_error);
  EXPECT_THROW(write_png_rgb8(dir / "empty.png", 0, 1, pixel), std::runtime_error);
}

}  // namespace
}  // namespace lost3dsg::image
