#!/usr/bin/env bash
# #17: commands that need no images load no OpenCV. `lost3dsg` must not list an OpenCV library
# among the shared libraries it needs (readelf's NEEDED entries, which are all the dynamic loader
# loads for it), and lost3dsg-images, which draws its maps and charts, must (so that this test
# sees OpenCV where it is). Usage: tests/linked_libraries_test.sh BUILD_DIR
set -euo pipefail
needed() { readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'; }
status=0
if needed "$1/lost3dsg" | grep -q '^libopencv'; then
  echo "lost3dsg needs OpenCV: $(needed "$1/lost3dsg" | grep '^libopencv' | tr '\n' ' ')"
  status=1
fi
if ! needed "$1/lost3dsg-images" | grep -q '^libopencv_core'; then
  echo "lost3dsg-images does not need libopencv_core: is this test reading the right programs?"
  status=1
fi
echo "lost3dsg needs: $(needed "$1/lost3dsg" | tr '\n' ' ')"
exit "$status"
