// engine/draw/map.cpp: the top-down map (scene_drawing.h, draw_map, write_map), drawn with
// OpenCV's core and imgproc: the one file of engine/draw that uses OpenCV. Shapes are drawn without
// anti-aliasing, so that a mark's pixels have exactly its colour; text is anti-aliased.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "engine/base/text.h"
#include "engine/draw/canvas.h"
#include "engine/draw/drawn_scene.h"
#include "engine/draw/scene_drawing.h"
#include "engine/image/png.h"

namespace lost3dsg {

namespace {

using draw::DrawnScene;
using Rgb8 = std::array<std::uint8_t, 3>;

constexpr double kMaxDrawingPixels = 1600;  // the longer side of the scene's drawing
constexpr double kMaxPixelsPerMetre = 120;
constexpr double kMinExtent = 1.0;  // metres: the least width and height drawn
constexpr int kMargin = 24;
constexpr int kTitleHeight = 44;
constexpr int kMinCols = 560;
constexpr int kEmptyRows = 160;
constexpr int kMinObjectPixels = 3;
constexpr int kLegendRow = 22;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kLabelScale = 0.35, kRoomScale = 0.5, kTitleScale = 0.45;
constexpr std::size_t kLabelChars = 12;     // longer labels are cut and end in '.'
constexpr std::size_t kRoomNameChars = 24;  // rooms have the room for longer names

cv::Scalar scalar(const Rgb8& c) { return {double(c[0]), double(c[1]), double(c[2])}; }

// ---- where things go

//! The world's floor-plane bounds of what the map draws.
struct Extent {
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  void add(double x, double y) {
    min_x = std::min(min_x, x), max_x = std::max(max_x, x);
    min_y = std::min(min_y, y), max_y = std::max(max_y, y);
  }
  void add(const Box& box) {
    add(box.min.x(), box.min.y());
    add(box.max.x(), box.max.y());
  }
};

//! The 8 corners of a camera's frustum between near and far, world frame: its view seen from above
//! is their convex hull on the floor plane.
std::vector<Eigen::Vector3d> frustum_corners(const Camera& camera) {
  std::vector<Eigen::Vector3d> corners;
  const Eigen::Vector3d origin = camera.world_T_camera.translation();
  const Intrinsics& k = camera.intrinsics;
  for (double depth : {camera.near, camera.far})
    for (double u : {0.0, static_cast<double>(k.width)})
      for (double v : {0.0, static_cast<double>(k.height)})
        corners.push_back(origin + depth * ray_through(camera, u, v));
  return corners;
}

Extent extent_of(const DrawnScene& scene, const DrawOptions& options) {
  Extent extent;
  for (const auto& [id, entry] : scene.now.nodes) extent.add(entry.node.box);
  if (scene.then)
    for (const auto& [id, entry] : scene.then->nodes) extent.add(entry.node.box);
  for (const CameraAt& at : scene.cameras) {
    if (options.camera_path) {
      const Eigen::Vector3d p = at.camera.world_T_camera.translation();
      extent.add(p.x(), p.y());
    }
    if (options.view_cones)
      for (const Eigen::Vector3d& p : frustum_corners(at.camera)) extent.add(p.x(), p.y());
  }
  return extent;
}

//! The scale that fits `extent`, and the drawing's size in pixels.
MapProjection fit(Extent extent, int& width, int& height) {
  for (auto [low, high] :
       {std::pair(&extent.min_x, &extent.max_x), std::pair(&extent.min_y, &extent.max_y)}) {
    const double grow = std::max(0.0, kMinExtent - (*high - *low)) / 2;
    *low -= grow, *high += grow;
  }
  const double w = extent.max_x - extent.min_x, h = extent.max_y - extent.min_y;
  MapProjection projection;
  projection.min_x = extent.min_x;
  projection.max_y = extent.max_y;
  projection.pixels_per_metre =
      std::min({kMaxDrawingPixels / w, kMaxDrawingPixels / h, kMaxPixelsPerMetre});
  width = static_cast<int>(std::ceil(w * projection.pixels_per_metre)) + 1;
  height = static_cast<int>(std::ceil(h * projection.pixels_per_metre)) + 1;
  return projection;
}

cv::Point at(const MapProjection& projection, double x, double y) {
  const std::array<int, 2> p = projection.pixel(x, y);
  return {p[0], p[1]};
}

cv::Point centre(const MapProjection& projection, const Box& box) {
  const Eigen::Vector3d c = box.center();
  return at(projection, c.x(), c.y());
}

//! The pixels of a box seen from above, at least `min_pixels` a side (grown about its centre).
cv::Rect box_rect(const MapProjection& projection, const Box& box, int min_pixels) {
  cv::Point top_left = at(projection, box.min.x(), box.max.y());
  cv::Point bottom_right = at(projection, box.max.x(), box.min.y());
  const cv::Point c = centre(projection, box);
  const int half = min_pixels / 2;
  top_left = {std::min(top_left.x, c.x - half), std::min(top_left.y, c.y - half)};
  bottom_right = {std::max(bottom_right.x, c.x + half), std::max(bottom_right.y, c.y + half)};
  return {top_left, bottom_right + cv::Point(1, 1)};  // the bottom-right pixel included
}

//! A node's pixels: its box_rect, at least kMinObjectPixels a side for an object.
cv::Rect node_rect(const MapProjection& projection, const Node& node) {
  return box_rect(projection, node.box, node.layer == Layer::kObject ? kMinObjectPixels : 1);
}

// ---- marks, each drawn the same on the map and in the legend

void draw_room(cv::Mat& image, const cv::Rect& rect) {
  cv::rectangle(image, rect, scalar(map_colours::kRoomFill), cv::FILLED);
  cv::rectangle(image, rect, scalar(map_colours::kRoomOutline), 2);
}

void draw_surface(cv::Mat& image, const cv::Rect& rect) {
  cv::rectangle(image, rect, scalar(map_colours::kSurfaceFill), cv::FILLED);
  cv::rectangle(image, rect, scalar(map_colours::kRoomOutline), 1);
}

//! Filled with its colour; outlined when the outline leaves the centre filled.
void draw_object(cv::Mat& image, const cv::Rect& rect, const Rgb8& colour) {
  cv::rectangle(image, rect, scalar(colour), cv::FILLED);
  if (rect.width >= 5 && rect.height >= 5) cv::rectangle(image, rect, scalar(map_colours::kInk), 1);
}

//! Hollow: a dashed outline only.
void draw_uncertain(cv::Mat& image, const cv::Rect& rect) {
  const cv::Point a = rect.tl(), c = rect.br() - cv::Point(1, 1);
  const cv::Point b(c.x, a.y), d(a.x, c.y);
  const cv::Scalar colour = scalar(map_colours::kUncertain);
  for (auto [from, to] : {std::pair(a, b), std::pair(b, c), std::pair(c, d), std::pair(d, a)})
    draw::dashed_line(image, from, to, colour, 2, cv::LINE_8, 4);
}

void draw_cross(cv::Mat& image, cv::Point at) {
  const int r = 6;
  const cv::Scalar colour = scalar(map_colours::kRemoved);
  cv::line(image, at + cv::Point(-r, -r), at + cv::Point(r, r), colour, 2, cv::LINE_8);
  cv::line(image, at + cv::Point(-r, r), at + cv::Point(r, -r), colour, 2, cv::LINE_8);
}

//! From a dot at the old place to an arrowhead at the new.
void draw_arrow(cv::Mat& image, cv::Point from, cv::Point to) {
  const double length = std::max(1.0, std::hypot(to.x - from.x, to.y - from.y));
  const cv::Scalar colour = scalar(map_colours::kMoved);
  cv::circle(image, from, 3, colour, cv::FILLED, cv::LINE_8);
  cv::arrowedLine(image, from, to, colour, 2, cv::LINE_8, 0, std::min(0.4, 10 / length));
}

void draw_ring(cv::Mat& image, const cv::Rect& rect) {
  cv::rectangle(image, rect - cv::Point(3, 3) + cv::Size(6, 6), scalar(map_colours::kAdded), 2);
}

void draw_path(cv::Mat& image, const std::vector<cv::Point>& points) {
  const cv::Scalar colour = scalar(map_colours::kCameraPath);
  cv::polylines(image, points, false, colour, 2, cv::LINE_8);
  for (const cv::Point& p : points) cv::circle(image, p, 3, colour, cv::FILLED, cv::LINE_8);
  if (!points.empty()) cv::circle(image, points.back(), 5, colour, cv::FILLED, cv::LINE_8);
}

void draw_cone(cv::Mat& image, const std::vector<cv::Point>& corners) {
  std::vector<cv::Point> hull;
  cv::convexHull(corners, hull);
  cv::polylines(image, hull, true, scalar(map_colours::kViewCone), 1, cv::LINE_8);
}

// ---- labels

//! A label as the map's font can write it: printable ASCII kept, any other character (a UTF-8
//! sequence, a control character, an invalid byte) one '?'; at most `max_chars` characters, a
//! longer label cut and ending in '.'.
std::string short_label(std::string_view label, std::size_t max_chars = kLabelChars) {
  std::string out;
  for (std::size_t i = 0; i < label.size();) {
    const std::size_t length = text::utf8_length(label, i);
    const auto c = static_cast<unsigned char>(label[i]);
    out += length == 1 && c >= 0x20 && c < 0x7F ? static_cast<char>(c) : '?';
    i += std::max<std::size_t>(length, 1);
  }
  if (out.size() > max_chars) out = out.substr(0, max_chars - 1) + ".";
  return out;
}

//! Where a label may go, relative to the box it names.
enum class Side { kInside, kOutside };

//! Writes labels where they cover no object and no label written before (an occupancy mask of
//! the objects' boxes and the labels), within `bounds`.
class Labeller {
 public:
  Labeller(cv::Mat& image, const cv::Rect& bounds)
      : image_(image), bounds_(bounds), taken_(image.size(), CV_8U, cv::Scalar(0)) {}

