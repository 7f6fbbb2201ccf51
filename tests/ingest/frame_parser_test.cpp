#include "ingest/frame_parser.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

using ::testing::HasSubstr;

InputError rejected(const std::string& line, std::int64_t line_no = 7) {
  auto result = parse_line(line, {line_no, {}, {}, {}});
  if (!std::holds_alternative<InputError>(result)) {
    ADD_FAILURE() << "accepted: " << line;
    return {};
  }
  return std::get<InputError>(result);
}

Frame accepted_frame(const std::string& line) {
  auto result = parse_line(line, {1, {}, {}, {}});
  if (auto* error = std::get_if<InputError>(&result)) {
    ADD_FAILURE() << error->to_string();
    return {};
  }
  return std::get<Frame>(std::get<InputLine>(result));
}

const std::string kDetection =
    R"({"label": "hammer", "min": [1, 1, 0.75], "max": [1.3, 1.1, 0.8]})";

std::string frame_with(const std::string& fields) {
  return R"({"type": "frame", "seq": 3, "stamp": 100.5)" + fields + "}";
}

TEST(FrameParser, ParsesAFullFrame) {
  Frame frame = accepted_frame(R"({"type": "frame", "seq": 42, "stamp": 1765650000.25,
    "source": "tiago-1", "mode": "tracking",
    "camera": {"position": [1, 2, 1.1], "orientation": [0, 0, 0, 1],
               "intrinsics": {"width": 320, "height": 240, "fx": 250, "fy": 251, "cx": 160, "cy": 120},
               "range": [0.2, 3.5]},
    "depth": {"cols": 2, "rows": 1, "data": [2.5, null]},
    "detections": [{"label": " hammer ", "color": "red and brown", "material": "unknown",
                    "description": "", "min": [1.52, 1.1, 0.75], "max": [1.83, 1.21, 0.8],
                    "confidence": 0.91, "layer": "object", "truth": "hammer-1",
                    "future_field": {"x": 1}}],
    "also_unknown": true})");
  EXPECT_EQ(frame.seq, 42);
  EXPECT_DOUBLE_EQ(frame.stamp, 1765650000.25);
  EXPECT_EQ(frame.source, "tiago-1");
  EXPECT_EQ(frame.mode, Mode::kTracking);
  ASSERT_TRUE(frame.camera.has_value());
  EXPECT_TRUE(frame.camera->world_T_camera.translation().isApprox(Eigen::Vector3d(1, 2, 1.1)));
  EXPECT_EQ(frame.camera->intrinsics.width, 320);
  EXPECT_DOUBLE_EQ(frame.camera->intrinsics.fy, 251);
  EXPECT_DOUBLE_EQ(frame.camera->near, 0.2);
  EXPECT_DOUBLE_EQ(frame.camera->far, 3.5);
  ASSERT_TRUE(frame.depth.has_value());
  EXPECT_EQ(frame.depth->data, (std::vector<float>{2.5f, 0.0f}));
  ASSERT_EQ(frame.detections.size(), 1u);
  const Detection& d = frame.detections[0];
  EXPECT_EQ(d.label, "hammer");
  EXPECT_EQ(d.color, "red and brown");
  EXPECT_EQ(d.material, std::nullopt) << "\"unknown\" is missing, never a value";
  EXPECT_EQ(d.description, std::nullopt) << "\"\" is missing, never a value";
  EXPECT_DOUBLE_EQ(d.box.max.y(), 1.21);
  EXPECT_EQ(d.confidence, 0.91);
  EXPECT_EQ(d.layer, Layer::kObject);
  EXPECT_EQ(d.truth, "hammer-1");
}

