// engine/base/frame.h: the typed input of the engine (docs/ingest-format.md), produced by ingest/.
// Every value here has been validated: finite numbers, max >= min, unit quaternions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/base/geometry.h"

namespace lost3dsg {

enum class Mode { kExploration, kTracking };
enum class Layer { kRoom, kSupport, kObject };

const char* to_string(Mode mode);
const char* to_string(Layer layer);

struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  bool operator==(const Intrinsics&) const = default;
};

//! What one line may hold (config group "input"): a line beyond a bound is refused whole, naming
//! the field, before anything is computed from it. They keep a frame's cost and memory bounded
//! whatever a stream sends; real perception stays far inside them.
struct InputLimits {
  std::int64_t max_detections = 1000;  //!< detections per frame
  std::int64_t max_text_bytes = 4096;  //!< bytes of each text field (label, description, names)
  double max_object_size = 10;         //!< metres: the longest edge of an object's box
  double max_surface_size = 50;        //!< ... of a surface's box, or of a box without a layer
  bool operator==(const InputLimits&) const = default;
};

//! The camera of one frame: world_T_camera of the optical frame (z forward, x right, y down).
struct Camera {
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();
  Intrinsics intrinsics;
  double near = 0.3;  //!< metres along the optical axis
  double far = 4.0;
};

//! The pixel (u, v) where a camera-frame point in front of the camera (z > 0) projects.
inline Eigen::Vector2d pixel_of(const Intrinsics& k, const Eigen::Vector3d& camera_P) {
  return {k.fx * camera_P.x() / camera_P.z() + k.cx, k.fy * camera_P.y() / camera_P.z() + k.cy};
}

//! The world direction of the ray through pixel (u, v), scaled so that its optical-axis component
//! is 1: the ray's parameter is then the depth a depth camera measures.
inline Eigen::Vector3d ray_through(const Camera& camera, double u, double v) {
  const Intrinsics& k = camera.intrinsics;
  return camera.world_T_camera.linear() *
         Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
}

//! A coarse depth image: rows x cols distances along the optical axis, row-major, top row first;
//! 0 where nothing was measured.
struct DepthGrid {
  int rows = 0;
  int cols = 0;
  std::vector<float> data;
};

struct Detection {
  std::string label;                 //!< non-empty
  std::optional<std::string> color;  //!< nullopt: missing ("unknown", "" or absent)
  std::optional<std::string> material;
  std::optional<std::string> description;
  Box box;
  std::optional<double> confidence;  //!< in [0, 1]
  std::optional<Layer> layer;        //!< kObject or kSupport; nullopt: infer
  std::optional<std::string> truth;  //!< evaluation only: never used for association
};

struct Frame {
  std::int64_t seq = 0;
  double stamp = 0;
  std::string source = "default";
  std::optional<Mode> mode;      //!< nullopt: the source's current mode stays
  std::optional<Camera> camera;  //!< nullopt: this frame never prunes
  std::optional<DepthGrid> depth;
  std::vector<Detection> detections;
};

struct Room {
  std::string name;
  Box box;
};

//! A fixed supporting surface given by the map.
struct MapSurface {
  std::string name;
  std::string label;
  Box box;
};

struct MapUpdate {
  std::vector<Room> rooms;           //!< replace rooms of the same name
  std::vector<MapSurface> surfaces;  //!< replace surfaces of the same name
};

//! A `mode` line: switches one source, or (no source) every source, including those first seen
//! after it.
struct ModeChange {
  Mode mode;
  std::optional<std::string> source;  //!< nullopt: every source (the database's mode)
};

//! One line of the stream.
using InputLine = std::variant<MapUpdate, Frame, ModeChange>;

}  // namespace lost3dsg
