#include "ingest/frame_parser.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "engine/image/png.h"
#include "engine/similarity/colour.h"
#include "ingest/instance_mask.h"
#include "ingest/perception_module.h"

namespace lost3dsg {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxValueChars = 80;
constexpr double kQuaternionTolerance = 1e-2;  // |q| outside 1 +- this is "far from 1"
// No map is 2,000 km across: a coordinate beyond this is an error, and near the double range it
// would overflow box arithmetic (sizes, volumes, running means) into infinities.
constexpr double kMaxCoordinate = 1e6;  // metres
// Seqs every JSON reader holds exactly (a double's integers); beyond them a source could also
// silence itself for good with one frame of seq 2^63 - 1.
constexpr std::int64_t kMaxSeq = std::int64_t{1} << 53;
// Times we print as ISO 8601 (four-digit years).
constexpr double kEndOfYear9999 = 253402300800.0;
// No camera has a side of more pixels; beyond int, sizes would wrap.
constexpr std::int64_t kMaxImageSide = 65536;

std::string shorten(const json& value) {
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > kMaxValueChars) text = text.substr(0, kMaxValueChars - 3) + "...";
  return text;
}

// Thrown inside the parser only; parse_line() turns it into its result.
struct Rejection {
  std::string field, value, message;
};

[[noreturn]] void reject(const std::string& field, const json& value, const std::string& message) {
  throw Rejection{field, shorten(value), message};
}

// A JSON object being read, with the path of its fields for messages.
class Reader {
 public:
  Reader(const json& object, std::string path) : object_(object), path_(std::move(path)) {}

  std::string field(const std::string& name) const {
    return path_.empty() ? name : path_ + "." + name;
  }
  const json* find(const std::string& name) const {
    auto it = object_.find(name);
    return it == object_.end() || it->is_null() ? nullptr : &*it;
  }
  const json& require(const std::string& name) const {
    const json* value = find(name);
    if (value == nullptr) reject(field(name), nullptr, "required field is missing");
    return *value;
  }

  double number(const std::string& name, const json& value) const {
    if (!value.is_number()) reject(field(name), value, "must be a number");
    double x = value.get<double>();
    if (!std::isfinite(x)) reject(field(name), value, "must be finite");
    return x;
  }
  double number(const std::string& name) const { return number(name, require(name)); }

  //! A 64-bit signed integer: a JSON integer beyond that range is refused, never wrapped.
  std::int64_t integer(const std::string& name) const {
    const json& value = require(name);
    if (!value.is_number_integer()) reject(field(name), value, "must be an integer");
    if (value.is_number_unsigned() &&
        value.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      reject(field(name), value, "must be an integer below 2^63");
    }
    return value.get<std::int64_t>();
  }

