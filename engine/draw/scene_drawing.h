// engine/draw/scene_drawing.h: pictures of the scene at a revision, for people (docs/planning.md,
// "Pictures"): a top-down map as a PNG, and the hierarchy rooms -> surfaces -> objects as
// Graphviz DOT, as text or rendered by Graphviz's `dot`.
// Contract: the scene is read through snapshot_at() (engine/export/scene_snapshot.h) in one read
// transaction, and nothing is written to the database. The same database and options always give
// the same bytes: no clock, no randomness, everything in node id order. A file is written only
// once the picture is made.
// Errors: DrawError, naming the value, for a revision that does not exist, --changes whose first
// revision comes after its second, a file whose extension names no picture, and a graph to render
// where `dot` is not installed; std::runtime_error naming the file when it cannot be written;
// SqliteError when the database fails.
// Thread safety: uses the Store's thread.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/store/store.h"

namespace lost3dsg {

struct DrawOptions {
  std::int64_t revision = 0;  //!< the scene right after this revision; 0 = the empty scene
  //! The changes after this revision up to `revision` marked on the scene at `revision`: moves
  //! as arrows from the old centre to the new, removals as crosses, additions ringed (the graph:
  //! nodes marked, removed nodes dashed). nullopt: no changes marked.
  std::optional<std::int64_t> since;
  //! Map only: the camera positions of the frames (those after `since` with it), joined in order.
  bool camera_path = false;
  //! Map only: each such frame's view on the floor, its frustum from near to far seen from above.
  bool view_cones = false;
};

class DrawError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! Where a map draws the world's floor plane: x to the right, y up the picture, metres.
struct MapProjection {
  double min_x = 0;             //!< the world x drawn at column `left`
  double max_y = 0;             //!< the world y drawn at row `top`
  double pixels_per_metre = 0;  //!< 0: an empty scene, where nothing is placed
  int left = 0;
  int top = 0;
  //! The column and row of the pixel where the world point (x, y) is drawn.
  std::array<int, 2> pixel(double x, double y) const;
};

//! A map: rows x cols pixels, 8-bit RGB.
struct MapImage {
  int rows = 0;
  int cols = 0;
  std::vector<std::uint8_t> rgb;  //!< row-major, the top row first, R G B per pixel
  MapProjection projection;
  //! The pixel at column `col` and row `row`, which must be inside the image.
  std::array<std::uint8_t, 3> at(int col, int row) const;
};

//! Colours of the map's marks, RGB; what is not listed is drawn in kInk.
namespace map_colours {
inline constexpr std::array<std::uint8_t, 3> kBackground = {255, 255, 255};
inline constexpr std::array<std::uint8_t, 3> kInk = {40, 40, 40};
inline constexpr std::array<std::uint8_t, 3> kRoomFill = {244, 244, 236};
inline constexpr std::array<std::uint8_t, 3> kRoomOutline = {90, 90, 90};
inline constexpr std::array<std::uint8_t, 3> kSurfaceFill = {215, 190, 150};
//! An object whose colour phrase names no colour (or which has none).
inline constexpr std::array<std::uint8_t, 3> kUnknownColour = {150, 150, 150};
inline constexpr std::array<std::uint8_t, 3> kUncertain = {200, 0, 170};
inline constexpr std::array<std::uint8_t, 3> kCameraPath = {240, 130, 0};
inline constexpr std::array<std::uint8_t, 3> kViewCone = {0, 150, 220};
inline constexpr std::array<std::uint8_t, 3> kMoved = {0, 90, 220};
inline constexpr std::array<std::uint8_t, 3> kRemoved = {220, 30, 30};
inline constexpr std::array<std::uint8_t, 3> kAdded = {0, 170, 60};
}  // namespace map_colours

//! The top-down map of the scene: rooms filled pale, outlined and named; surfaces filled; objects
//! filled with the first colour their colour phrase names (engine/similarity/colour.h), outlined,
//! with their label beside them where it covers no object and no other label; uncertain objects
//! hollow, dashed in kUncertain, their label ending in '?'; the options' changes, camera path and
//! view cones; a title, a legend and a scale bar. The scale fits the scene (every node drawn, and
//! the cameras drawn) into at most 1600 pixels a side, at most 120 pixels a metre; an object is
//! at least 3 pixels a side. A scene with nothing to draw is a small image that says "empty
//! scene".
MapImage draw_map(Store& store, const DrawOptions& options);

//! The hierarchy as Graphviz DOT: a digraph of one node per room, surface and object ("n" and the
//! node id; label, kind and id in its label, texts escaped), an edge from each parent to its
//! children, rooms first, each followed by its surfaces and their objects and then the objects
//! on its floor, then surfaces and objects in no room; with `since`, the changes marked and the
//! removed nodes added. Camera options are ignored (a graph has no place for them).
std::string scene_dot(Store& store, const DrawOptions& options);

//! Writes draw_map() as a PNG to `file`, whose extension must be .png (check_map_file).
void write_map(Store& store, const DrawOptions& options, const std::filesystem::path& file);

//! A way to write a map: write_map() in this process, or another program that draws it (the
//! `lost3dsg` binary has lost3dsg-images draw its maps, so that it loads no OpenCV).
using MapWriter =
    std::function<void(Store& store, const DrawOptions& options, const std::filesystem::path&)>;

//! Writes scene_dot() to `file`: as text for .dot, rendered by Graphviz's `dot` (found on PATH)
//! for .svg, .png and .pdf (check_graph_file).
void write_graph(Store& store, const DrawOptions& options, const std::filesystem::path& file);

//! Throws DrawError naming the file when write_map() would refuse it for its extension, before
//! anything is read: a caller writing several pictures checks them all first.
void check_map_file(const std::filesystem::path& file);
//! The same for write_graph(): its extension, and `dot` missing for a graph to render.
void check_graph_file(const std::filesystem::path& file);

//! The shell's `.draw FILE`: the map for .png, by `map_writer`, else write_graph().
void write_picture(Store& store, const DrawOptions& options, const std::filesystem::path& file,
                   const MapWriter& map_writer = write_map);

}  // namespace lost3dsg
