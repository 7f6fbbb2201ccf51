// engine/draw/scene_drawing.cpp: pictures written to files (scene_drawing.h): the kind of picture
// from the file's extension, checked before the scene is read; a graph rendered by Graphviz's
// `dot`, run without a shell. No OpenCV here: maps are written in map.cpp, so that a program
// that writes graphs only does not load it.
#include "engine/draw/scene_drawing.h"

#include "engine/base/process.h"
#include "engine/draw/drawn_scene.h"

namespace lost3dsg {

namespace {

//! Graphviz's output formats a graph may be rendered in, by file extension.
constexpr const char* kRenderedFormats[] = {".svg", ".png", ".pdf"};

bool is_rendered(const std::string& extension) {
  for (const char* format : kRenderedFormats)
    if (extension == format) return true;
  return false;
}

//! "a file without an extension", or the extension.
std::string extension_words(const std::string& extension) {
  return extension.empty() ? "a file without an extension" : extension;
}

//! Runs `dot -T<format> -o FILE` on the DOT text; its messages go to our standard error.
void render(const std::string& dot_program, const std::string& dot,
            const std::filesystem::path& file, const std::string& extension) {
  const TemporaryFile input(dot, ".dot");
  const std::string format = "-T" + extension.substr(1);
  int status = 0;
  try {
    status = run_program(dot_program, {"dot", format, "-o", file.string(), input.path().string()});
  } catch (const std::runtime_error& error) {
    throw DrawError(file.string() + ": " + error.what());
  }
  if (status != 0) {
    throw DrawError(file.string() + ": " + dot_program + " " + format + " failed (exit status " +
                    std::to_string(status) + ")");
  }
}

}  // namespace

void check_map_file(const std::filesystem::path& file) {
  const std::string extension = draw::extension_of(file);
  if (extension != ".png") {
    throw DrawError(file.string() + ": a map is written as .png, not as " +
                    extension_words(extension));
  }
}

void check_graph_file(const std::filesystem::path& file) {
  const std::string extension = draw::extension_of(file);
  if (extension != ".dot" && !is_rendered(extension)) {
    throw DrawError(file.string() + ": a graph is written as .dot, or as .svg, .png or .pdf by " +
                    "Graphviz's dot; not as " + extension_words(extension));
  }
  if (extension != ".dot" && find_on_path("dot").empty()) {
    throw DrawError(file.string() + ": a graph as " + extension +
                    " needs Graphviz's dot, which is not on PATH (install graphviz, or write the "
                    "graph as .dot)");
  }
}

void write_graph(Store& store, const DrawOptions& options, const std::filesystem::path& file) {
  check_graph_file(file);
  const std::string dot = scene_dot(store, options);
  const std::string extension = draw::extension_of(file);
  if (extension != ".dot") return render(find_on_path("dot"), dot, file, extension);
  write_text_file(file, dot);
}

void write_picture(Store& store, const DrawOptions& options, const std::filesystem::path& file,
                   const MapWriter& map_writer) {
  const std::string extension = draw::extension_of(file);
  if (extension == ".png") return map_writer(store, options, file);
  if (extension != ".dot" && !is_rendered(extension)) {
    throw DrawError(file.string() + ": a picture is a map (.png) or a graph (.dot, .svg, .pdf); " +
                    "not " + extension_words(extension));
  }
  write_graph(store, options, file);
}

}  // namespace lost3dsg
