#include "engine/base/geometry.h"

namespace lost3dsg {

double intersection_volume(const Box& a, const Box& b) {
  Eigen::Vector3d extent = (a.max.cwiseMin(b.max) - a.min.cwiseMax(b.min)).cwiseMax(0.0);
  return extent.prod();
}

double iou(const Box& a, const Box& b) {
  double inter = intersection_volume(a, b);
  double uni = a.volume() + b.volume() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace lost3dsg