  void reserve(const cv::Rect& rect) { cv::rectangle(taken_, rect, cv::Scalar(255), cv::FILLED); }

  //! Writes `text` beside `box` (outside: right, left, above, below) or in it (inside: its
  //! corners, then below it) at the first free place; none free: nowhere, or with `always` at
  //! the first place. Returns whether it was written.
  bool place(const std::string& text, const cv::Rect& box, Side side, double scale,
             const Rgb8& colour, bool always = false) {
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
    const int w = size.width, h = size.height + baseline;
    const int mid = box.y + (box.height - h) / 2;
    const std::vector<cv::Point> outside = {{box.br().x + 3, mid},
                                            {box.x - 3 - w, mid},
                                            {box.x, box.y - 2 - h},
                                            {box.x, box.br().y + 2}};
    const std::vector<cv::Point> inside = {{box.x + 4, box.y + 4},
                                           {box.br().x - 4 - w, box.y + 4},
                                           {box.x + 4, box.br().y - 4 - h},
                                           {box.br().x - 4 - w, box.br().y - 4 - h},
                                           {box.x, box.br().y + 2}};
    const std::vector<cv::Point>& places = side == Side::kOutside ? outside : inside;
    for (const cv::Point& corner : places) {
      const cv::Rect rect(corner, cv::Size(w, h));
      if ((rect & bounds_) != rect || cv::countNonZero(taken_(rect)) != 0) continue;
      write(text, rect, size.height, scale, colour);
      return true;
    }
    if (always) write(text, cv::Rect(places.front(), cv::Size(w, h)), size.height, scale, colour);
    return always;
  }

