#include "eval/chart.h"

namespace lost3dsg::sim {

using nlohmann::json;

json to_json(const Chart& chart) {
  json series = json::array();
  for (const Series& line : chart.series) {
    series.push_back({{"name", line.name},
                      {"points", line.points},
                      {"dashed", line.dashed},
                      {"colour", line.colour}});
  }
  return {{"title", chart.title}, {"x_label", chart.x_label}, {"y_label", chart.y_label},
          {"y_min", chart.y_min}, {"y_max", chart.y_max},     {"series", std::move(series)}};
}

Chart chart_from_json(const json& value) {
  Chart chart;
  chart.title = value.at("title").get<std::string>();
  chart.x_label = value.at("x_label").get<std::string>();
  chart.y_label = value.at("y_label").get<std::string>();
  chart.y_min = value.at("y_min").get<double>();
  chart.y_max = value.at("y_max").get<double>();
  for (const json& line : value.at("series")) {
    Series& series = chart.series.emplace_back();
    series.name = line.at("name").get<std::string>();
    series.points = line.at("points").get<std::vector<std::pair<double, double>>>();
    series.dashed = line.at("dashed").get<bool>();
    series.colour = line.at("colour").get<int>();
  }
  return chart;
}

}  // namespace lost3dsg::sim