// A depth image: a 16-bit grey PNG relative to the stream's folder, its pixels the cells.
TEST(FrameParser, ADepthImageIsReadRelativeToTheStreamsFolderAndScaled) {
  const ParseContext context{1, std::filesystem::path(LOST3DSG_TEST_DATA_DIR) / "png", {}, {}};
  const auto line = [](const std::string& png) {
    return frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1]},)"
                      R"( "depth": {"path": ")" +
                      png + R"(", "scale": 0.001})");
  };
  auto result = parse_line(line("depth_4x3_16bit.png"), context);
  ASSERT_TRUE(std::holds_alternative<InputLine>(result))
      << std::get<InputError>(result).to_string();
  const Frame frame = std::get<Frame>(std::get<InputLine>(result));
  ASSERT_TRUE(frame.depth.has_value());
  EXPECT_EQ(frame.depth->rows, 3);
  EXPECT_EQ(frame.depth->cols, 4);
  EXPECT_FLOAT_EQ(frame.depth->data[0], 1.0f);  // 1000 x 0.001 m
  EXPECT_FLOAT_EQ(frame.depth->data[11], 3.003f);
  EXPECT_EQ(frame.depth->data[6], 0.0f) << "a pixel of 0 is not measured";

  for (const auto& [png, message] : std::vector<std::pair<std::string, std::string>>{
           {"rgb_2x2.png", "must be a 16-bit single-channel PNG"},
           {"truncated.png", "not a readable PNG"},
           {"too_many_pixels.png", "more than"},
           {"absent.png", "cannot open"},
           {"../README.md", "must be a file inside the stream's folder"},
           {"../absent.png", "must be a file inside the stream's folder"},
           {(context.base_dir / "depth_4x3_16bit.png").string(),
            "must be a file inside the stream's folder"},
           {".", "must be a file inside the stream's folder"}}) {
    auto refused = parse_line(line(png), context);
    ASSERT_TRUE(std::holds_alternative<InputError>(refused)) << png;
    const InputError& error = std::get<InputError>(refused);
    EXPECT_EQ(error.field, "depth.path") << png;
    EXPECT_THAT(error.message, HasSubstr(message)) << png;
  }
}

// A stream cannot make the parser wait on a FIFO, follow a link out of its folder, or decode an
// image finer than its camera.
TEST(FrameParser, ADepthPathIsARegularFileInsideTheFolderNoFinerThanTheCamera) {
  testing::TempDir dir;
  const std::filesystem::path pngs = std::filesystem::path(LOST3DSG_TEST_DATA_DIR) / "png";
  ASSERT_EQ(::mkfifo((dir / "fifo.png").c_str(), 0600), 0);
  std::filesystem::create_symlink(pngs / "depth_4x3_16bit.png", dir / "link.png");
  std::filesystem::copy_file(pngs / "depth_4x3_16bit.png", dir / "depth.png");
  const ParseContext context{1, dir.path(), {}, {}};
  const auto error_of = [&](const std::string& png, const std::string& intrinsics) {
    auto result = parse_line(
        frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1])" + intrinsics +
                   R"(}, "depth": {"path": ")" + png + R"(", "scale": 0.001})"),
        context);
    return std::holds_alternative<InputError>(result) ? std::get<InputError>(result).message
                                                      : std::string("(accepted)");
  };
  EXPECT_THAT(error_of("fifo.png", ""), HasSubstr("not a regular file"));
  EXPECT_THAT(error_of("link.png", ""), HasSubstr("must be a file inside the stream's folder"));
  EXPECT_EQ(error_of("depth.png", ""), "(accepted)");
  const std::string tiny_camera =
      R"(, "intrinsics": {"width": 2, "height": 2, "fx": 2, "fy": 2, "cx": 1, "cy": 1})";
  EXPECT_THAT(error_of("depth.png", tiny_camera),
              HasSubstr("4 x 3 pixels, more than the 4 allowed"));
}

