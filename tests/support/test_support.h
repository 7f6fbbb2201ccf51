// tests/support/test_support.h: temporary folders and running commands (the lost3dsg binary
// too, in end-to-end tests), for tests only.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace lost3dsg::testing {

//! A fresh folder under $TMPDIR, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "lost3dsg-test-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

struct CommandResult {
  int status = -1;  //!< exit status; -1 if killed by a signal
  std::string out;
  std::string err;
};

//! Runs `command` with /bin/sh, capturing standard output and standard error.
inline CommandResult run_command(const std::string& command) {
  TempDir dir;
  std::string shell = command + " >" + (dir / "out").string() + " 2>" + (dir / "err").string();
  int raw = std::system(shell.c_str());
  CommandResult result;
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  result.out = read_file(dir / "out");
  result.err = read_file(dir / "err");
  return result;
}

//! Single-quotes a path or argument for /bin/sh.
inline std::string quoted(const std::string& text) {
  std::string result = "'";
  for (char c : text) result += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return result + "'";
}

#ifdef LOST3DSG_BINARY
//! The lost3dsg binary under test (end-to-end tests, tests/*_test.cpp).
inline const std::string& lost3dsg_binary() {
  static const std::string binary = LOST3DSG_BINARY;
  return binary;
}

//! Runs `lost3dsg ARGS` with /bin/sh; `args` is shell text (quote paths with quoted()).
inline CommandResult run_lost3dsg(const std::string& args) {
  return run_command(quoted(lost3dsg_binary()) + " " + args);
}
#endif

}  // namespace lost3dsg::testing
