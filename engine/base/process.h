// engine/base/process.h: our own program's file, other programs run by ours (Graphviz's dot for
// graphs, lost3dsg-images for maps and charts) without a shell, and the files handed to them.
// Contract: a program's standard streams are ours; run_program() waits for it and returns its
// exit status. Errors: std::runtime_error naming the program or file.
// Thread safety: any thread; the programs share our standard streams.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace lost3dsg {

//! The running program's file (read from /proc/self/exe), or empty when it cannot be read.
std::filesystem::path running_program();

//! The executable file `program` in a folder of $PATH, or empty when there is none.
std::string find_on_path(const std::string& program);

//! Runs `program` (a path) with `args` (args[0] is its name) and waits for it: its exit status,
//! or 128 + the signal that ended it. Throws std::runtime_error when it cannot be started.
int run_program(const std::filesystem::path& program, const std::vector<std::string>& args);

//! Writes `text` to `file`; throws std::runtime_error naming the file when it cannot.
void write_text_file(const std::filesystem::path& file, const std::string& text);

//! A text in a new file of the temporary folder, removed with this object.
class TemporaryFile {
 public:
  //! `suffix`: the file name's end, e.g. ".dot". Throws std::runtime_error when it cannot write.
  TemporaryFile(const std::string& text, const std::string& suffix);
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile();
  const std::filesystem::path& path() const { return path_; }

 private:
  void remove();

  std::filesystem::path path_;
};

}  // namespace lost3dsg