TEST(FrameParser, DefaultsWhenOptionalFieldsAreAbsent) {
  Frame frame =
      accepted_frame(frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1]})"));
  EXPECT_EQ(frame.source, "default");
  EXPECT_EQ(frame.mode, std::nullopt);
  EXPECT_TRUE(frame.detections.empty());
  EXPECT_DOUBLE_EQ(frame.camera->near, 0.3);
  EXPECT_DOUBLE_EQ(frame.camera->far, 4.0);
  EXPECT_EQ(frame.camera->intrinsics.width, 640);
}

TEST(FrameParser, ParsesMapAndModeLines) {
  auto map =
      parse_line(R"({"type": "map", "rooms": [{"name": "kitchen", "min": [0,0,0], "max": [5,4,3]}],
    "surfaces": [{"name": "kitchen table", "label": "table", "min": [1,1,0], "max": [2.2,1.8,0.75]}]})",
                 {1, {}, {}, {}});
  const auto& update = std::get<MapUpdate>(std::get<InputLine>(map));
  ASSERT_EQ(update.rooms.size(), 1u);
  EXPECT_EQ(update.rooms[0].name, "kitchen");
  ASSERT_EQ(update.surfaces.size(), 1u);
  EXPECT_EQ(update.surfaces[0].label, "table");
  auto mode = parse_line(R"({"type": "mode", "mode": "tracking"})", {2, {}, {}, {}});
  EXPECT_EQ(std::get<ModeChange>(std::get<InputLine>(mode)).mode, Mode::kTracking);
}

struct RejectionCase {
  std::string name;
  std::string line;
  std::string field;    // expected field path
  std::string message;  // expected part of the message
};

class FrameParserRejects : public ::testing::TestWithParam<RejectionCase> {};

TEST_P(FrameParserRejects, NamesLineFieldAndValue) {
  const RejectionCase& c = GetParam();
  InputError error = rejected(c.line, 12);
  EXPECT_EQ(error.line_no, 12);
  EXPECT_EQ(error.field, c.field);
  EXPECT_THAT(error.message, HasSubstr(c.message));
  EXPECT_THAT(error.to_string(), HasSubstr("line 12: "));
  if (!c.field.empty()) {
    EXPECT_THAT(error.to_string(), HasSubstr(c.field + ": "));
  }
}

