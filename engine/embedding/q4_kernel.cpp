// engine/embedding/q4_kernel.cpp: activation rounding, the portable 4-bit kernel, kernel choice.
#include "engine/embedding/q4_kernel.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <Eigen/Core>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "engine/embedding/q4_kernel_avx2.h"

namespace lost3dsg {

QuantisedRows quantise_rows(const float* x, int rows, int inputs) {
  const size_t size = static_cast<size_t>(rows) * inputs;
  const size_t blocks = size / kQ4Block;
  QuantisedRows q{rows, inputs, std::vector<int8_t>(size), std::vector<float>(blocks)};
  int8_t* values = q.values.data();  // a local pointer: int8_t stores could alias the vector's own
  constexpr float kRounder = 12582912.0f;  // 1.5 * 2^23: v + it - it rounds |v| < 2^22, ties even
  for (size_t b = 0; b < blocks; ++b, values += kQ4Block) {
    const Eigen::Map<const Eigen::Array<float, kQ4Block, 1>> block(x + b * kQ4Block);
    const float amax = block.abs().maxCoeff();
    const float inverse = amax > 0 ? 127.0f / amax : 0.0f;
    q.scales[b] = amax / 127.0f;
    const Eigen::Array<float, kQ4Block, 1> rounded = (block * inverse + kRounder) - kRounder;
    for (int i = 0; i < kQ4Block; ++i) values[i] = static_cast<int8_t>(rounded[i]);
  }
  return q;
}

namespace {

// Widens one tile's nibbles to int16 weights (nibble - 8), keeping the file's order: per block
// and input pair, 32 values m = 2 * row + parity.
void expand_tile(const char* tile, int blocks, int16_t* __restrict w) {
  for (int b = 0; b < blocks; ++b, tile += kQ4TileBlockBytes) {
    const auto* bytes = reinterpret_cast<const uint8_t*>(tile + kQ4Tile * sizeof(float));
    for (int pair = 0; pair < kQ4Block / 2; ++pair, bytes += kQ4Tile, w += 2 * kQ4Tile) {
      for (int i = 0; i < kQ4Tile; ++i) {
        w[i] = static_cast<int16_t>((bytes[i] & 0xF) - 8);
        w[i + kQ4Tile] = static_cast<int16_t>((bytes[i] >> 4) - 8);
      }
    }
  }
}

// The activations widened to int16 for pmaddwd, with their scales.
struct WideRows {
  const int16_t* values;  // rows x inputs
  const float* scales;    // rows x inputs / kQ4Block
};

// y[r][0..kQ4Tile) = bias + sum over blocks b of float(int32 dot of block b) * (a_scale * w_scale)
// for kRows consecutive rows: the arithmetic of MatMulNBits, exact up to float rounding.
#if defined(__SSE2__)
// The 16 outputs of one row in four vectors, named so that they stay in registers.
struct Dots {
  __m128i v0, v1, v2, v3;
};
struct Sums {
  __m128 v0, v1, v2, v3;
};

// Lane l of weight vector v holds rows 4v + l for inputs 2p and 2p + 1, so one pmaddwd against the
// broadcast input pair adds both products to each of four rows.
inline void add_input_pair(Dots& d, const int16_t* input_pair, const __m128i* w) {
  int32_t pair;
  std::memcpy(&pair, input_pair, sizeof pair);
  const __m128i inputs = _mm_set1_epi32(pair);
  d.v0 = _mm_add_epi32(d.v0, _mm_madd_epi16(inputs, _mm_load_si128(w)));
  d.v1 = _mm_add_epi32(d.v1, _mm_madd_epi16(inputs, _mm_load_si128(w + 1)));
  d.v2 = _mm_add_epi32(d.v2, _mm_madd_epi16(inputs, _mm_load_si128(w + 2)));
  d.v3 = _mm_add_epi32(d.v3, _mm_madd_epi16(inputs, _mm_load_si128(w + 3)));
}

inline void add_block(Sums& s, const Dots& d, float a_scale, const float* w_scales) {
  const __m128 a = _mm_set1_ps(a_scale);
  const auto add = [&](__m128 sum, __m128i dot, int v) {
    return _mm_add_ps(
        sum, _mm_mul_ps(_mm_cvtepi32_ps(dot), _mm_mul_ps(a, _mm_load_ps(w_scales + 4 * v))));
  };
  s = {add(s.v0, d.v0, 0), add(s.v1, d.v1, 1), add(s.v2, d.v2, 2), add(s.v3, d.v3, 3)};
}

inline void store(const Sums& s, float* y) {
  _mm_storeu_ps(y, s.v0);
  _mm_storeu_ps(y + 4, s.v1);
  _mm_storeu_ps(y + 8, s.v2);
  _mm_storeu_ps(y + 12, s.v3);
}

// Two rows at a time share the weight loads; a third would spill registers (measured slower).
// Out of line: inlined into multiply_q4, GCC spilled the accumulators (measured 24 % slower).
template <int kRows>
[[gnu::noinline]] void multiply_tile(const WideRows& a, int first_row, int blocks, const int16_t* w,
                                     const char* tile, const float* bias, float* y, int y_stride) {
  static_assert(kRows == 1 || kRows == 2);
  const size_t row_inputs = static_cast<size_t>(blocks) * kQ4Block;
  const int16_t* values0 = a.values + first_row * row_inputs;
  const int16_t* values1 = values0 + (kRows - 1) * row_inputs;
  const float* scales0 = a.scales + static_cast<size_t>(first_row) * blocks;
  const float* scales1 = scales0 + (kRows - 1) * blocks;
  const Sums initial = {_mm_loadu_ps(bias), _mm_loadu_ps(bias + 4), _mm_loadu_ps(bias + 8),
                        _mm_loadu_ps(bias + 12)};
  Sums sums0 = initial, sums1 = initial;
  for (int b = 0; b < blocks; ++b, tile += kQ4TileBlockBytes) {
    const __m128i zero = _mm_setzero_si128();
    Dots dots0 = {zero, zero, zero, zero}, dots1 = dots0;
    for (int pair = 0; pair < kQ4Block / 2; ++pair, w += 2 * kQ4Tile) {
      const auto* weights = reinterpret_cast<const __m128i*>(w);
      const int input = b * kQ4Block + 2 * pair;
      add_input_pair(dots0, values0 + input, weights);
      if constexpr (kRows == 2) add_input_pair(dots1, values1 + input, weights);
    }
    const auto* w_scales = reinterpret_cast<const float*>(tile);
    add_block(sums0, dots0, scales0[b], w_scales);
    if constexpr (kRows == 2) add_block(sums1, dots1, scales1[b], w_scales);
  }
  store(sums0, y);
  if constexpr (kRows == 2) store(sums1, y + y_stride);
}
#else
template <int kRows>
void multiply_tile(const WideRows& a, int first_row, int blocks, const int16_t* w, const char* tile,
                   const float* bias, float* y, int y_stride) {
  for (int r = 0; r < kRows; ++r) {
    const int16_t* values = a.values + static_cast<size_t>(first_row + r) * blocks * kQ4Block;
    const float* scales = a.scales + static_cast<size_t>(first_row + r) * blocks;
    for (int j = 0; j < kQ4Tile; ++j) {
      float sum = bias[j];
      for (int b = 0; b < blocks; ++b) {
        const int16_t* block_w = w + static_cast<size_t>(b) * kQ4Block * kQ4Tile;
        int32_t dot = 0;
        for (int i = 0; i < kQ4Block; ++i)
          dot += values[b * kQ4Block + i] * block_w[(i / 2) * 2 * kQ4Tile + 2 * j + i % 2];
        const float w_scale = reinterpret_cast<const float*>(tile + b * kQ4TileBlockBytes)[j];
        sum += static_cast<float>(dot) * (scales[b] * w_scale);
      }
      y[r * y_stride + j] = sum;
    }
  }
}
#endif

void multiply_portable(const QuantisedRows& a, const Q4Matrix& m, float* y) {
  const std::vector<int16_t> wide(a.values.begin(), a.values.end());
  const WideRows rows{wide.data(), a.scales.data()};
  const int blocks = m.inputs / kQ4Block;
  std::vector<int16_t, Eigen::aligned_allocator<int16_t>> w(static_cast<size_t>(m.inputs) *
                                                            kQ4Tile);
  for (int tile = 0; tile < m.outputs / kQ4Tile; ++tile) {
    const char* tile_data = m.tiles + static_cast<size_t>(tile) * blocks * kQ4TileBlockBytes;
    expand_tile(tile_data, blocks, w.data());
    const float* bias = m.bias + tile * kQ4Tile;
    float* out = y + tile * kQ4Tile;
    int r = 0;
    for (; r + 2 <= a.rows; r += 2) {
      multiply_tile<2>(rows, r, blocks, w.data(), tile_data, bias, out + r * m.outputs, m.outputs);
    }
    if (r < a.rows) {
      multiply_tile<1>(rows, r, blocks, w.data(), tile_data, bias, out + r * m.outputs, m.outputs);
    }
  }
}

}  // namespace

bool can_run(Q4Kernel kernel) {
  switch (kernel) {
    case Q4Kernel::kPortable:
      return true;
    case Q4Kernel::kAvx2:
      return cpu_has_avx2();
  }
  return false;
}

Q4Kernel choose_q4_kernel() {
  const char* no_avx2 = std::getenv("LOST3DSG_NO_AVX2");
  const bool refused = no_avx2 != nullptr && *no_avx2 != '\0' && std::string(no_avx2) != "0";
  return !refused && can_run(Q4Kernel::kAvx2) ? Q4Kernel::kAvx2 : Q4Kernel::kPortable;
}

const char* q4_kernel_name(Q4Kernel kernel) {
  return kernel == Q4Kernel::kAvx2 ? "avx2" : "portable";
}

void multiply_q4(Q4Kernel kernel, const QuantisedRows& a, const Q4Matrix& w, float* y) {
  if (a.inputs != w.inputs) {
    throw std::invalid_argument("multiply_q4: activations of " + std::to_string(a.inputs) +
                                " inputs for a matrix of " + std::to_string(w.inputs));
  }
  if (!can_run(kernel)) {
    throw std::invalid_argument(std::string("multiply_q4: this CPU cannot run the ") +
                                q4_kernel_name(kernel) + " kernel");
  }
  if (kernel == Q4Kernel::kAvx2) {
    multiply_avx2(a, w, y);
  } else {
    multiply_portable(a, w, y);
  }
}

}  // namespace lost3dsg
