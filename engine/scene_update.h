// engine/scene_update.h: applies input lines to the store, one revision per applied change.
// Contract: apply() either commits exactly one revision (kApplied) or changes no scene data
// (kDuplicate: seq not above the source's last applied seq; kUnchanged: a map line that changes
// nothing, or a mode line). A failure rolls the whole line back and throws.
#pragma once

#include <cstdint>

#include "engine/frame.h"
#include "engine/store.h"
#include "engine/update_config.h"

namespace lost3dsg {

struct ApplyResult {
  enum class Outcome { kApplied, kDuplicate, kUnchanged };
  Outcome outcome = Outcome::kUnchanged;
  std::int64_t revision = 0;  //!< the committed revision when kApplied
};

class SceneUpdater {
 public:
  SceneUpdater(Store& store, UpdateConfig config);

  ApplyResult apply(const InputLine& line);
  const UpdateConfig& config() const { return config_; }

 private:
  ApplyResult apply_frame(const Frame& frame);
  ApplyResult apply_map(const MapUpdate& map);
  ApplyResult apply_mode(const ModeChange& change);

  Store& store_;
  UpdateConfig config_;
};

}  // namespace lost3dsg
