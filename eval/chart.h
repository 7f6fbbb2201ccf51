// eval/chart.h: a line chart as data, for docs/evaluation.md's plots of metrics against noise
// levels, and how it is handed to the program that draws it (eval/plot.h, lost3dsg-images) as
// JSON: {"title", "x_label", "y_label", "y_min", "y_max", "series": [{"name", "points":
// [[x, y], ...], "dashed", "colour"}]}.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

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

//! Writes a chart as a PNG file: write_line_chart() in the program that links OpenCV, or a
//! call of that program (cli/images.h).
using ChartWriter = std::function<void(const Chart& chart, const std::filesystem::path& png)>;

nlohmann::json to_json(const Chart& chart);
//! The chart to_json() wrote; throws nlohmann::json::exception naming what is missing.
Chart chart_from_json(const nlohmann::json& value);

}  // namespace lost3dsg::sim
