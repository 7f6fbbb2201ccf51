// engine/embedding/q4_kernel_avx2.cpp: the AVX2 4-bit kernel, compiled for AVX2 function by
// function. The rest of the build stays at the x86-64 baseline: only the functions marked
// [[gnu::target("avx2")]] contain AVX2 instructions, they touch raw pointers and intrinsics only
// (no template of another header is instantiated with AVX2, which the linker could share with
// baseline code), and they run only after cpu_has_avx2() said yes. FMA is not used: fusing the
// scale step would round differently from the portable kernel.
#include "engine/embedding/q4_kernel_avx2.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define LOST3DSG_Q4_AVX2 1
#endif

namespace lost3dsg {

#if defined(LOST3DSG_Q4_AVX2)

bool cpu_has_avx2() {
  __builtin_cpu_init();  // needed if called before libgcc's own constructor ran
  return __builtin_cpu_supports("avx2") != 0;  // libgcc sets it only if the OS saves YMM state
}

namespace {

// The multiply is vpmaddubsw: unsigned bytes (the raw nibbles, 0..15) times signed bytes (the
// int8 activations), adjacent products summed to int16. A block's dot product of weights
// (nibble - 8) is then sum(nibble * x) - 8 * sum(x), exact in int32 as in the portable kernel.
// Within a block no int16 lane can overflow: it sums 16 products of at most 15 * 127.
constexpr int kQuads = kQ4Block / 4;                        // groups of 4 inputs per block
constexpr size_t kExpandedBlockBytes = kQ4Block * kQ4Tile;  // one block of an expanded tile
constexpr size_t kExpandedAlignment = 32;
constexpr int kPrefetchTiles = 2;  // measured: 8 % faster than no prefetch; 1 or 4 do about as well

// Re-orders one tile's nibbles for vpmaddubsw: per block b, quad q (inputs 32b + 4q + k, k < 4)
// and half h (rows 8h + r, r < 8), 32 bytes in which byte 4r + k is that weight's nibble. From the
// file's order (pair p, byte i: row i / 2 (low nibble) or 8 + i / 2 (high), input 2p + i % 2),
// interleaving the 16-bit units of pairs 2q and 2q + 1 gives each row its four inputs.
// Also prefetches the tile-blocks `ahead` bytes further: the tiles come from the mapped file, often
// from memory, and the hardware prefetcher does not ramp up within the few KiB of one tile.
[[gnu::target("avx2")]] void expand_tile(const char* tile, int blocks, uint8_t* w, size_t ahead) {
  const __m128i nibble = _mm_set1_epi8(0x0F);
  for (int b = 0; b < blocks; ++b, tile += kQ4TileBlockBytes) {
    for (size_t line = 0; line < kQ4TileBlockBytes; line += 64) {
      __builtin_prefetch(tile + ahead + line, 0, 3);
    }
    const char* pairs = tile + kQ4Tile * sizeof(float);
    for (int q = 0; q < kQuads; ++q, w += 2 * 2 * 16) {
      const __m128i even = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pairs + 32 * q));
      const __m128i odd = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pairs + 32 * q + 16));
      const __m128i even_low = _mm_and_si128(even, nibble), odd_low = _mm_and_si128(odd, nibble);
      const __m128i even_high = _mm_and_si128(_mm_srli_epi16(even, 4), nibble);
      const __m128i odd_high = _mm_and_si128(_mm_srli_epi16(odd, 4), nibble);
      auto* out = reinterpret_cast<__m128i*>(w);
      _mm_store_si128(out, _mm_unpacklo_epi16(even_low, odd_low));      // rows 0..3
      _mm_store_si128(out + 1, _mm_unpackhi_epi16(even_low, odd_low));  // rows 4..7
      _mm_store_si128(out + 2, _mm_unpacklo_epi16(even_high, odd_high));
      _mm_store_si128(out + 3, _mm_unpackhi_epi16(even_high, odd_high));
    }
  }
}

// The activation rows of one multiply: int8 values, per block their scale and 8 * their sum.
struct ByteRows {
  const int8_t* values;    // rows x inputs
  const float* scales;     // rows x blocks
  const int32_t* offsets;  // rows x blocks
  int inputs;
  int blocks;
};

