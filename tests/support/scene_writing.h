// tests/support/scene_writing.h: small builders for scenes written revision by revision through
// RevisionWriter (engine/store/scene_graph.h), for tests that link the engine.
#pragma once

#include <cstdint>

#include "engine/store/scene_graph.h"

namespace lost3dsg::testing {

//! The box [x0, x1] x [y0, y1] x [z0, z1].
inline Box box(double x0, double y0, double z0, double x1, double y1, double z1) {
  Box b;
  b.min = {x0, y0, z0};
  b.max = {x1, y1, z1};
  return b;
}

//! A tracking frame of source "test" with `seq`, stamped 1000 + 10 * seq.
inline RevisionInfo frame(std::int64_t seq) {
  RevisionInfo info;
  info.kind = "frame";
  info.source = "test";
  info.seq = seq;
  info.stamp = 1000.0 + 10.0 * static_cast<double>(seq);
  info.mode = Mode::kTracking;
  return info;
}

}  // namespace lost3dsg::testing
