// cli/images.h: maps and charts drawn by lost3dsg-images (cli/images/lost3dsg_images.cpp), the
// one program of ours that loads OpenCV, so that `lost3dsg` starts without its ~20 libraries
// (docs/architecture.md, "Two programs"). lost3dsg-images is looked for beside the running
// `lost3dsg`.
// Errors: std::runtime_error naming the file, when lost3dsg-images is missing or fails (its own
// message went to standard error first).
#pragma once

#include "engine/draw/scene_drawing.h"
#include "eval/chart.h"

namespace lost3dsg::cli {

//! write_map() by lost3dsg-images, which opens the store's file read-only.
MapWriter map_writer();

//! sim::write_line_chart() by lost3dsg-images.
sim::ChartWriter chart_writer();

}  // namespace lost3dsg::cli
