// Detections given by their pixels (docs/ingest-format.md, "Masks"): COCO's run-length encoding,
// PNG masks and pixel boxes through the parser and the perception module, and every bad input
// rejected naming its field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "ingest/frame_parser.h"
#include "ingest/instance_mask.h"

namespace lost3dsg {
namespace {

using ::testing::HasSubstr;

TEST(CocoCounts, DecodesTheCompressedStringsOfPycocotools) {
  std::string error;
  // One character a count; from the fourth on, the difference to the count two before; 'N' is
  // -2 (30 with the sign bit); "Xo0" is 1000 in three 5-bit groups.
  EXPECT_EQ(coco_counts("123", error), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(coco_counts("1232", error), (std::vector<std::int64_t>{1, 2, 3, 4}));
  EXPECT_EQ(coco_counts("531N", error), (std::vector<std::int64_t>{5, 3, 1, 1}));
  EXPECT_EQ(coco_counts("Xo0", error), (std::vector<std::int64_t>{1000}));
  EXPECT_EQ(coco_counts("", error), (std::vector<std::int64_t>{}));
}

TEST(CocoCounts, TheEncoderWritesWhatTheDecoderReads) {
  EXPECT_EQ(coco_string({5, 3, 1, 1}), "531N");
  EXPECT_EQ(coco_string({1000}), "Xo0");
  const std::vector<std::int64_t> counts{0, 17, 300000, 2, 1, 40000, 3, 3, 0};
  std::string error;
  EXPECT_EQ(coco_counts(coco_string(counts), error), counts);
  const perception::Mask mask = mask_from_pixel_box(5, 7, 1, 2, 4, 5);
  EXPECT_EQ(mask_from_counts(counts_of(mask), 5, 7, error)->pixels, mask.pixels);
  EXPECT_EQ(counts_of(mask).front(), 7) << "column 0 (5 pixels) and 2 rows of column 1 are off";
}

TEST(CocoCounts, RefusesMalformedStringsSayingWhy) {
  std::string error;
  EXPECT_EQ(coco_counts("1 2", error), std::nullopt);
  EXPECT_THAT(error, HasSubstr("not a character of COCO's encoding"));
  EXPECT_EQ(coco_counts("X", error), std::nullopt);  // 0x20 set: a group follows
  EXPECT_EQ(error, "ends inside a count");
  EXPECT_EQ(coco_counts("11N", error), std::nullopt);  // -2 from the third count: no base
  EXPECT_THAT(error, HasSubstr("outside 0..2^31-1"));
  EXPECT_EQ(coco_counts("ooooooo0", error), std::nullopt);
  EXPECT_THAT(error, HasSubstr("more than 7 characters"));
}

TEST(MaskFromCounts, RunsGoDownColumnsFromAnOffRun) {
  std::string error;
  // 3 rows x 4 columns; pixels 0, 3, 6 in column-major order: the top row's first three.
  const auto mask = mask_from_counts({0, 1, 2, 1, 2, 1, 5}, 3, 4, error);
  ASSERT_TRUE(mask.has_value()) << error;
  EXPECT_EQ(mask->pixels, (std::vector<std::uint8_t>{1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(mask_from_counts({0, 1}, 3, 4, error), std::nullopt);
  EXPECT_EQ(error, "counts sum to 1 pixels, not rows x cols = 12");
  EXPECT_EQ(mask_from_counts({13}, 3, 4, error), std::nullopt);
  EXPECT_EQ(mask_from_counts({6, -1, 7}, 3, 4, error), std::nullopt);
  EXPECT_EQ(error, "holds a negative count");
}

TEST(MaskFromPixelBox, CoversThePixelsWhoseCentresLieInsideClippedToTheImage) {
  const perception::Mask mask = mask_from_pixel_box(3, 4, -0.5, -0.5, 2.5, 0.5);
  EXPECT_EQ(mask.pixels, (std::vector<std::uint8_t>{1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(mask_from_pixel_box(3, 4, -9, -9, 99, 99).pixels, std::vector<std::uint8_t>(12, 1));
}

// A frame of the 4 x 3 test images: depth 1000 * (row + 1) + column mm, the camera at the origin
// looking along +z.
std::string frame_of(
    const std::string& detections,
    const std::string& images =
        R"("images": {"depth": {"path": "depth_4x3_16bit.png", "scale": 0.001}, "rgb": {"path": "rgb_4x3.png"}},)") {
  return R"({"type": "frame", "seq": 1, "stamp": 1.0, )" + images +
         R"( "camera": {"position": [0,0,0], "orientation": [0,0,0,1], "intrinsics": {"width": 4, "height": 3, "fx": 400, "fy": 400, "cx": 1.5, "cy": 1}},)"
         R"( "detections": [)" +
         detections + "]}";
}

ParseContext context() {
  ParseContext context{1, std::filesystem::path(LOST3DSG_TEST_DATA_DIR) / "png", {}, {}};
  context.perception.min_points = 1;  // a mask of three pixels
  return context;
}

std::variant<InputLine, InputError> parsed(const std::string& line) {
  return parse_line(line, context());
}

TEST(Masks, RunLengthsPngsAndPixelBoxesGiveTheBoxOfTheirDepthPixels) {
  const auto result = parsed(
      frame_of(R"({"label": "a", "mask": {"size": [3, 4], "counts": [0, 1, 2, 1, 2, 1, 5]}},)"
               R"({"label": "b", "mask": {"size": [3, 4], "counts": "0120003"}},)"
               R"({"label": "c", "bbox_px": [-0.5, -0.5, 2.5, 0.5]},)"
               R"({"label": "d", "mask": "mask_4x3.png", "color": "green"},)"
               R"({"label": "e", "mask": "mask_4x3.png", "min": [0, 0, 0], "max": [1, 1, 1]})"));
  ASSERT_TRUE(std::holds_alternative<InputLine>(result))
      << std::get<InputError>(result).to_string();
  const Frame frame = std::get<Frame>(std::get<InputLine>(result));
  ASSERT_EQ(frame.detections.size(), 5u);
  // The top row's first three pixels: depth 1.000 to 1.002 m, x from (0 - 1.5) / 400 m.
  const Box& box = frame.detections[0].box;
  EXPECT_NEAR(box.min.z(), 1.000, 1e-4);
  EXPECT_NEAR(box.max.z(), 1.002, 1e-4);
  EXPECT_NEAR(box.min.x(), -1.5 / 400 * 1.000, 1e-5);
  EXPECT_NEAR(box.max.x(), 0.5 / 400 * 1.002, 1e-5);
  EXPECT_NEAR(box.min.y(), -1.0 / 400 * 1.002, 1e-5);
  for (int i : {1, 2, 3}) EXPECT_EQ(frame.detections[i].box, box) << i;
  // Without a colour from the stream, the pixels' (230, 20, 20) named; with one, it stays.
  EXPECT_THAT(frame.detections[0].color.value_or(""), HasSubstr("red"));
  EXPECT_EQ(frame.detections[3].color, "green");
  // A box the stream gives is the box.
  EXPECT_EQ(frame.detections[4].box, (Box{{0, 0, 0}, {1, 1, 1}}));
}

// The observation stream ignores fields it does not define: a frame of boxes is read as it is,
// whatever an `images` field beside them holds.
TEST(Masks, AFrameOfBoxesDoesNotReadItsImages) {
  const std::string boxes = R"({"label": "a", "min": [0, 0, 0], "max": [1, 1, 1]})";
  for (const std::string& images :
       {std::string(R"("images": "somewhere",)"),
        std::string(R"("images": {"depth": {"path": "absent.png", "scale": 0.001}, "rgb": 3},)")}) {
    const auto result = parsed(frame_of(boxes, images));
    ASSERT_TRUE(std::holds_alternative<InputLine>(result))
        << std::get<InputError>(result).to_string();
    const Frame frame = std::get<Frame>(std::get<InputLine>(result));
    EXPECT_FALSE(frame.depth.has_value()) << images;
    EXPECT_EQ(frame.detections.at(0).box, (Box{{0, 0, 0}, {1, 1, 1}}));
  }
}

TEST(Masks, EveryBadMaskOrImageIsRejectedNamingItsField) {
  const std::string depth_only =
      R"("images": {"depth": {"path": "depth_4x3_16bit.png", "scale": 0.001}},)";
  const std::string by_mask = R"({"label": "a", "mask": "mask_4x3.png"})";
  struct Case {
    std::string line, field, message;
  };
  const std::vector<Case> cases{
      {frame_of(R"({"label": "a", "mask": "mask_4x3.png"})", ""), "detections[0].mask",
       "a mask needs the frame's depth image"},
      {frame_of(R"({"label": "a", "mask": "mask_2x2.png"})"), "detections[0].mask",
       "is 2 x 2 pixels, not the depth image's 4 x 3"},
      {frame_of(R"({"label": "a", "mask": "depth_4x3_16bit.png"})"), "detections[0].mask",
       "must be an 8-bit single-channel PNG"},
      {frame_of(R"({"label": "a", "mask": "absent.png"})"), "detections[0].mask", "cannot read"},
      {frame_of(R"({"label": "a", "mask": "../README.md"})"), "detections[0].mask",
       "must be a file inside the stream's folder"},
      {frame_of(R"({"label": "a", "mask": {"size": [2, 2], "counts": [4]}})"),
       "detections[0].mask.size", "must be the depth image's [height, width], [3, 4]"},
      {frame_of(R"({"label": "a", "mask": {"size": [3, 4], "counts": [0, 1]}})"),
       "detections[0].mask.counts", "counts sum to 1 pixels"},
      {frame_of(R"({"label": "a", "mask": {"size": [3, 4], "counts": "0 1"}})"),
       "detections[0].mask.counts", "not a character of COCO's encoding"},
      {frame_of(R"({"label": "a", "mask": {"size": [3, 4], "counts": 7}})"),
       "detections[0].mask.counts", "must be COCO's compressed string or an array"},
      {frame_of(R"({"label": "a", "mask": {"size": [3, 4], "counts": [12]}})"),
       "detections[0].mask", "gives no box: the mask has no pixel on"},
      // Pixel (1, 2) alone: the one pixel of the depth image that was not measured.
      {frame_of(R"({"label": "a", "mask": {"size": [3, 4], "counts": [7, 1, 4]}})"),
       "detections[0].mask", "gives no box: only 0 of the mask's 1 pixels have depth"},
      {frame_of(R"({"label": "a", "bbox_px": [2, 0, 1, 1]})"), "detections[0].bbox_px",
       "u_max > u_min"},
      {frame_of(R"({"label": "a", "bbox_px": [0, 0, 1]})"), "detections[0].bbox_px",
       "must be an array of 4 numbers"},
      {frame_of(R"({"label": "a"})"), "detections[0].min", "required field is missing"},
      // The images, read for a detection given by its pixels.
      {frame_of(by_mask, R"("images": {"rgb": {"path": "rgb_2x2.png"}},)"), "images.rgb.path",
       "is 2 x 2 pixels, not the camera's 4 x 3"},
      {frame_of(by_mask, R"("images": {"rgb": {"path": "depth_4x3_16bit.png"}},)"),
       "images.rgb.path", "must be an 8-bit RGB or RGBA PNG"},
      {frame_of(by_mask,
                R"("depth": {"path": "depth_4x3_16bit.png", "scale": 0.001}, )" + depth_only),
       "images.depth", "gives the depth image a second time"},
      {frame_of(by_mask, R"("images": {"depth": {"path": "rgb_4x3.png", "scale": 0.001}},)"),
       "images.depth.path", "must be a 16-bit single-channel PNG"},
  };
  for (const Case& c : cases) {
    const auto result = parsed(c.line);
    ASSERT_TRUE(std::holds_alternative<InputError>(result)) << c.line;
    const InputError& error = std::get<InputError>(result);
    EXPECT_EQ(error.field, c.field) << c.line;
    EXPECT_THAT(error.message, HasSubstr(c.message)) << c.line;
  }
}

}  // namespace
}  // namespace lost3dsg
