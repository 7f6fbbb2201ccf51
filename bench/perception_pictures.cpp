// bench/perception_pictures.cpp: the pictures of docs/perception.md: one object's mask that
// bleeds 6 pixels, and its cloud through the steps of engine/perception, seen from the side.
// Usage: perception_pictures FILE.png
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/table_scene.h"
#include "engine/image/png.h"
#include "engine/perception/perception.h"

namespace lost3dsg {
namespace {

constexpr int kPanel = 360;

// A side view: world y (away from the camera) to the right, z up, over `world_min`..`world_max`.
struct SideView {
  double y0, z0, scale;
  cv::Point at(double y, double z) const {
    return {static_cast<int>((y - y0) * scale), kPanel - 1 - static_cast<int>((z - z0) * scale)};
  }
};

cv::Mat side_panel(const std::vector<Eigen::Vector3f>& points, const SideView& view,
                   const cv::Scalar& colour, const char* title) {
  cv::Mat panel(kPanel, kPanel, CV_8UC3, cv::Scalar(255, 255, 255));
  for (const Eigen::Vector3f& p : points) cv::circle(panel, view.at(p.y(), p.z()), 1, colour, -1);
  cv::putText(panel, title, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  return panel;
}

void outline(cv::Mat& panel, const Box& box, const SideView& view, const cv::Scalar& colour) {
  cv::rectangle(panel, view.at(box.min.y(), box.min.z()), view.at(box.max.y(), box.max.z()), colour,
                1, cv::LINE_AA);
}

int draw(const char* file) {
  const sim::World world = bench::table_world();
  const Camera camera = bench::table_camera();
  sim::RgbdFaults faults;
  faults.bleed_min = faults.bleed_max = 6;
  faults.partial_rate = faults.merge_rate = 0;
  const sim::RgbdFrame frame = sim::render_rgbd(world, camera, faults, 6.0, 11);
  constexpr int kObject = 6;  // the phone, in the back row
  const perception::Mask& mask = frame.masks.at(kObject);
  DepthGrid depth{frame.rows, frame.cols, {}};
  for (const std::uint16_t mm : frame.depth_mm) depth.data.push_back(mm / 1000.0f);
  const perception::RgbImage rgb{frame.rows, frame.cols, frame.rgb};
  perception::Steps steps;
  const auto result = perception::perceive(camera, depth, &rgb, mask, {}, &steps);
  if (const auto* failure = std::get_if<perception::Failure>(&result)) {
    std::fprintf(stderr, "perception_pictures: %s\n", failure->message.c_str());
    return 1;
  }
  const perception::Object& object = std::get<perception::Object>(result);
  const Box truth = world.entities[kObject].box;

  // The colour image around the mask, three times larger: the mask in red, the object's own
  // pixels outlined in green.
  cv::Mat on(frame.rows, frame.cols, CV_8U, const_cast<std::uint8_t*>(mask.pixels.data()));
  const cv::Rect around = (cv::boundingRect(on) + cv::Size(40, 40)) - cv::Point(20, 20);
  cv::Mat image(frame.rows, frame.cols, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat crop;  // drawn on in OpenCV's BGR order, turned back to RGB at the end
  cv::cvtColor(image(around & cv::Rect(0, 0, frame.cols, frame.rows)), crop, cv::COLOR_RGB2BGR);
  cv::Mat own(crop.size(), CV_8U);
  for (int r = 0; r < crop.rows; ++r) {
    for (int c = 0; c < crop.cols; ++c) {
      const int v = r + around.y, u = c + around.x;
      const std::size_t at = static_cast<std::size_t>(v) * frame.cols + u;
      own.at<std::uint8_t>(r, c) = frame.hit[at] == kObject ? 255 : 0;
      if (mask.pixels[at])
        crop.at<cv::Vec3b>(r, c) = crop.at<cv::Vec3b>(r, c) / 2 + cv::Vec3b(0, 0, 127);
    }
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(own, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(crop, contours, -1, {0, 200, 0}, 1);
  cv::Mat first;
  cv::resize(crop, first, {kPanel, kPanel}, 0, 0, cv::INTER_NEAREST);
  cv::putText(first, "mask (red), object (green)", {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              {0, 0, 0}, 1, cv::LINE_AA);

  const SideView view{truth.center().y() - 0.3, truth.min.z() - 0.15, kPanel / 0.6};
  const cv::Scalar grey(120, 120, 120), blue(200, 80, 30), red(30, 30, 220);
  cv::Mat masked = side_panel(steps.masked, view, grey, "eroded mask, back-projected");
  cv::Mat filtered = side_panel(steps.filtered, view, blue, "voxel grid + outlier filter");
  cv::Mat kept = side_panel(steps.kept, view, red, "kept cluster: box (red), truth (green)");
  outline(kept, object.box, view, {0, 0, 220});
  outline(kept, truth, view, {0, 160, 0});
  cv::Mat picture;
  cv::hconcat(std::vector<cv::Mat>{first, masked, filtered, kept}, picture);
  // OpenCV's colours above are BGR; the PNG wants RGB.
  cv::cvtColor(picture, picture, cv::COLOR_BGR2RGB);
  image::write_png_rgb8(file, picture.rows, picture.cols, picture.data);
  std::printf("%s: box error %.1f cm (min corner), %.1f cm (max corner)\n", file,
              100 * (object.box.min - truth.min).norm(), 100 * (object.box.max - truth.max).norm());
  return 0;
}

}  // namespace
}  // namespace lost3dsg

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: perception_pictures FILE.png\n");
    return 2;
  }
  return lost3dsg::draw(argv[1]);
}
