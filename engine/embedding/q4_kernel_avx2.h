// engine/embedding/q4_kernel_avx2.h: the AVX2 implementation behind multiply_q4 (module-internal).
#pragma once

#include "engine/embedding/q4_kernel.h"

namespace lost3dsg {

//! Whether this build targets x86-64 and the CPU running it (and its OS) supports AVX2.
bool cpu_has_avx2();

//! multiply_q4(Q4Kernel::kAvx2, a, w, y). Requires cpu_has_avx2() and a.inputs == w.inputs
//! (multiply_q4 checks both); without AVX2 in the build it is never called.
void multiply_avx2(const QuantisedRows& a, const Q4Matrix& w, float* y);

}  // namespace lost3dsg