// One rule per line: a table to read down, not to wrap.
// clang-format off
INSTANTIATE_TEST_SUITE_P(
    EveryRule, FrameParserRejects,
    ::testing::Values(
        RejectionCase{"NotJson", "{\"type\": \"frame\",", "", "not valid JSON"},
        RejectionCase{"NotUtf8", "{\"type\": \"frame\", \"source\": \"\xff\xfe\"}", "", "not valid JSON"},
        RejectionCase{"NotAnObject", "[1, 2]", "", "must be an object"},
        RejectionCase{"NoType", R"({"seq": 1})", "type", "required field is missing"},
        RejectionCase{"TypeNotString", R"({"type": 5})", "type", "must be a string"},
        RejectionCase{"UnknownType", R"({"type": "odometry"})", "type", "unknown type"},
        RejectionCase{"NoSeq", R"({"type": "frame", "stamp": 1})", "seq", "required"},
        RejectionCase{"SeqNotInteger", R"({"type": "frame", "seq": 1.5, "stamp": 1})", "seq", "integer"},
        RejectionCase{"SeqString", R"({"type": "frame", "seq": "1", "stamp": 1})", "seq", "integer"},
        RejectionCase{"SeqBeyondInt64IsNotWrapped", R"({"type": "frame", "seq": 18446744073709551615, "stamp": 1})", "seq", "below 2^63"},
        RejectionCase{"SeqThatWouldSilenceItsSource", R"({"type": "frame", "seq": 9223372036854775807, "stamp": 1})", "seq", "+-2^53"},
        RejectionCase{"StampBeyondYear9999", R"({"type": "frame", "seq": 1, "stamp": 1e308})", "stamp", "end of year 9999"},
        RejectionCase{"StampNegative", R"({"type": "frame", "seq": 1, "stamp": -5})", "stamp", "from 0"},
        RejectionCase{"IntrinsicsWidthBeyondInt", frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1], "intrinsics": {"width": 4294967296, "height": 480, "fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5}})"), "camera.intrinsics.width", "1..65536"},
        RejectionCase{"NoStamp", R"({"type": "frame", "seq": 1})", "stamp", "required"},
        // JSON has no NaN or infinity; a number too large for a double is refused while parsing.
        RejectionCase{"StampOverflows", R"({"type": "frame", "seq": 1, "stamp": 1e999})", "", "1e999"},
        RejectionCase{"SourceNotString", frame_with(R"(, "source": 3)"), "source", "string"},
        RejectionCase{"BadMode", frame_with(R"(, "mode": "mapping")"), "mode", "exploration"},
        RejectionCase{"CameraNotObject", frame_with(R"(, "camera": [1])"), "camera", "object"},
        RejectionCase{"CameraNoPosition", frame_with(R"(, "camera": {"orientation": [0,0,0,1]})"), "camera.position", "required"},
        RejectionCase{"PositionTooShort", frame_with(R"(, "camera": {"position": [0,0], "orientation": [0,0,0,1]})"), "camera.position", "3 numbers"},
        RejectionCase{"BadQuaternion", frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,2]})"), "camera.orientation", "far from 1"},
        RejectionCase{"ZeroQuaternion", frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,0]})"), "camera.orientation", "far from 1"},
        RejectionCase{"NegativeFocal", frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1], "intrinsics": {"width": 640, "height": 480, "fx": -1, "fy": 1, "cx": 1, "cy": 1}})"), "camera.intrinsics.fx", "positive"},
        RejectionCase{"BadRange", frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1], "range": [2, 1]})"), "camera.range", "near < far"},
        RejectionCase{"DepthWithoutCamera", frame_with(R"(, "depth": {"cols": 1, "rows": 1, "data": [1]})"), "depth", "camera"},
        RejectionCase{"DepthWrongSize", frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1]}, "depth": {"cols": 2, "rows": 2, "data": [1]})"), "depth.data", "rows x cols"},
        RejectionCase{"DepthNegative", frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1]}, "depth": {"cols": 1, "rows": 1, "data": [-1]})"), "depth.data[0]", ">= 0"},
        RejectionCase{"DepthNotANumber", frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,1]}, "depth": {"cols": 3, "rows": 1, "data": [1, null, "2"]})"), "depth.data[2]", "a number"},
        RejectionCase{"DetectionsNotArray", frame_with(R"(, "detections": {})"), "detections", "array"},
        RejectionCase{"DetectionNotObject", frame_with(R"(, "detections": [3])"), "detections[0]", "object"},
        RejectionCase{"NoLabel", frame_with(R"(, "detections": [{"min": [0,0,0], "max": [1,1,1]}])"), "detections[0].label", "required"},
        RejectionCase{"EmptyLabel", frame_with(R"(, "detections": [{"label": "  ", "min": [0,0,0], "max": [1,1,1]}])"), "detections[0].label", "non-empty"},
        RejectionCase{"ColorNotString", frame_with(R"(, "detections": [{"label": "a", "color": 1, "min": [0,0,0], "max": [1,1,1]}])"), "detections[0].color", "string"},
        RejectionCase{"NoMin", frame_with(R"(, "detections": [{"label": "a", "max": [1,1,1]}])"), "detections[0].min", "required"},
        RejectionCase{"MaxBelowMin", frame_with(R"(, "detections": [)" + kDetection + R"(, {"label": "a", "min": [0,0,1], "max": [1,1,0]}])"), "detections[1].max", "below min on axis z"},
        RejectionCase{"BoxOverflows", frame_with(R"(, "detections": [{"label": "a", "min": [0,-1e400,0], "max": [1,1,1]}])"), "", "-1e400"},
        // Finite, but no map is that large, and box arithmetic would overflow.
        RejectionCase{"BoxFarAway", frame_with(R"(, "detections": [{"label": "a", "min": [-1e308,0,0], "max": [1,1,1]}])"), "detections[0].min", "within 1e6 m"},
        RejectionCase{"CameraFarAway", frame_with(R"(, "camera": {"position": [0,2e6,0], "orientation": [0,0,0,1]})"), "camera.position", "within 1e6 m"},
        RejectionCase{"RoomFarAway", R"({"type": "map", "rooms": [{"name": "k", "min": [0,0,0], "max": [1,1,1e7]}]})", "rooms[0].max", "within 1e6 m"},
        RejectionCase{"ConfidenceRange", frame_with(R"(, "detections": [{"label": "a", "min": [0,0,0], "max": [1,1,1], "confidence": 1.5}])"), "detections[0].confidence", "[0, 1]"},
        RejectionCase{"BadLayer", frame_with(R"(, "detections": [{"label": "a", "min": [0,0,0], "max": [1,1,1], "layer": "room"}])"), "detections[0].layer", "support"},
        RejectionCase{"RoomWithoutName", R"({"type": "map", "rooms": [{"min": [0,0,0], "max": [1,1,1]}]})", "rooms[0].name", "required"},
        RejectionCase{"RoomNamedTwice", R"({"type": "map", "rooms": [{"name": "hall", "min": [0,0,0], "max": [1,1,1]}, {"name": "hall", "min": [2,0,0], "max": [3,1,1]}]})", "rooms[1].name", "same room as entry 0"},
        RejectionCase{"SurfaceNamedTwice", R"({"type": "map", "surfaces": [{"name": "desk", "min": [0,0,0], "max": [1,1,1]}, {"name": "shelf", "min": [0,0,0], "max": [1,1,1]}, {"name": "desk", "min": [2,0,0], "max": [3,1,1]}]})", "surfaces[2].name", "same surface as entry 0"},
        RejectionCase{"RoomBadBox", R"({"type": "map", "rooms": [{"name": "k", "min": [0,0,0], "max": [1,-1,1]}]})", "rooms[0].max", "below min"},
        RejectionCase{"ModeLineBad", R"({"type": "mode", "mode": 1})", "mode", "string"}),
    [](const auto& info) { return info.param.name; });
