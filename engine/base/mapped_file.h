// engine/base/mapped_file.h: a read-only memory mapping of a whole file (internal).
// Contract: open() maps the file or throws std::runtime_error naming the file; the bytes stay valid
// and unchanged for the object's lifetime. An empty file maps to an empty view. Thread safety: the
// view is immutable, so any number of threads may read it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string_view>

namespace lost3dsg {

class MappedFile {
 public:
  //! How the caller will read the bytes (a hint to the kernel; no effect on the contract).
  enum class Use {
    random_access,  //!< look-ups here and there (WordNet)
    read_all_now,  //!< read all at once, then look-ups (word vectors): pages are faulted in at open
    stream_once,   //!< read front to back once (a JSON to convert)
  };

  //! Maps `file` read-only.
  static MappedFile open(const std::filesystem::path& file, Use use);

  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  //! The file's bytes; page-aligned, so an offset's alignment is the data's alignment.
  std::string_view bytes() const { return {data_, size_}; }
  const std::filesystem::path& path() const { return path_; }

 private:
  MappedFile(std::filesystem::path path, const char* data, std::size_t size)
      : path_(std::move(path)), data_(data), size_(size) {}
  std::filesystem::path path_;
  const char* data_ = nullptr;  //!< nullptr for an empty file
  std::size_t size_ = 0;
};

}  // namespace lost3dsg
