#include "engine/draw/drawn_scene.h"

#include "engine/base/text.h"
#include "engine/similarity/colour.h"

namespace lost3dsg::draw {

namespace {

//! Throws DrawError unless `revision` exists; `what` prefixes the message ("--changes 1 9: ").
void require_revision(Store& store, std::int64_t revision, const std::string& what) {
  if (store.has_revision(revision)) return;
  throw DrawError(what + "revision " + std::to_string(revision) + " does not exist (revisions 0.." +
                  std::to_string(store.head_revision()) + ")");
}

std::string plural(std::size_t count, const char* noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

}  // namespace

bool DrawnScene::empty() const {
  return now.nodes.empty() && changes.removed.empty() && cameras.empty();
}

DrawnScene read_drawn_scene(Store& store, const DrawOptions& options, bool with_cameras) {
  const ReadTransaction transaction = store.read_snapshot();  // every part from one commit
  DrawnScene scene;
  if (options.since) {
    const std::string what = "--changes " + std::to_string(*options.since) + " " +
                             std::to_string(options.revision) + ": ";
    require_revision(store, *options.since, what);
    require_revision(store, options.revision, what);
    if (*options.since > options.revision) {
      throw DrawError(what + "revision " + std::to_string(*options.since) +
                      " comes after revision " + std::to_string(options.revision));
    }
  } else {
    require_revision(store, options.revision, "");
  }
  scene.now = snapshot_at(store, options.revision);
  if (options.since) {
    scene.then = snapshot_at(store, *options.since);
    scene.changes = changes_between(*scene.then, scene.now);
  }
  if (with_cameras) {
    scene.cameras = SceneReader(store).cameras_between(options.since.value_or(0), options.revision);
  }
  return scene;
}

std::string scene_title(const DrawnScene& scene) {
  std::string title = "revision " + std::to_string(scene.now.revision);
  if (scene.now.frame) title += " (seq " + std::to_string(scene.now.frame->seq) + ")";
  if (!scene.then) return title;
  return "changes after revision " + std::to_string(scene.then->revision) + " up to " + title;
}

std::string scene_counts(const Snapshot& snapshot) {
  std::size_t rooms = 0, surfaces = 0, objects = 0, uncertain = 0;
  for (const auto& [id, entry] : snapshot.nodes) {
    const Layer layer = entry.node.layer;
    (layer == Layer::kRoom ? rooms : layer == Layer::kSupport ? surfaces : objects) += 1;
    if (layer == Layer::kObject && entry.node.state == NodeState::kUncertain) ++uncertain;
  }
  std::string counts =
      plural(rooms, "room") + ", " + plural(surfaces, "surface") + ", " + plural(objects, "object");
  return uncertain == 0 ? counts : counts + " (" + std::to_string(uncertain) + " uncertain)";
}

std::array<std::uint8_t, 3> node_colour(const Node& node) {
  if (!node.color) return map_colours::kUnknownColour;
  const ColourParse parsed = parse_colour(*node.color);
  return parsed.found() ? to_bytes(parsed.colours.front().rgb) : map_colours::kUnknownColour;
}

std::string extension_of(const std::filesystem::path& file) {
  return text::ascii_lower(file.extension().string());
}

}  // namespace lost3dsg::draw
