#include "engine/base/frame.h"

namespace lost3dsg {

const char* to_string(Mode mode) { return mode == Mode::kExploration ? "exploration" : "tracking"; }

const char* to_string(Layer layer) {
  switch (layer) {
    case Layer::kRoom:
      return "room";
    case Layer::kSupport:
      return "support";
    case Layer::kObject:
      return "object";
  }
  return "object";
}

}  // namespace lost3dsg
