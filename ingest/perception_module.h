// ingest/perception_module.h: the perception room (engine/perception), loaded on first use.
// PCL and OpenCV and the ~40 libraries they need would cost every start of `lost3dsg` tens of
// milliseconds, for the frames that carry masks alone; so the room is built as a module
// (liblost3dsg_perception.so) that is loaded when a frame first needs it. Where it is looked up,
// in order: the file that LOST3DSG_PERCEPTION_MODULE names, the installed one beside the running
// program (PREFIX/LIBDIR/lost3dsg/ for PREFIX/bin/lost3dsg), the build folder's. Errors:
// std::runtime_error naming every path tried and why each failed.
// Thread safety: perception_module() may be called from any thread; the module is loaded once.
#pragma once

#include "engine/perception/perception.h"

namespace lost3dsg {

//! The perception module's functions, loaded on the first call.
const perception::Module& perception_module();

}  // namespace lost3dsg
