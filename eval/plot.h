// eval/plot.h: line charts (eval/chart.h) drawn as PNG files with OpenCV: linked only by
// lost3dsg-images and the tests, so that `lost3dsg` loads no OpenCV.
#pragma once

#include <filesystem>

#include "eval/chart.h"

namespace lost3dsg::sim {

//! Draws the chart (axes, grid, one coloured line with markers per series, a legend) and writes
//! it as PNG. Throws std::runtime_error naming the file when it cannot be written, and
//! std::invalid_argument when no series has a point.
void write_line_chart(const Chart& chart, const std::filesystem::path& png, int width = 900,
                      int height = 560);

}  // namespace lost3dsg::sim
