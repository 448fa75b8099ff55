#pragma once
namespace bws::estimation {
// Throws bws::Error if this build's kernels need CPU features (AVX2, FMA)
// that the running CPU lacks. Called before any kernel runs.
void require_cpu_features();
// "avx2+fma" or "generic": what the kernels were compiled for.
const char* kernel_isa();
}  // namespace bws::estimation
