// Compiled WITHOUT -mavx2/-mfma (see CMakeLists.txt) so that the check itself
// runs on any x86-64 CPU and can report the problem instead of SIGILL.
#include "estimation/cpu_check.hpp"

#include "core/error.hpp"

namespace bws::estimation {

void require_cpu_features() {
#if defined(BWS_ESTIMATION_AVX2)
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2"), fma = __builtin_cpu_supports("fma");
  if (!avx2 || !fma)
    throw Error(std::string("bws_estimation was built with AVX2+FMA kernels (BWS_ESTIMATION_AVX2=ON) but this CPU "
                            "lacks ") +
                (!avx2 ? "avx2" : "fma") + "; rebuild with -DBWS_ESTIMATION_AVX2=OFF");
#endif
}

const char* kernel_isa() {
#if defined(BWS_ESTIMATION_AVX2)
  return "avx2+fma";
#else
  return "generic";
#endif
}

}  // namespace bws::estimation
