// engine/draw/canvas.h: drawing primitives OpenCV lacks, on an 8-bit image, shared by the scene's
// maps (engine/draw/map.cpp) and the evaluation's charts (eval/plot.cpp).
// Contract: pure functions of their arguments; the pixels they set depend on nothing else, so a
// picture drawn twice is the same bytes.
#pragma once

#include <opencv2/core.hpp>

namespace lost3dsg::draw {

//! A dashed line from `a` to `b`: the segment cut into pieces of about `dash` pixels, every other
//! piece drawn, the first from `a`.
void dashed_line(cv::Mat& image, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness,
                 int line_type, int dash);

}  // namespace lost3dsg::draw
