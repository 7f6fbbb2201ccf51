// engine/base/hash.h: FNV-1a, 64-bit: the one hash of the model files' checksums, the word
// table, the word-vector index and the dead letters' identity. Not cryptographic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace lost3dsg {

inline constexpr std::uint64_t kFnv1aOffset = 0xcbf29ce484222325ULL;

//! FNV-1a of `size` bytes at `data`, continuing from `hash` (kFnv1aOffset to start).
inline std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t hash = kFnv1aOffset) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 0x100000001b3ULL;
  return hash;
}

//! FNV-1a of `text`'s bytes.
inline std::uint64_t fnv1a(std::string_view text, std::uint64_t hash = kFnv1aOffset) {
  return fnv1a(text.data(), text.size(), hash);
}

}  // namespace lost3dsg