  std::string string(const std::string& name) const {
    const json& value = require(name);
    if (!value.is_string()) reject(field(name), value, "must be a string");
    return value.get<std::string>();
  }
  std::optional<std::string> optional_string(const std::string& name) const {
    const json* value = find(name);
    if (value == nullptr) return std::nullopt;
    if (!value->is_string()) reject(field(name), *value, "must be a string");
    return value->get<std::string>();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const std::string& name) const {
    const json& value = require(name);
    if (!value.is_array() || value.size() != N) {
      reject(field(name), value, "must be an array of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> result;
    for (int i = 0; i < N; ++i) {
      result[i] = number(name + "[" + std::to_string(i) + "]", value[i]);
    }
    return result;
  }

  //! A world position: within kMaxCoordinate of the origin on every axis.
  Eigen::Vector3d point(const std::string& name) const {
    Eigen::Vector3d p = vector<3>(name);
    if (p.cwiseAbs().maxCoeff() > kMaxCoordinate) {
      reject(field(name), object_[name],
             "coordinates must be within 1e6 m of the origin on every axis");
    }
    return p;
  }

  Box box() const {
    Box box{point("min"), point("max")};
    for (int axis = 0; axis < 3; ++axis) {
      if (box.max[axis] < box.min[axis]) {
        reject(field("max"), object_["max"],
               "max is below min on axis " + std::string(1, "xyz"[axis]));
      }
    }
    return box;
  }

 private:
  const json& object_;
  std::string path_;
};

const json& require_object(const json& value, const std::string& field) {
  if (!value.is_object()) reject(field, value, "must be an object");
  return value;
}

const json& require_array(const Reader& reader, const std::string& name) {
  const json& value = reader.require(name);
  if (!value.is_array()) reject(reader.field(name), value, "must be an array");
  return value;
}

std::string trimmed(const std::string& text) {
  auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(" \t\r\n") - begin + 1);
}

// Text fields within the configured bound (InputLimits::max_text_bytes): a description of 50 MB
// would otherwise be embedded, stored and printed whole.
void check_text_bound(const Reader& reader, const std::string& name, const std::string& text,
                      const InputLimits& limits) {
  if (static_cast<std::int64_t>(text.size()) <= limits.max_text_bytes) return;
  reject(reader.field(name), text.substr(0, 80),
         "is " + std::to_string(text.size()) + " bytes, more than max_text_bytes (" +
             std::to_string(limits.max_text_bytes) + ")");
}
std::string required_text(const Reader& reader, const std::string& name,
                          const InputLimits& limits) {
  std::string text = reader.string(name);
  check_text_bound(reader, name, text, limits);
  return text;
}
std::optional<std::string> optional_text(const Reader& reader, const std::string& name,
                                         const InputLimits& limits) {
  std::optional<std::string> text = reader.optional_string(name);
  if (text) check_text_bound(reader, name, *text, limits);
  return text;
}

// "unknown", "" (after trimming) or absent mean missing: never a value to match on.
std::optional<std::string> attribute(const Reader& reader, const std::string& name,
                                     const InputLimits& limits) {
  const std::optional<std::string> text = optional_text(reader, name, limits);
  return text ? known_attribute(*text) : std::nullopt;
}

Mode parse_mode(const Reader& reader, const std::string& name) {
  std::string text = reader.string(name);
  if (text == "exploration") return Mode::kExploration;
  if (text == "tracking") return Mode::kTracking;
  reject(reader.field(name), text, "must be \"exploration\" or \"tracking\"");
}

Camera parse_camera(const json& value) {
  Reader camera(require_object(value, "camera"), "camera");
  Camera result;
  Eigen::Vector3d position = camera.point("position");
  Eigen::Vector4d q = camera.vector<4>("orientation");  // [qx, qy, qz, qw]
  if (std::abs(q.norm() - 1.0) > kQuaternionTolerance) {
    reject(camera.field("orientation"), value["orientation"],
           "quaternion norm " + std::to_string(q.norm()) + " is far from 1");
  }
  Eigen::Quaterniond orientation(q[3], q[0], q[1], q[2]);
  result.world_T_camera = Eigen::Translation3d(position) * orientation.normalized();
  if (const json* intrinsics = camera.find("intrinsics")) {
    Reader pinhole(require_object(*intrinsics, "camera.intrinsics"), "camera.intrinsics");
    std::int64_t width = pinhole.integer("width"), height = pinhole.integer("height");
    if (width <= 0 || width > kMaxImageSide) {
      reject(pinhole.field("width"), width, "must be in 1..65536 pixels");
    }
    if (height <= 0 || height > kMaxImageSide) {
      reject(pinhole.field("height"), height, "must be in 1..65536 pixels");
    }
    result.intrinsics.width = static_cast<int>(width);
    result.intrinsics.height = static_cast<int>(height);
    for (auto [name, target] :
         {std::pair{"fx", &result.intrinsics.fx}, std::pair{"fy", &result.intrinsics.fy}}) {
      *target = pinhole.number(name);
      if (*target <= 0) reject(pinhole.field(name), *target, "must be positive");
    }
    result.intrinsics.cx = pinhole.number("cx");
    result.intrinsics.cy = pinhole.number("cy");
  }
  if (camera.find("range")) {
    Eigen::Vector2d range = camera.vector<2>("range");
    if (range[0] < 0 || range[1] <= range[0]) {
      reject(camera.field("range"), value["range"], "must be [near, far] with 0 <= near < far");
    }
    result.near = range[0];
    result.far = range[1];
  }
  return result;
}

// The file an image path names: relative, and inside the stream's folder once symbolic links are
// resolved. Anything else is refused with one message whether or not it exists, so that a
// stream cannot read or probe files elsewhere. `field` names the path in messages.
std::filesystem::path image_inside(const std::string& field, const json& path,
                                   const std::filesystem::path& base_dir) {
  namespace fs = std::filesystem;
  if (!path.is_string()) reject(field, path, "must be a string");
  const fs::path relative(path.get<std::string>());
  std::error_code error;
  const fs::path folder = fs::weakly_canonical(base_dir.empty() ? "." : base_dir, error);
  fs::path resolved = error ? fs::path() : fs::weakly_canonical(folder / relative, error);
  const auto [in_folder, in_resolved] =
      std::mismatch(folder.begin(), folder.end(), resolved.begin(), resolved.end());
  if (relative.empty() || relative.is_absolute() || error || in_folder != folder.end() ||
      in_resolved == resolved.end()) {
    reject(field, path, "must be a file inside the stream's folder");
  }
  return resolved;
}

// The PNG at `path` (the value of `field`), read whole: no larger than `max_pixels` pixels.
image::PngImage read_image(const std::string& field, const json& path, const ParseContext& context,
                           std::int64_t max_pixels) {
  const std::filesystem::path file = image_inside(field, path, context.base_dir);
  try {
    return image::read_png(file, max_pixels);
  } catch (const std::runtime_error& error) {
    reject(field, path, std::string("cannot read ") + error.what());
  }
}

DepthGrid parse_depth_image(const Reader& depth, const json& value, const ParseContext& context,
                            std::int64_t max_pixels) {
  double scale = depth.number("scale");
  if (scale <= 0) reject(depth.field("scale"), scale, "must be positive");
  const image::PngImage image =
      read_image(depth.field("path"), depth.require("path"), context, max_pixels);
  if (image.bits != 16 || image.channels != 1) {
    reject(depth.field("path"), value["path"], "must be a 16-bit single-channel PNG");
  }
  DepthGrid grid{image.rows, image.cols, {}};
  grid.data.reserve(image.samples16.size());
  for (const std::uint16_t sample : image.samples16) {
    grid.data.push_back(static_cast<float>(sample * scale));
  }
  return grid;
}

// `max_pixels`: the camera's; a depth image is never finer than its camera.
DepthGrid parse_depth(const json& value, const ParseContext& context, std::int64_t max_pixels) {
  Reader depth(require_object(value, "depth"), "depth");
  if (depth.find("path")) return parse_depth_image(depth, value, context, max_pixels);
  std::int64_t rows = depth.integer("rows"), cols = depth.integer("cols");
  if (rows <= 0 || rows > 4096) reject(depth.field("rows"), rows, "must be in 1..4096");
  if (cols <= 0 || cols > 4096) reject(depth.field("cols"), cols, "must be in 1..4096");
  const json& data = require_array(depth, "data");
  if (static_cast<std::int64_t>(data.size()) != rows * cols) {
    reject(depth.field("data"), data,
           "must hold rows x cols = " + std::to_string(rows * cols) + " values, has " +
               std::to_string(data.size()));
  }
  DepthGrid grid{static_cast<int>(rows), static_cast<int>(cols), {}};
  grid.data.reserve(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    const json& value = data[i];
    if (value.is_null()) {
      grid.data.push_back(0.0f);
      continue;
    }
    const double d = value.is_number() ? value.get<double>() : -1;
    if (!(d >= 0 && std::isfinite(d))) {  // the element's name is made only for its message
      const std::string name = "data[" + std::to_string(i) + "]";
      if (depth.number(name, value) < 0) reject(depth.field(name), value, "must be >= 0");
    }
    grid.data.push_back(static_cast<float>(d));
  }
  return grid;
}

// Refuses an image (at `field`, its path `path`) that is not cols x rows pixels, naming `whose`
// size it must have ("the camera's").
void require_size(const std::string& field, const json& path, const image::PngImage& image,
                  int cols, int rows, const char* whose) {
  if (image.cols == cols && image.rows == rows) return;
  reject(field, path,
         "is " + std::to_string(image.cols) + " x " + std::to_string(image.rows) + " pixels, not " +
             whose + " " + std::to_string(cols) + " x " + std::to_string(rows));
}

// The colour image of `images.rgb`: an 8-bit RGB PNG (RGBA: the alpha is not read) at the
// camera's resolution.
perception::RgbImage parse_rgb_image(const json& value, const Camera& camera,
                                     const ParseContext& context) {
  Reader rgb(require_object(value, "images.rgb"), "images.rgb");
  const Intrinsics& k = camera.intrinsics;
  image::PngImage image =
      read_image(rgb.field("path"), rgb.require("path"), context, std::int64_t{k.width} * k.height);
  if (image.bits != 8 || (image.channels != 3 && image.channels != 4)) {
    reject(rgb.field("path"), value["path"], "must be an 8-bit RGB or RGBA PNG");
  }
  require_size(rgb.field("path"), value["path"], image, k.width, k.height, "the camera's");
  perception::RgbImage result{image.rows, image.cols, {}};
  if (image.channels == 3) {
    result.samples = std::move(image.samples8);
    return result;
  }
  const std::size_t pixels = static_cast<std::size_t>(image.rows) * image.cols;
  result.samples.resize(3 * pixels);
  for (std::size_t i = 0; i < pixels; ++i) {
    for (std::size_t channel = 0; channel < 3; ++channel) {
      result.samples[3 * i + channel] = image.samples8[4 * i + channel];
    }
  }
  return result;
}

// What a frame's masks are read against.
struct FramePixels {
  const Camera* camera = nullptr;
  const DepthGrid* depth = nullptr;  //!< null unless the frame has one at the camera's resolution
  const perception::RgbImage* rgb = nullptr;
};

// Whether a detection is given by its pixels: a mask or a pixel box, and no box of its own.
bool given_by_pixels(const Reader& detection) {
  return !detection.find("min") && !detection.find("max") &&
         (detection.find("mask") || detection.find("bbox_px"));
}

// A detection's mask, `value` at `field`: its `mask` (a PNG path, or COCO's run-length
// encoding), else its `bbox_px`.
perception::Mask parse_mask(const Reader& detection, const std::string& field, const json& value,
                            const FramePixels& pixels, const ParseContext& context) {
  const json* mask = detection.find("mask");
  if (pixels.depth == nullptr) {
    reject(field, value,
           "a mask needs the frame's depth image (images.depth) at the camera's resolution");
  }
  const int rows = pixels.depth->rows, cols = pixels.depth->cols;
  if (mask == nullptr) {
    const Eigen::Vector4d box = detection.vector<4>("bbox_px");
    if (!(box[2] > box[0] && box[3] > box[1])) {
      reject(field, value,
             "must be [u_min, v_min, u_max, v_max] with u_max > u_min, v_max > v_min");
    }
    return mask_from_pixel_box(rows, cols, box[0], box[1], box[2], box[3]);
  }
  if (mask->is_string()) {
    image::PngImage image = read_image(field, *mask, context, std::int64_t{rows} * cols);
    if (image.bits != 8 || image.channels != 1) {
      reject(field, *mask, "must be an 8-bit single-channel PNG");
    }
    require_size(field, *mask, image, cols, rows, "the depth image's");
    return {rows, cols, std::move(image.samples8)};
  }
  Reader rle(require_object(*mask, field), field);
  const Eigen::Vector2d rle_size = rle.vector<2>("size");
  if (rle_size[0] != rows || rle_size[1] != cols) {
    reject(rle.field("size"), (*mask)["size"],
           "must be the depth image's [height, width], [" + std::to_string(rows) + ", " +
               std::to_string(cols) + "]");
  }
  const json& counts = rle.require("counts");
  std::string error;
  std::optional<std::vector<std::int64_t>> runs;
  if (counts.is_string()) {
    runs = coco_counts(counts.get_ref<const std::string&>(), error);
  } else if (counts.is_array()) {
    runs.emplace();
    for (const json& count : counts) {
      if (!count.is_number_integer()) reject(rle.field("counts"), count, "must hold integers");
      runs->push_back(count.get<std::int64_t>());
    }
  } else {
    reject(rle.field("counts"), counts, "must be COCO's compressed string or an array of counts");
  }
  std::optional<perception::Mask> result;
  if (runs) result = mask_from_counts(*runs, rows, cols, error);
  if (!result) reject(rle.field("counts"), counts, error);
  return std::move(*result);
}

// The box of a detection given by its pixels (docs/perception.md), and its colour measured when
// the stream gave none.
Box perceived_box(const Reader& reader, Detection& detection, const FramePixels& pixels,
                  const ParseContext& context) {
  const char* name = reader.find("mask") ? "mask" : "bbox_px";
  const std::string field = reader.field(name);
  const json& value = reader.require(name);
  const perception::Mask mask = parse_mask(reader, field, value, pixels, context);
  std::variant<perception::Object, perception::Failure> result;
  try {
    result = perception_module().perceive_object(*pixels.camera, *pixels.depth, pixels.rgb, mask,
                                                 context.perception, nullptr);
  } catch (const std::runtime_error& error) {
    reject(field, value, error.what());
  }
  if (const auto* failure = std::get_if<perception::Failure>(&result)) {
    reject(field, value, "gives no box: " + failure->message);
  }
  const auto& object = std::get<perception::Object>(result);
  if (!detection.color && object.rgb) {
    detection.color = nearest_colour_name({object.rgb->x(), object.rgb->y(), object.rgb->z()});
  }
  return object.box;
}

// A box no larger than its layer may be (InputLimits): a 10 km shelf is a perception fault, and
// every gate that grows with the largest box would grow with it.
void check_size(const Reader& reader, const Detection& detection, const InputLimits& limits) {
  const bool object = detection.layer == Layer::kObject;
  const double bound = object ? limits.max_object_size : limits.max_surface_size;
  const Eigen::Vector3d size = detection.box.size();
  if (size.maxCoeff() <= bound) return;
  const auto metres = [](double value) { return json(value).dump(); };
  reject(reader.field("max"), reader.require("max"),
         "makes a box of " + metres(size.x()) + " x " + metres(size.y()) + " x " +
             metres(size.z()) + " m, larger than " + (object ? "an object" : "a surface") +
             " may be (" + (object ? "max_object_size " : "max_surface_size ") + metres(bound) +
             " m)");
}

Detection parse_detection(const json& value, const std::string& path, const FramePixels& pixels,
                          const ParseContext& context) {
  const InputLimits& limits = context.limits;
  Reader reader(require_object(value, path), path);
  Detection detection;
  detection.label = trimmed(required_text(reader, "label", limits));
  if (detection.label.empty()) reject(reader.field("label"), value["label"], "must be non-empty");
  detection.color = attribute(reader, "color", limits);
  detection.material = attribute(reader, "material", limits);
  detection.description = attribute(reader, "description", limits);
  // A box the stream gives is the box; else its pixels make one.
  detection.box =
      given_by_pixels(reader) ? perceived_box(reader, detection, pixels, context) : reader.box();
  if (reader.find("confidence")) {
    double confidence = reader.number("confidence");
    if (confidence < 0 || confidence > 1) {
      reject(reader.field("confidence"), confidence, "must be in [0, 1]");
    }
    detection.confidence = confidence;
  }
  if (std::optional<std::string> layer = reader.optional_string("layer")) {
    if (*layer == "object") {
      detection.layer = Layer::kObject;
    } else if (*layer == "support") {
      detection.layer = Layer::kSupport;
    } else {
      reject(reader.field("layer"), *layer, "must be \"object\" or \"support\"");
    }
  }
  detection.truth = optional_text(reader, "truth", limits);
  check_size(reader, detection, limits);
  return detection;
}

Frame parse_frame(const Reader& line, const json& object, const ParseContext& context) {
  Frame frame;
  frame.seq = line.integer("seq");
  if (frame.seq < -kMaxSeq || frame.seq > kMaxSeq) {
    reject("seq", object["seq"], "must be within +-2^53 (9007199254740992)");
  }
  frame.stamp = line.number("stamp");
  if (frame.stamp < 0 || frame.stamp >= kEndOfYear9999) {
    reject("stamp", object["stamp"], "must be Unix seconds from 0 to the end of year 9999");
  }
  const InputLimits& limits = context.limits;
  if (std::optional<std::string> source = optional_text(line, "source", limits)) {
    frame.source = *source;
  }
  if (line.find("mode")) frame.mode = parse_mode(line, "mode");
  if (const json* camera = line.find("camera")) frame.camera = parse_camera(*camera);
  if (const json* depth = line.find("depth")) {
    const Intrinsics& k = frame.camera ? frame.camera->intrinsics : Intrinsics{};
    frame.depth = parse_depth(*depth, context, std::int64_t{k.width} * k.height);
  }
  // `images` is read only for detections given by their pixels: to a stream of boxes it is a
  // field the observation stream does not define, ignored as every unknown field is.
  const json* detections = line.find("detections");
  const bool pixels_needed =
      detections != nullptr && detections->is_array() &&
      std::any_of(detections->begin(), detections->end(), [](const json& detection) {
        return detection.is_object() && given_by_pixels(Reader(detection, ""));
      });
  std::optional<perception::RgbImage> rgb;
  if (const json* images = pixels_needed ? line.find("images") : nullptr) {
    Reader reader(require_object(*images, "images"), "images");
    if (const json* depth = reader.find("depth")) {
      if (frame.depth) {
        reject("images.depth", *depth, "gives the depth image a second time (beside \"depth\")");
      }
      if (!frame.camera) reject("images.depth", *depth, "a depth image needs the frame's camera");
      const Intrinsics& k = frame.camera->intrinsics;
      frame.depth =
          parse_depth_image(Reader(require_object(*depth, "images.depth"), "images.depth"), *depth,
                            context, std::int64_t{k.width} * k.height);
    }
    if (const json* colour = reader.find("rgb")) {
      if (!frame.camera) reject("images.rgb", *colour, "a colour image needs the frame's camera");
      rgb = parse_rgb_image(*colour, *frame.camera, context);
    }
  }
  if (frame.depth && !frame.camera) {
    reject("depth", object["depth"], "a depth image needs the frame's camera");
  }
  FramePixels pixels;
  if (frame.camera) {
    pixels.camera = &*frame.camera;
    const Intrinsics& k = frame.camera->intrinsics;
    if (frame.depth && frame.depth->rows == k.height && frame.depth->cols == k.width) {
      pixels.depth = &*frame.depth;
    }
    if (rgb) pixels.rgb = &*rgb;
  }
  if (line.find("detections")) {
    const json& detections = require_array(line, "detections");
    if (static_cast<std::int64_t>(detections.size()) > limits.max_detections) {
      reject("detections", "[" + std::to_string(detections.size()) + " detections]",
             "holds " + std::to_string(detections.size()) +
                 " detections, more than max_detections (" + std::to_string(limits.max_detections) +
                 ")");
    }
    frame.detections.reserve(detections.size());
    for (std::size_t i = 0; i < detections.size(); ++i) {
      frame.detections.push_back(
          parse_detection(detections[i], "detections[" + std::to_string(i) + "]", pixels, context));
    }
  }
  return frame;
}

// A map line names each room and each surface once: a later line replaces them by name
// (docs/ingest-format.md), so two of one name in a line have no meaning.
template <typename Named>
void reject_repeated_name(const std::vector<Named>& earlier, const std::string& field,
                          const std::string& name, const char* what) {
  for (std::size_t i = 0; i < earlier.size(); ++i) {
    if (earlier[i].name == name) {
      reject(field, name,
             std::string("names the same ") + what + " as entry " + std::to_string(i) +
                 " of this line (each name once per map line)");
    }
  }
}

MapUpdate parse_map(const Reader& line, const InputLimits& limits) {
  MapUpdate map;
  if (line.find("rooms")) {
    const json& rooms = require_array(line, "rooms");
    for (std::size_t i = 0; i < rooms.size(); ++i) {
      std::string path = "rooms[" + std::to_string(i) + "]";
      Reader room(require_object(rooms[i], path), path);
      std::string name = required_text(room, "name", limits);
      if (name.empty()) reject(room.field("name"), name, "must be non-empty");
      reject_repeated_name(map.rooms, room.field("name"), name, "room");
      map.rooms.push_back({name, room.box()});
    }
  }
  if (line.find("surfaces")) {
    const json& surfaces = require_array(line, "surfaces");
    for (std::size_t i = 0; i < surfaces.size(); ++i) {
      std::string path = "surfaces[" + std::to_string(i) + "]";
      Reader surface(require_object(surfaces[i], path), path);
      std::string name = required_text(surface, "name", limits);
      if (name.empty()) reject(surface.field("name"), name, "must be non-empty");
      reject_repeated_name(map.surfaces, surface.field("name"), name, "surface");
      map.surfaces.push_back(
          {name, optional_text(surface, "label", limits).value_or(name), surface.box()});
    }
  }
  return map;
}

// Nesting deeper than this, or more values than this, is rejected before the line is parsed:
// the parsed value's size (16 bytes a value, doubled while an array grows) and the depth of the
// walks over it (a message's value is printed recursively) stay bounded, whatever the line.
constexpr int kMaxNesting = 64;
constexpr std::size_t kMaxValues = std::size_t{1} << 22;  // a 2048 x 2048 depth grid

std::optional<std::string> oversized_structure(std::string_view text) {
  int depth = 0;
  std::size_t separators = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting)
        return "nested deeper than " + std::to_string(kMaxNesting) + " levels";
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && ++separators >= kMaxValues) {
      return "more than " + std::to_string(kMaxValues) + " values";
    }
  }
  return std::nullopt;
}

}  // namespace

