/* kernels/shared/compat.h — the few spellings that differ between OpenCL C 1.2
 * and C++17, so that every other header in kernels/shared is one source for
 * both compilers.  Owns: address-space qualifiers, inline, the maths builtins.
 * Must not hold any maths of its own.
 *
 * Precision-dependent headers (predicates.h, tf.h, special.h, integrate.h,
 * traverse.h) are "instantiated" by defining PRAY_REAL (float or double) and
 * PRAY_FN(name) (name suffix) before including them; see kernels/shared/math.h.
 */
#ifndef PRAY_SHARED_COMPAT_H
#define PRAY_SHARED_COMPAT_H

#ifdef __OPENCL_VERSION__
#define PRAY_GLOBAL __global
#define PRAY_INLINE inline
/* as on the host (below): PoCL's LLVM does not inline the hot step itself */
#define PRAY_COLD __attribute__((noinline)) inline
#define PRAY_HOT __attribute__((always_inline)) inline
#define PRAY_OUTLINE __attribute__((noinline)) inline
#define PRAY_RESTRICT restrict
/* the loop that follows fully unrolled (a constant trip count) */
#define PRAY_UNROLL _Pragma("unroll")
#define PRAY_FMA(a, b, c) fma((a), (b), (c))
#ifndef PRAY_EXP
#define PRAY_EXP(x) exp(x)
#endif
#define PRAY_EXPM1(x) expm1(x)
#define PRAY_ERFC(x) erfc(x)
#define PRAY_FLOOR(x) floor(x)
#define PRAY_SQRT(x) sqrt(x)
#define PRAY_FABS(x) fabs(x)
#define PRAY_SIGNBIT(x) signbit(x)
#define PRAY_COPYSIGN(x, y) copysign((x), (y))
#define PRAY_ISFINITE(x) isfinite(x)
#define PRAY_FMIN(a, b) fmin((a), (b))
#define PRAY_FMAX(a, b) fmax((a), (b))
#define PRAY_AS_FLOAT(i) as_float(i)
#else
#include <cstring>
#define PRAY_GLOBAL
#define PRAY_INLINE inline
#define PRAY_HOT __attribute__((always_inline)) inline
#define PRAY_RESTRICT __restrict
#ifdef __clang__
#define PRAY_UNROLL _Pragma("unroll")
#else
#define PRAY_UNROLL _Pragma("GCC unroll 4")
#endif
/* rarely taken and large: kept out of the hot loop's code */
#define PRAY_COLD __attribute__((noinline, cold)) inline
/* taken often but not on every step: a call, so the hot loop stays small */
#define PRAY_OUTLINE __attribute__((noinline)) inline
#define PRAY_FMA(a, b, c) std::fma((a), (b), (c))
#define PRAY_EXP(x) std::exp(x)
#define PRAY_EXPM1(x) std::expm1(x)
#define PRAY_ERFC(x) std::erfc(x)
#define PRAY_FLOOR(x) std::floor(x)
#define PRAY_SQRT(x) std::sqrt(x)
#define PRAY_FABS(x) std::fabs(x)
#define PRAY_SIGNBIT(x) std::signbit(x)
#define PRAY_COPYSIGN(x, y) std::copysign((x), (y))
#define PRAY_ISFINITE(x) std::isfinite(x)
#define PRAY_FMIN(a, b) pray_host_fmin((a), (b))
#define PRAY_FMAX(a, b) pray_host_fmax((a), (b))
#define PRAY_AS_FLOAT(i) pray_host_as_float(i)
/* the float whose bits are i (OpenCL's as_float) */
inline float pray_host_as_float(int i) {
  float f;
  std::memcpy(&f, &i, sizeof f);
  return f;
}
/* std::fmin/fmax are out-of-line libm calls (tens of ns in the hot loop);
 * these inline forms keep their NaN rule: a NaN operand yields the other. */
template <class T>
inline T pray_host_fmax(T a, T b) {
  return (a > b || b != b) ? a : b;
}
template <class T>
inline T pray_host_fmin(T a, T b) {
  return (a < b || b != b) ? a : b;
}
#endif

#endif /* PRAY_SHARED_COMPAT_H */
