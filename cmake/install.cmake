# cmake/install.cmake: lost3dsg installed as a program and as a library (docs/install.md).
# Included at the end of CMakeLists.txt, once every target exists.

# `lost3dsg --version` prints the project's version.
target_compile_definitions(lost3dsg PRIVATE LOST3DSG_VERSION="${PROJECT_VERSION}")