// clang-format on

// The bounds of config "input" (InputLimits): what a frame may hold before anything is computed.
TEST(FrameParser, LinesBeyondTheInputLimitsAreRefusedNamingTheField) {
  std::string detections;
  for (int i = 0; i < 1001; ++i) detections += (i ? ", " : "") + kDetection;
  InputError error = rejected(frame_with(R"(, "detections": [)" + detections + "]"));
  EXPECT_EQ(error.field, "detections");
  EXPECT_THAT(error.message, HasSubstr("1001 detections, more than max_detections (1000)"));
  error = rejected(frame_with(R"(, "detections": [{"label": "mug", "description": ")" +
                              std::string(4097, 'x') + R"(", "min": [0,0,0], "max": [1,1,1]}])"));
  EXPECT_EQ(error.field, "detections[0].description");
  EXPECT_THAT(error.message, HasSubstr("4097 bytes, more than max_text_bytes (4096)"));
  EXPECT_LE(error.value.size(), 90u) << "the value shown is a prefix";
  EXPECT_EQ(rejected(R"({"type": "map", "rooms": [{"name": ")" + std::string(5000, 'k') +
                     R"(", "min": [0,0,0], "max": [1,1,1]}]})")
                .field,
            "rooms[0].name");
  EXPECT_EQ(rejected(R"({"type": "mode", "mode": "tracking", "source": ")" +
                     std::string(5000, 's') + R"("})")
                .field,
            "source");
  // A 10 km shelf, an 11 m mug: the surface bound applies where the layer is not given.
  error = rejected(frame_with(
      R"(, "detections": [{"label": "shelf", "min": [0,0,0], "max": [0.7,0.8,10000]}])"));
  EXPECT_EQ(error.field, "detections[0].max");
  EXPECT_THAT(error.message, HasSubstr("larger than a surface may be (max_surface_size 50.0 m)"));
  error = rejected(frame_with(
      R"(, "detections": [{"label": "mug", "layer": "object", "min": [0,0,0], "max": [11,1,1]}])"));
  EXPECT_THAT(error.message, HasSubstr("larger than an object may be (max_object_size 10.0 m)"));
  EXPECT_EQ(accepted_frame(frame_with(R"(, "detections": [{"label": "counter", "min": [0,0,0], )"
                                      R"("max": [12,0.6,0.9]}])"))
                .detections.size(),
            1u)
      << "a 12 m counter without a layer is a plausible surface";
  // The bounds come from the config: smaller ones refuse what the defaults accept.
  InputLimits tight;
  tight.max_detections = 1;
  tight.max_text_bytes = 3;
  auto result =
      parse_line(frame_with(R"(, "detections": [)" + kDetection + ", " + kDetection + "]"),
                 {1, {}, tight, {}});
  ASSERT_TRUE(std::holds_alternative<InputError>(result));
  EXPECT_EQ(std::get<InputError>(result).field, "detections");
  result = parse_line(frame_with(R"(, "detections": [)" + kDetection + "]"), {1, {}, tight, {}});
  ASSERT_TRUE(std::holds_alternative<InputError>(result));
  EXPECT_EQ(std::get<InputError>(result).field, "detections[0].label") << "'hammer' is 6 bytes";
}

