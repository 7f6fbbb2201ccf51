// engine/embedding/q4_kernel.h: MiniLm's 4-bit matrix product, portable and AVX2, chosen at load.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lost3dsg {

// The 4-bit tile layout of the .lmm file (docs/embeddings.md). One (tile, block) takes
// kQ4TileBlockBytes: the kQ4Tile float scales of the tile's rows, then for each of the
// kQ4Block / 2 input pairs (2p, 2p + 1) kQ4Tile bytes holding the pair's 32 nibbles v[m],
// m = 2 * row + (input - 2p): byte i holds v[i] in its low and v[i + 16] in its high nibble.
// A weight is (nibble - 8) * scale.
constexpr int kQ4Tile = 16;   //!< output rows per tile
constexpr int kQ4Block = 32;  //!< inputs sharing one scale
constexpr size_t kQ4TileBlockBytes = kQ4Tile * sizeof(float) + kQ4Block * kQ4Tile / 2;

//! A linear layer y = W x + bias whose W (`outputs` x `inputs`, both multiples of kQ4Tile and
//! kQ4Block) is stored as outputs / kQ4Tile tiles of inputs / kQ4Block tile-blocks, tile by tile.
struct Q4Matrix {
  const char* tiles = nullptr;  //!< outputs / kQ4Tile * inputs / kQ4Block tile-blocks
  const float* bias = nullptr;  //!< outputs
  int outputs = 0;
  int inputs = 0;
};

//! Activations rounded as onnxruntime's MatMulNBits (accuracy_level 4) rounds them before its
//! integer dot products: per row and block of kQ4Block inputs, value = round(x * 127 / max|x|)
//! (ties to even) and scale = max|x| / 127 (an all-zero block: values and scale 0).
struct QuantisedRows {
  int rows = 0;
  int inputs = 0;              //!< a multiple of kQ4Block
  std::vector<int8_t> values;  //!< rows x inputs, row-major, in [-127, 127]
  std::vector<float> scales;   //!< rows x inputs / kQ4Block
};

//! Rounds `rows` x `inputs` row-major floats (inputs a multiple of kQ4Block, finite values).
QuantisedRows quantise_rows(const float* x, int rows, int inputs);

//! The implementations of multiply_q4. They give bit-identical results: each block's dot product
//! is an exact int32, and the float steps (bias, then per block sum += float(dot) * (a_scale *
//! w_scale)) are the same IEEE operations in the same order (no fused multiply-add).
enum class Q4Kernel {
  kPortable,  //!< SSE2 (the x86-64 baseline), plain C++ elsewhere
  kAvx2,      //!< AVX2 byte multiplies (vpmaddubsw), x86-64 CPUs with AVX2 only
};

//! Whether this build and this CPU can run `kernel` (kPortable: always).
bool can_run(Q4Kernel kernel);

//! kAvx2 if can_run(kAvx2) and the environment variable LOST3DSG_NO_AVX2 is unset, empty or "0";
//! else kPortable. Reads the CPU and the environment at each call (MiniLm::load calls it once).
Q4Kernel choose_q4_kernel();

//! "portable" or "avx2".
const char* q4_kernel_name(Q4Kernel kernel);

//! y (a.rows x w.outputs, row-major) = a W^T + bias, as MatMulNBits computes it. Requires
//! a.inputs == w.inputs; throws std::invalid_argument if they differ or !can_run(kernel).
//! Thread-safe: allocates its own scratch space.
void multiply_q4(Q4Kernel kernel, const QuantisedRows& a, const Q4Matrix& w, float* y);

}  // namespace lost3dsg
