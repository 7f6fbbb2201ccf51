#include "engine/draw/canvas.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace lost3dsg::draw {

void dashed_line(cv::Mat& image, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness,
                 int line_type, int dash) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int pieces = std::max(1, static_cast<int>(length / dash));
  for (int i = 0; i < pieces; i += 2) {
    const double t0 = static_cast<double>(i) / pieces, t1 = static_cast<double>(i + 1) / pieces;
    cv::line(image, a + (b - a) * t0, a + (b - a) * t1, colour, thickness, line_type);
  }
}

}  // namespace lost3dsg::draw
