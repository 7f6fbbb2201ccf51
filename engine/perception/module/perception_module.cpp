// The perception module (liblost3dsg_perception.so): engine/perception with PCL and OpenCV,
// loaded by ingest when a frame first carries a mask (ingest/perception_module.h), so that the
// programs that never see one never load those libraries.
#include <pcl/console/print.h>

#include "engine/perception/perception.h"

extern "C" __attribute__((visibility("default"))) const lost3dsg::perception::Module*
lost3dsg_perception_module_v1() {
  // PCL's filters warn on standard error about clouds they leave as they are (a voxel grid too
  // fine for its extent); perceive() reports what matters in its result.
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  static const lost3dsg::perception::Module module{&lost3dsg::perception::perceive};
  return &module;
}