 private:
  void write(const std::string& text, const cv::Rect& rect, int ascent, double scale,
             const Rgb8& colour) {
    cv::putText(image_, text, rect.tl() + cv::Point(0, ascent), kFont, scale, scalar(colour), 1,
                cv::LINE_AA);
    reserve(rect);
  }

  cv::Mat& image_;
  cv::Rect bounds_;
  cv::Mat taken_;
};

// ---- the legend

enum class Mark { kRoom, kSurface, kObject, kUncertain, kMoved, kRemoved, kAdded, kPath, kCone };

struct LegendEntry {
  Mark mark;
  std::string text;
};

const cv::Size kSwatch(26, 12);

std::vector<LegendEntry> legend_entries(const DrawnScene& scene, const DrawOptions& options) {
  std::vector<LegendEntry> entries = {{Mark::kRoom, "room"},
                                      {Mark::kSurface, "surface"},
                                      {Mark::kObject, "object, in its colour (grey: unknown)"},
                                      {Mark::kUncertain, "uncertain object (label ends in ?)"}};
  if (scene.then) {
    entries.push_back({Mark::kMoved, "moved"});
    entries.push_back({Mark::kRemoved, "removed"});
    entries.push_back({Mark::kAdded, "added"});
  }
  if (options.camera_path) entries.push_back({Mark::kPath, "camera path"});
  if (options.view_cones) entries.push_back({Mark::kCone, "view cone"});
  return entries;
}

void draw_swatch(cv::Mat& image, Mark mark, const cv::Rect& rect) {
  const cv::Point left(rect.x, rect.y + rect.height / 2), right(rect.br().x, left.y);
  switch (mark) {
    case Mark::kRoom:
      return draw_room(image, rect);
    case Mark::kSurface:
      return draw_surface(image, rect);
    case Mark::kObject:
      return draw_object(image, rect, map_colours::kUnknownColour);
    case Mark::kUncertain:
      return draw_uncertain(image, rect);
    case Mark::kMoved:
      return draw_arrow(image, left, right);
    case Mark::kRemoved:
      return draw_cross(image, (rect.tl() + rect.br()) / 2);
    case Mark::kAdded:
      return draw_ring(image, cv::Rect(rect.tl() + cv::Point(3, 3), rect.size() - cv::Size(6, 6)));
    case Mark::kPath:  // the last position's dot inside the swatch
      return draw_path(image, {left, right - cv::Point(5, 0)});
    case Mark::kCone:
      return draw_cone(image, {left, rect.br(), cv::Point(rect.br().x, rect.y)});
  }
}

//! The scale bar's length: the longest of 1, 2 and 5 times a power of ten metres that is at most
//! 120 pixels long, and at least 0.1 m.
double scale_bar_metres(double pixels_per_metre) {
  double best = 0.1;
  for (double decade = 0.1; decade * pixels_per_metre <= 120; decade *= 10)
    for (double step : {1.0, 2.0, 5.0})
      if (decade * step * pixels_per_metre <= 120) best = decade * step;
  return best;
}

std::string metres_text(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%g m", metres);
  return text;
}

//! The legend's entries and the scale bar, flowed left to right in rows of kLegendRow pixels
//! from (kMargin, top) in an image `cols` wide; returns the height they take. Draws into `image`
//! unless it is null (a dry run that measures).
int draw_legend(cv::Mat* image, int cols, const std::vector<LegendEntry>& entries,
                const MapProjection& projection, int top) {
  cv::Point at(kMargin, top);
  auto next = [&](int width) {
    if (at.x > kMargin && at.x + width > cols - kMargin) at = {kMargin, at.y + kLegendRow};
    const cv::Point here = at;
    at.x += width + 18;
    return here;
  };
  auto write = [&](const std::string& text, cv::Point origin) {
    cv::putText(*image, text, origin, kFont, kLabelScale, scalar(map_colours::kInk), 1,
                cv::LINE_AA);
  };
  int baseline = 0;
  for (const LegendEntry& entry : entries) {
    const int text_width = cv::getTextSize(entry.text, kFont, kLabelScale, 1, &baseline).width;
    const cv::Point here = next(kSwatch.width + 6 + text_width);
    if (image == nullptr) continue;
    draw_swatch(*image, entry.mark, cv::Rect(here, kSwatch));
    write(entry.text, here + cv::Point(kSwatch.width + 6, 10));
  }
  const double metres = scale_bar_metres(projection.pixels_per_metre);
  const int bar = static_cast<int>(std::lround(metres * projection.pixels_per_metre));
  const std::string text = metres_text(metres);
  const cv::Point here =
      next(bar + 6 + cv::getTextSize(text, kFont, kLabelScale, 1, &baseline).width);
  if (image != nullptr) {
    const cv::Scalar ink = scalar(map_colours::kInk);
    cv::line(*image, here + cv::Point(0, 6), here + cv::Point(bar, 6), ink, 2, cv::LINE_8);
    for (int x : {0, bar})
      cv::line(*image, here + cv::Point(x, 1), here + cv::Point(x, 11), ink, 1, cv::LINE_8);
    write(text, here + cv::Point(bar + 6, 10));
  }
  return at.y + kLegendRow - top;
}

// ---- the scene

void draw_title(cv::Mat& image, const DrawnScene& scene) {
  const cv::Scalar ink = scalar(map_colours::kInk);
  cv::putText(image, "lost3dsg map: " + draw::scene_title(scene), {kMargin, 20}, kFont, kTitleScale,
              ink, 1, cv::LINE_AA);
  cv::putText(image, draw::scene_counts(scene.now), {kMargin, 38}, kFont, kTitleScale, ink, 1,
              cv::LINE_AA);
}

//! The nodes of `layer` in the scene now, by id.
std::vector<const SnapshotNode*> nodes_of(const Snapshot& snapshot, Layer layer) {
  std::vector<const SnapshotNode*> nodes;
  for (const auto& [id, entry] : snapshot.nodes)
    if (entry.node.layer == layer) nodes.push_back(&entry);
  return nodes;
}

void draw_cameras(cv::Mat& image, const DrawnScene& scene, const DrawOptions& options,
                  const MapProjection& projection) {
  std::vector<cv::Point> path;
  for (const CameraAt& camera : scene.cameras) {
    if (options.view_cones) {
      std::vector<cv::Point> corners;
      for (const Eigen::Vector3d& p : frustum_corners(camera.camera))
        corners.push_back(at(projection, p.x(), p.y()));
      draw_cone(image, corners);
    }
    const Eigen::Vector3d p = camera.camera.world_T_camera.translation();
    path.push_back(at(projection, p.x(), p.y()));
  }
  if (options.camera_path) draw_path(image, path);
}

//! Rooms, surfaces, the cameras and the objects, each layer over the one before; then their
//! labels, where they cover no object.
void draw_nodes(cv::Mat& image, const DrawnScene& scene, const DrawOptions& options,
                const MapProjection& projection, Labeller& labels) {
  const std::vector<const SnapshotNode*> rooms = nodes_of(scene.now, Layer::kRoom);
  const std::vector<const SnapshotNode*> surfaces = nodes_of(scene.now, Layer::kSupport);
  const std::vector<const SnapshotNode*> objects = nodes_of(scene.now, Layer::kObject);
  for (const SnapshotNode* room : rooms) draw_room(image, node_rect(projection, room->node));
  for (const SnapshotNode* surface : surfaces)
    draw_surface(image, node_rect(projection, surface->node));
  draw_cameras(image, scene, options, projection);
  std::vector<cv::Rect> object_rects;
  for (const SnapshotNode* object : objects) {
    const cv::Rect rect = node_rect(projection, object->node);
    object_rects.push_back(rect);
    labels.reserve(rect - cv::Point(1, 1) + cv::Size(2, 2));
    if (object->node.state == NodeState::kUncertain) {
      draw_uncertain(image, rect);
    } else {
      draw_object(image, rect, draw::node_colour(object->node));
    }
  }
  for (const SnapshotNode* room : rooms) {
    labels.place(short_label(room->display(), kRoomNameChars), node_rect(projection, room->node),
                 Side::kInside, kRoomScale, map_colours::kInk, /*always=*/true);
  }
  for (const SnapshotNode* surface : surfaces) {
    labels.place(short_label(surface->display()), node_rect(projection, surface->node),
                 Side::kInside, kLabelScale, map_colours::kInk);
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const bool uncertain = objects[i]->node.state == NodeState::kUncertain;
    labels.place(short_label(objects[i]->display()) + (uncertain ? "?" : ""), object_rects[i],
                 Side::kOutside, kLabelScale,
                 uncertain ? map_colours::kUncertain : map_colours::kInk);
  }
}

//! Over everything: an arrow from the old centre to the new for each node that moved (its parent
//! alone changing moves nothing on the map), a cross at each removed node's last centre, a ring
//! around each added node.
void draw_changes(cv::Mat& image, const DrawnScene& scene, const MapProjection& projection) {
  if (!scene.then) return;
  for (std::int64_t id : scene.changes.moved) {
    const cv::Point from = centre(projection, scene.then->nodes.at(id).node.box);
    const cv::Point to = centre(projection, scene.now.nodes.at(id).node.box);
    if (from != to) draw_arrow(image, from, to);
  }
  for (std::int64_t id : scene.changes.removed)
    draw_cross(image, centre(projection, scene.then->nodes.at(id).node.box));
  for (std::int64_t id : scene.changes.added)
    draw_ring(image, node_rect(projection, scene.now.nodes.at(id).node));
}

//! A map of rows x cols background pixels, and `image`, an OpenCV header over its pixels: what
//! is drawn on `image` is the map's, without a copy. The map's pixels stay where they are when
//! it is moved (a vector's buffer moves with it).
MapImage blank_map(int rows, int cols, const MapProjection& projection, cv::Mat& image) {
  MapImage map;
  map.rows = rows;
  map.cols = cols;
  map.projection = projection;
  map.rgb.resize(static_cast<std::size_t>(rows) * cols * 3);
  image = cv::Mat(rows, cols, CV_8UC3, map.rgb.data());
  image.setTo(scalar(map_colours::kBackground));
  return map;
}

MapImage empty_map(const DrawnScene& scene) {
  cv::Mat image;
  MapImage map = blank_map(kEmptyRows, kMinCols, MapProjection{}, image);
  draw_title(image, scene);
  int baseline = 0;
  const cv::Size size = cv::getTextSize("empty scene", kFont, 0.8, 2, &baseline);
  cv::putText(image, "empty scene",
              {(kMinCols - size.width) / 2, (kEmptyRows + size.height) / 2 + 16}, kFont, 0.8,
              scalar(map_colours::kInk), 2, cv::LINE_AA);
  return map;
}

}  // namespace

std::array<int, 2> MapProjection::pixel(double x, double y) const {
  // Clamped far outside any image, so that no coordinate overflows an int.
  auto whole = [](double v) { return static_cast<int>(std::lround(std::clamp(v, -1e7, 1e7))); };
  return {left + whole((x - min_x) * pixels_per_metre),
          top + whole((max_y - y) * pixels_per_metre)};
}

std::array<std::uint8_t, 3> MapImage::at(int col, int row) const {
  const std::size_t i = (static_cast<std::size_t>(row) * cols + col) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

MapImage draw_map(Store& store, const DrawOptions& options) {
  const DrawnScene scene =
      draw::read_drawn_scene(store, options, options.camera_path || options.view_cones);
  if (scene.empty()) return empty_map(scene);
  int width = 0, height = 0;
  MapProjection projection = fit(extent_of(scene, options), width, height);
  const int cols = std::max(kMinCols, width + 2 * kMargin);
  projection.left = (cols - width) / 2;
  projection.top = kTitleHeight + kMargin;
  const std::vector<LegendEntry> legend = legend_entries(scene, options);
  const int legend_top = projection.top + height + kMargin;
  const int legend_height = draw_legend(nullptr, cols, legend, projection, legend_top);
  cv::Mat image;
  MapImage map = blank_map(legend_top + legend_height + kMargin / 2, cols, projection, image);
  draw_title(image, scene);
  Labeller labels(image, cv::Rect(0, kTitleHeight, cols, legend_top - kTitleHeight));
  draw_nodes(image, scene, options, projection, labels);
  draw_changes(image, scene, projection);
  draw_legend(&image, cols, legend, projection, legend_top);
  return map;
}

void write_map(Store& store, const DrawOptions& options, const std::filesystem::path& file) {
  check_map_file(file);
  const MapImage map = draw_map(store, options);
  image::write_png_rgb8(file, map.rows, map.cols, map.rgb.data(), image::PngCompression::kFast);
}

}  // namespace lost3dsg
