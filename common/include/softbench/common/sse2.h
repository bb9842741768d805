#pragma once
/// Two doubles in an SSE2 register (x86-64's baseline; a GCC vector extension, no -march), for
/// the hand-paired loops of the lattice fit. Each lane does the IEEE operations written, so a
/// paired loop gives the same bits as the scalar one.
namespace sb::sse2 {

typedef double V2 __attribute__((vector_size(16)));
/// Unaligned (8-byte) load / store of two consecutive doubles.
inline V2 Load2(const double* p) {
  V2 v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline void Store2(double* p, V2 v) { __builtin_memcpy(p, &v, sizeof v); }

}  // namespace sb::sse2
