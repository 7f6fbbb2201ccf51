#include "eval/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "engine/draw/canvas.h"
#include "engine/image/png.h"

namespace lost3dsg::sim {

namespace {

// Colour-blind-friendly palette (Okabe-Ito), as BGR.
const cv::Scalar kPalette[] = {{178, 114, 0}, {0, 94, 213},   {115, 158, 0},  {167, 121, 204},
                               {0, 159, 230}, {233, 180, 86}, {66, 228, 240}, {0, 0, 0}};

std::string tick_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g", value);
  return text;
}

}  // namespace

void write_line_chart(const Chart& chart, const std::filesystem::path& png, int width, int height) {
  double x_min = INFINITY, x_max = -INFINITY;
  for (const Series& s : chart.series)
    for (const auto& [x, y] : s.points) {
      x_min = std::min(x_min, x);
      x_max = std::max(x_max, x);
    }
  if (!(x_min <= x_max)) throw std::invalid_argument("chart '" + chart.title + "' has no points");
  if (x_max == x_min) x_max = x_min + 1;
  const double y_span = chart.y_max > chart.y_min ? chart.y_max - chart.y_min : 1.0;

  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 250, top = 50, bottom = 70;
  const cv::Rect plot(left, top, width - left - right, height - top - bottom);
  auto to_pixel = [&](double x, double y) {
    return cv::Point(
        plot.x + static_cast<int>(std::lround((x - x_min) / (x_max - x_min) * plot.width)),
        plot.y + plot.height -
            static_cast<int>(std::lround((y - chart.y_min) / y_span * plot.height)));
  };
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar ink(40, 40, 40), grid(225, 225, 225);

  // x ticks at the measured values when there are few, else at fifths of the range.
  std::vector<double> x_ticks;
  for (const Series& series : chart.series)
    for (const auto& point : series.points) x_ticks.push_back(point.first);
  std::sort(x_ticks.begin(), x_ticks.end());
  x_ticks.erase(std::unique(x_ticks.begin(), x_ticks.end()), x_ticks.end());
  if (x_ticks.size() > 12) {
    x_ticks.clear();
    for (int i = 0; i <= 5; ++i) x_ticks.push_back(x_min + (x_max - x_min) * i / 5);
  }
  for (int i = 0; i <= 5; ++i) {
    const double y = chart.y_min + y_span * i / 5;
    cv::line(image, to_pixel(x_min, y), to_pixel(x_max, y), grid, 1);
    cv::putText(image, tick_text(y), to_pixel(x_min, y) + cv::Point(-50, 5), font, 0.45, ink, 1,
                cv::LINE_AA);
  }
  for (double x : x_ticks) {
    cv::line(image, to_pixel(x, chart.y_min), to_pixel(x, chart.y_max), grid, 1);
    cv::putText(image, tick_text(x), to_pixel(x, chart.y_min) + cv::Point(-12, 22), font, 0.45, ink,
                1, cv::LINE_AA);
  }
  cv::rectangle(image, plot, ink, 1);
  cv::putText(image, chart.title, {left, 30}, font, 0.65, ink, 1, cv::LINE_AA);
  cv::putText(image, chart.x_label, {plot.x + plot.width / 2 - 60, height - 20}, font, 0.5, ink, 1,
              cv::LINE_AA);
  cv::putText(image, chart.y_label, {8, top - 12}, font, 0.5, ink, 1, cv::LINE_AA);

  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const Series& s = chart.series[k];
    const std::size_t index = s.colour >= 0 ? static_cast<std::size_t>(s.colour) : k;
    const cv::Scalar colour = kPalette[index % std::size(kPalette)];
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const cv::Point p = to_pixel(s.points[i].first, s.points[i].second);
      cv::circle(image, p, 4, colour, cv::FILLED, cv::LINE_AA);
      if (i == 0) continue;
      const cv::Point q = to_pixel(s.points[i - 1].first, s.points[i - 1].second);
      if (s.dashed) {
        draw::dashed_line(image, q, p, colour, 2, cv::LINE_AA, 8);
      } else {
        cv::line(image, q, p, colour, 2, cv::LINE_AA);
      }
    }
    const cv::Point legend(plot.x + plot.width + 15, plot.y + 10 + static_cast<int>(k) * 24);
    if (s.dashed) {
      draw::dashed_line(image, legend, legend + cv::Point(30, 0), colour, 2, cv::LINE_AA, 8);
    } else {
      cv::line(image, legend, legend + cv::Point(30, 0), colour, 2, cv::LINE_AA);
    }
    cv::putText(image, s.name, legend + cv::Point(38, 5), font, 0.45, ink, 1, cv::LINE_AA);
  }
  cv::Mat rgb;
  cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  image::write_png_rgb8(png, rgb.rows, rgb.cols, rgb.ptr<std::uint8_t>());
}

}  // namespace lost3dsg::sim