TEST(FrameParser, ValueIsShownAndShortened) {
  InputError error =
      rejected(R"({"type": "frame", "stamp": 1, "seq": ")" + std::string(500, 'x') + R"("})");
  EXPECT_FALSE(error.value.empty());
  EXPECT_LE(error.value.size(), 80u);
  InputError quaternion =
      rejected(frame_with(R"(, "camera": {"position": [0,0,0], "orientation": [0,0,0,2]})"));
  EXPECT_EQ(quaternion.value, "[0,0,0,2]");
}

TEST(FrameParser, RejectsDeepNestingAndHugeArraysBeforeParsing) {
  EXPECT_EQ(rejected(std::string(100000, '[') + std::string(100000, ']')).message,
            "not parsed: nested deeper than 64 levels");
  std::string many = R"({"type": "frame", "seq": 1, "stamp": 1, "detections": [)";
  for (int i = 0; i < (1 << 22); ++i) many += "1,";
  EXPECT_EQ(rejected(many + "1]}").message, "not parsed: more than 4194304 values");
  // Brackets and commas inside strings are text.
  const Frame frame = accepted_frame(
      frame_with(R"(, "detections": [{"label": "a", "description": ")" + std::string(100, '[') +
                 std::string(100, ',') + R"(\"", "min": [0,0,0], "max": [1,1,1]}])"));
  EXPECT_EQ(frame.detections.at(0).description->size(), 201u);
}

TEST(FrameParser, NeverThrowsOnGarbage) {
  const std::string inputs[] = {"",
                                " ",
                                "null",
                                "1",
                                "\"x\"",
                                "{}",
                                "{\"type\": null}",
                                std::string("\0\0\0", 3),
                                "{\"type\":\"frame\",\"seq\":99999999999999999999999,\"stamp\":1}",
                                "{\"type\":\"frame\",\"seq\":1,\"stamp\":1,\"detections\":[null]}"};
  for (const std::string& input : inputs) {
    EXPECT_NO_THROW(parse_line(input, {1, {}, {}, {}})) << input;
    EXPECT_TRUE(std::holds_alternative<InputError>(parse_line(input, {1, {}, {}, {}}))) << input;
  }
}

}  // namespace
}  // namespace lost3dsg