std::string InputError::to_string() const {
  std::string text = "line " + std::to_string(line_no) + ": ";
  if (!field.empty()) text += field + ": ";
  text += message;
  if (!value.empty()) text += " (value: " + value + ")";
  return text;
}

std::optional<std::string> known_attribute(const std::string& text) {
  std::string value = trimmed(text);
  std::string lower = value;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower.empty() || lower == "unknown") return std::nullopt;
  return value;
}

std::variant<InputLine, InputError> parse_line(std::string_view text, const ParseContext& context) {
  if (const std::optional<std::string> oversized = oversized_structure(text)) {
    return InputError{context.line_no, "", "", "not parsed: " + *oversized};
  }
  json object;
  try {
    object = json::parse(text);
  } catch (const json::exception& error) {  // syntax, invalid UTF-8, number overflow
    std::string what = error.what();
    // nlohmann's message starts with "[json.exception.parse_error.101] parse error at ...".
    auto start = what.find("] ");
    return InputError{
        context.line_no, "", "",
        "not valid JSON: " + (start == std::string::npos ? what : what.substr(start + 2))};
  }
  try {
    Reader line(require_object(object, ""), "");
    std::string type = line.string("type");
    if (type == "frame") return InputLine{parse_frame(line, object, context)};
    if (type == "map") return InputLine{parse_map(line, context.limits)};
    if (type == "mode") {
      return InputLine{
          ModeChange{parse_mode(line, "mode"), optional_text(line, "source", context.limits)}};
    }
    reject("type", type, "unknown type (expected \"map\", \"frame\" or \"mode\")");
  } catch (const Rejection& rejection) {
    return InputError{context.line_no, rejection.field, rejection.value, rejection.message};
  } catch (const json::exception& error) {  // e.g. integer out of range
    return InputError{context.line_no, "", "", error.what()};
  }
}

}  // namespace lost3dsg
