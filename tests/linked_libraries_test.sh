#!/usr/bin/env bash
# #17: what `lost3dsg` loads at every start. It must not list OpenCV among the shared libraries it
# needs (readelf's NEEDED entries, which are all the dynamic loader loads for it), nor libcurl
# (loaded by the HTTP encoder on first use); lost3dsg-images, which draws its maps and charts,
# must list OpenCV (so that this test sees OpenCV where it is).
# Usage: tests/linked_libraries_test.sh BUILD_DIR
set -euo pipefail
needed() { readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'; }
status=0
if needed "$1/lost3dsg" | grep -q '^libopencv'; then
  echo "lost3dsg needs OpenCV: $(needed "$1/lost3dsg" | grep '^libopencv' | tr '\n' ' ')"
  status=1
fi
if needed "$1/lost3dsg" | grep -q '^libcurl'; then
  echo "lost3dsg needs libcurl at its start"
  status=1
fi
if ! needed "$1/lost3dsg-images" | grep -q '^libopencv_core'; then
  echo "lost3dsg-images does not need libopencv_core: is this test reading the right programs?"
  status=1
fi
echo "lost3dsg needs: $(needed "$1/lost3dsg" | tr '\n' ' ')"
exit "$status"
