// engine/draw/scene_drawing.cpp: pictures written to files (scene_drawing.h): the kind of picture
// from the file's extension, checked before the scene is read; a graph rendered by Graphviz's
// `dot`, run without a shell.
#include "engine/draw/scene_drawing.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>

#include "engine/draw/drawn_scene.h"
#include "engine/image/png.h"

extern char** environ;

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

//! The executable file `program` in a folder of $PATH, or empty when there is none.
std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string_view folders = path != nullptr ? path : "";
  while (!folders.empty()) {
    const std::size_t colon = folders.find(':');
    const std::string folder(folders.substr(0, colon));
    folders = colon == std::string_view::npos ? "" : folders.substr(colon + 1);
    std::string candidate = (folder.empty() ? "." : folder) + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

//! Writes `text` to `file`; throws std::runtime_error naming the file when it cannot.
void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error(file.string() + ": cannot write");
}

//! The DOT text in a temporary file, removed with this object.
class TemporaryDot {
 public:
  explicit TemporaryDot(const std::string& dot) {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "lost3dsg-graph-XXXXXX.dot").string();
    const int fd = ::mkstemps(pattern.data(), 4);
    if (fd < 0) throw std::runtime_error(pattern + ": cannot create a temporary file");
    ::close(fd);
    path_ = pattern;
    try {
      write_text(path_, dot);
    } catch (...) {
      remove();  // a constructor that throws runs no destructor
      throw;
    }
  }
  TemporaryDot(const TemporaryDot&) = delete;
  TemporaryDot& operator=(const TemporaryDot&) = delete;
  ~TemporaryDot() { remove(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  void remove() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }

  std::filesystem::path path_;
};

//! Runs `dot -T<format> -o FILE` on the DOT text; its messages go to our standard error.
void render(const std::string& dot_program, const std::string& dot,
            const std::filesystem::path& file, const std::string& extension) {
  const TemporaryDot input(dot);
  const std::string format = "-T" + extension.substr(1);
  std::vector<std::string> args = {"dot", format, "-o", file.string(), input.path().string()};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawn(&pid, dot_program.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw DrawError(file.string() + ": cannot run " + dot_program);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw DrawError(file.string() + ": lost " + dot_program);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw DrawError(file.string() + ": " + dot_program + " " + format + " failed (exit status " +
                    std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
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

void write_map(Store& store, const DrawOptions& options, const std::filesystem::path& file) {
  check_map_file(file);
  const MapImage map = draw_map(store, options);
  image::write_png_rgb8(file, map.rows, map.cols, map.rgb.data(), image::PngCompression::kFast);
}

void write_graph(Store& store, const DrawOptions& options, const std::filesystem::path& file) {
  check_graph_file(file);
  const std::string dot = scene_dot(store, options);
  const std::string extension = draw::extension_of(file);
  if (extension != ".dot") return render(find_on_path("dot"), dot, file, extension);
  write_text(file, dot);
}

void write_picture(Store& store, const DrawOptions& options, const std::filesystem::path& file) {
  const std::string extension = draw::extension_of(file);
  if (extension == ".png") return write_map(store, options, file);
  if (extension != ".dot" && !is_rendered(extension)) {
    throw DrawError(file.string() + ": a picture is a map (.png) or a graph (.dot, .svg, .pdf); " +
                    "not " + extension_words(extension));
  }
  write_graph(store, options, file);
}

}  // namespace lost3dsg
