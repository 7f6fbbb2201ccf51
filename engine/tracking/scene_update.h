// engine/tracking/scene_update.h: the Scene Update Module — input lines -> revisions of the scene
// graph. Contract: apply() either commits exactly one revision (kApplied) or changes no scene data
// (kDuplicate: seq not above the source's last applied seq; kUnchanged: a map line that changes
// nothing, or a mode line). A failure rolls the whole line back and throws. The updater keeps
// the live nodes in memory: it must be the only writer of its store while it lives.
// The algorithm, its two profiles and every option: docs/scene-update.md.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/base/frame.h"
#include "engine/store/store.h"
#include "engine/tracking/similarity_models.h"
#include "engine/tracking/update_config.h"

namespace lost3dsg {

//! A change of mode made by a line: a source's, or the database's (the mode of sources not seen
//! yet, set by a `mode` line without `source`).
struct ModeSwitch {
  std::optional<std::string> source;  //!< nullopt: the database's mode
  Mode from, to;
};

struct ApplyResult {
  enum class Outcome { kApplied, kDuplicate, kUnchanged };
  Outcome outcome = Outcome::kUnchanged;
  std::int64_t revision = 0;         //!< the committed revision when kApplied
  std::string source;                //!< a frame's source (empty for map and mode lines)
  std::optional<Mode> mode;          //!< a frame: the mode it ran in (or would have, if duplicate)
  std::vector<ModeSwitch> switched;  //!< the modes this line changed, in order
};

class SceneUpdater {
 public:
  //! Compares with `models` (borrowed; they must outlive the updater).
  SceneUpdater(Store& store, UpdateConfig config, SimilarityModels models);
  //! Compares with SimilarityModels::load_default(); throws if a model file is missing.
  SceneUpdater(Store& store, const UpdateConfig& config);
  ~SceneUpdater();
  SceneUpdater(const SceneUpdater&) = delete;
  SceneUpdater& operator=(const SceneUpdater&) = delete;

  ApplyResult apply(const InputLine& line);
  const UpdateConfig& config() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace lost3dsg
