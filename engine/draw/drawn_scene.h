// engine/draw/drawn_scene.h: what a picture of engine/draw shows, read once for the map and the
// graph alike, and the texts and colours both write. Private to engine/draw.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/draw/scene_drawing.h"
#include "engine/export/scene_snapshot.h"
#include "engine/store/scene_reader.h"

namespace lost3dsg::draw {

//! The scene at DrawOptions::revision and, with `since`, the scene then and the changes between.
struct DrawnScene {
  Snapshot now;
  std::optional<Snapshot> then;
  SceneChanges changes;           //!< empty without `since`
  std::vector<CameraAt> cameras;  //!< the frames after `since` (else 0) up to the revision
  //! Nothing to draw: no node now, none removed since, no camera.
  bool empty() const;
};

//! Reads the scene in one read transaction. Throws DrawError naming the value for a revision that
//! does not exist and a `since` after the revision; cameras are read when `with_cameras`.
DrawnScene read_drawn_scene(Store& store, const DrawOptions& options, bool with_cameras);

//! "revision 4 (seq 3)", or "changes after revision 2 up to revision 4 (seq 3)": what the picture
//! shows, for its title.
std::string scene_title(const DrawnScene& scene);

//! "2 rooms, 2 surfaces, 5 objects (1 uncertain)": what the scene now holds.
std::string scene_counts(const Snapshot& snapshot);

//! The colour an object is drawn in: the first colour its colour phrase names, else
//! map_colours::kUnknownColour.
std::array<std::uint8_t, 3> node_colour(const Node& node);

//! The file's extension, lower-cased, with its dot (".png"); empty when it has none.
std::string extension_of(const std::filesystem::path& file);

}  // namespace lost3dsg::draw
