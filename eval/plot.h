// eval/plot.h: line charts as PNG files (OpenCV drawing), for docs/evaluation.md's plots
// of metrics against noise levels.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace lost3dsg::sim {

struct Series {
  std::string name;                               //!< legend text
  std::vector<std::pair<double, double>> points;  //!< (x, y), drawn in order
  bool dashed = false;
  int colour = -1;  //!< palette index; -1: the series' position
};

struct Chart {
  std::string title;
  std::string x_label;
  std::string y_label;
  double y_min = 0, y_max = 1;  //!< the y axis; x spans the points
  std::vector<Series> series;
};

//! Draws the chart (axes, grid, one coloured line with markers per series, a legend) and writes
//! it as PNG. Throws std::runtime_error naming the file when it cannot be written, and
//! std::invalid_argument when no series has a point.
void write_line_chart(const Chart& chart, const std::filesystem::path& png, int width = 900,
                      int height = 560);

}  // namespace lost3dsg::sim