// y[r][0..kQ4Tile) for kRows consecutive rows, the portable kernel's float steps in its order:
// bias, then per block sum + float(dot) * (a_scale * w_scale). kRows = 3 rows share each weight
// load and keep 6 int16 dot and 6 float sum vectors in registers (measured: faster than 4).
template <int kRows>
[[gnu::target("avx2")]] void multiply_tile(const ByteRows& a, int first_row, const uint8_t* w,
                                           const char* tile, const float* bias, float* y,
                                           int y_stride) {
  const int8_t* values = a.values + static_cast<size_t>(first_row) * a.inputs;
  const size_t first_block = static_cast<size_t>(first_row) * a.blocks;
  __m256 sums[kRows][2];
#pragma GCC unroll 8
  for (int r = 0; r < kRows; ++r) {
    sums[r][0] = _mm256_loadu_ps(bias);
    sums[r][1] = _mm256_loadu_ps(bias + 8);
  }
  const __m256i ones = _mm256_set1_epi16(1);
  for (int b = 0; b < a.blocks; ++b, tile += kQ4TileBlockBytes, w += kExpandedBlockBytes) {
    __m256i dots[kRows][2];
#pragma GCC unroll 8
    for (int r = 0; r < kRows; ++r) dots[r][0] = dots[r][1] = _mm256_setzero_si256();
#pragma GCC unroll 2  // 2 measured fastest; fully unrolled, GCC spills the products to add them
    for (int q = 0; q < kQuads; ++q) {
      const auto* weights = reinterpret_cast<const __m256i*>(w + 64 * q);
      const __m256i low_rows = _mm256_load_si256(weights);
      const __m256i high_rows = _mm256_load_si256(weights + 1);
#pragma GCC unroll 8
      for (int r = 0; r < kRows; ++r) {
        int32_t four;
        std::memcpy(&four, values + static_cast<size_t>(r) * a.inputs + b * kQ4Block + 4 * q,
                    sizeof four);
        const __m256i x = _mm256_set1_epi32(four);
        dots[r][0] = _mm256_add_epi16(_mm256_maddubs_epi16(low_rows, x), dots[r][0]);
        dots[r][1] = _mm256_add_epi16(_mm256_maddubs_epi16(high_rows, x), dots[r][1]);
      }
    }
    const auto* w_scales = reinterpret_cast<const float*>(tile);
    const __m256 w_scales_low = _mm256_loadu_ps(w_scales);
    const __m256 w_scales_high = _mm256_loadu_ps(w_scales + 8);
#pragma GCC unroll 8
    for (int r = 0; r < kRows; ++r) {
      const size_t block = first_block + static_cast<size_t>(r) * a.blocks + b;
      const __m256i offset = _mm256_set1_epi32(a.offsets[block]);
      const __m256 a_scale = _mm256_set1_ps(a.scales[block]);
      const __m256i dot_low = _mm256_sub_epi32(_mm256_madd_epi16(dots[r][0], ones), offset);
      const __m256i dot_high = _mm256_sub_epi32(_mm256_madd_epi16(dots[r][1], ones), offset);
      sums[r][0] = _mm256_add_ps(sums[r][0], _mm256_mul_ps(_mm256_cvtepi32_ps(dot_low),
                                                           _mm256_mul_ps(a_scale, w_scales_low)));
      sums[r][1] = _mm256_add_ps(sums[r][1], _mm256_mul_ps(_mm256_cvtepi32_ps(dot_high),
                                                           _mm256_mul_ps(a_scale, w_scales_high)));
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < kRows; ++r) {
    _mm256_storeu_ps(y + static_cast<size_t>(r) * y_stride, sums[r][0]);
    _mm256_storeu_ps(y + static_cast<size_t>(r) * y_stride + 8, sums[r][1]);
  }
}

}  // namespace

void multiply_avx2(const QuantisedRows& a, const Q4Matrix& m, float* y) {
  const int blocks = m.inputs / kQ4Block;
  std::vector<int32_t> offsets(a.scales.size());
  for (size_t b = 0; b < offsets.size(); ++b) {
    int32_t sum = 0;
    for (int i = 0; i < kQ4Block; ++i) sum += a.values[b * kQ4Block + i];
    offsets[b] = 8 * sum;
  }
  const ByteRows rows{a.values.data(), a.scales.data(), offsets.data(), a.inputs, blocks};
  const size_t expanded_bytes = static_cast<size_t>(blocks) * kExpandedBlockBytes;
  std::vector<uint8_t> storage(expanded_bytes + kExpandedAlignment);
  void* aligned = storage.data();
  size_t space = storage.size();
  auto* w = static_cast<uint8_t*>(std::align(kExpandedAlignment, expanded_bytes, aligned, space));
  constexpr int kRows = 3;
  const int tiles = m.outputs / kQ4Tile;
  for (int tile = 0; tile < tiles; ++tile) {
    const char* tile_data = m.tiles + static_cast<size_t>(tile) * blocks * kQ4TileBlockBytes;
    const int ahead = std::min(kPrefetchTiles, tiles - 1 - tile);
    expand_tile(tile_data, blocks, w, static_cast<size_t>(ahead) * blocks * kQ4TileBlockBytes);
    const float* bias = m.bias + tile * kQ4Tile;
    float* out = y + tile * kQ4Tile;
    int r = 0;
    for (; r + kRows <= a.rows; r += kRows) {
      multiply_tile<kRows>(rows, r, w, tile_data, bias, out + r * m.outputs, m.outputs);
    }
    if (a.rows - r == 2)
      multiply_tile<2>(rows, r, w, tile_data, bias, out + r * m.outputs, m.outputs);
    if (a.rows - r == 1)
      multiply_tile<1>(rows, r, w, tile_data, bias, out + r * m.outputs, m.outputs);
  }
}

#else  // not x86-64: the portable kernel is the only one

bool cpu_has_avx2() { return false; }

void multiply_avx2(const QuantisedRows&, const Q4Matrix&, float*) {
  throw std::logic_error("multiply_avx2: this build has no AVX2 kernel");
}

#endif

}  // namespace lost3dsg
