#include "softbench/common/cpu_features.h"

namespace sb {

bool CpuHasAvx2() {
  static const bool ok = __builtin_cpu_supports("avx2");
  return ok;
}

bool CpuHasAvx2Fma() {
  static const bool ok = CpuHasAvx2() && __builtin_cpu_supports("fma");
  return ok;
}

}  // namespace sb
