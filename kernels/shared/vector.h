/* kernels/shared/vector.h — the vector types and operations of the lanes
 * (lanes.h), one spelling for OpenCL C and C++.  Owns: pray_vf / pray_vi
 * (PRAY_LANE_WIDTH floats or ints), pray_vm (a mask of as many lanes) and
 * the few operations whose spelling differs between the two languages.  Must
 * not hold any maths of its own.
 *
 * Include (without guard) after defining PRAY_LANE_WIDTH (4, 8 or 16):
 *   OpenCL: kernels/traverse.cl, the width from the host (the device's native
 *     float vector width), OpenCL C's own floatN / intN types, a mask the
 *     intN of a comparison (-1 / 0);
 *   C++: host/render/cpu/ray_lanes.cpp, once per Highway target: with
 *     PRAY_VECTOR_AVX512 thin types over the AVX-512 intrinsics (a mask is a
 *     mask register), else GCC's vector extensions (vector_size; a mask is an
 *     int vector of -1 / 0), with PRAY_VECTOR_AVX2 their gathers, FMA and
 *     mask tests as AVX2 intrinsics, else as element loops.
 * The lanes use only what all of them share: + - * / and the comparisons lane
 * by lane (a comparison is a mask), a scalar operand broadcast, masks combined
 * with & | ^ ~, and a mask & an int vector or int (the value where the mask is
 * set, else 0), besides:
 *
 *   pray_vsel(m, a, b)      a where mask m is set, else b (float or int)
 *   pray_vsplat_f / _i(x)   every lane x
 *   pray_vfma(a, b, c)      a * b + c rounded once (PRAY_FMA, lane by lane)
 *   pray_vgather_f / _i(p, i)  p[i] lane by lane (in OpenCL explicit per-lane
 *                           loads, so that the code is vector code whatever
 *                           the compiler's gather cost model says)
 *   pray_vany / pray_vall(m)   whether a lane / every lane of mask m is set
 *   pray_vas_f / _i(v)      the same bits as the other type
 *   pray_vtrunc_i(v)        float to int, rounded towards zero
 *   pray_vload_f / _i(p), pray_vstore_f / _i(v, p)   W consecutive values of
 *                           the lanes' arrays (aligned to the vector in OpenCL)
 *   pray_vlane0_i(v)        the first lane
 */

#ifdef __OPENCL_VERSION__

#define PRAY_VCAT_(a, b) a##b
#define PRAY_VCAT(a, b) PRAY_VCAT_(a, b)
typedef PRAY_VCAT(float, PRAY_LANE_WIDTH) pray_vf;
typedef PRAY_VCAT(int, PRAY_LANE_WIDTH) pray_vi;
typedef pray_vi pray_vm; /* a mask: -1 / 0 lane by lane */
#define pray_vsel(m, a, b) select((b), (a), (m))
#define pray_vsplat_f(x) ((pray_vf)(x))
#define pray_vsplat_i(x) ((pray_vi)(x))
#define pray_vfma(a, b, c) fma((a), (b), (c))
#define pray_vas_f(v) PRAY_VCAT(as_float, PRAY_LANE_WIDTH)(v)
#define pray_vas_i(v) PRAY_VCAT(as_int, PRAY_LANE_WIDTH)(v)
#define pray_vtrunc_i(v) PRAY_VCAT(convert_int, PRAY_LANE_WIDTH)(v)
/* the lanes' own arrays, aligned to the vector (lanes.h): one vector load
 * or store (PoCL's vloadn / vstoren split them in pieces) */
#define pray_vload_f(p) (*(const pray_vf*)(p))
#define pray_vload_i(p) (*(const pray_vi*)(p))
#define pray_vstore_f(v, p) (*(pray_vf*)(p) = (v))
#define pray_vstore_i(v, p) (*(pray_vi*)(p) = (v))
#define pray_vlane0_i(v) ((v).s0)

#if PRAY_LANE_WIDTH == 4
#define PRAY_VGATHER(T, p, i) ((T)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3]))
#elif PRAY_LANE_WIDTH == 8
#define PRAY_VGATHER(T, p, i)                                                                     \
  ((T)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3], (p)[(i).s4], (p)[(i).s5], (p)[(i).s6], \
       (p)[(i).s7]))
#else
#define PRAY_VGATHER(T, p, i)                                                                     \
  ((T)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3], (p)[(i).s4], (p)[(i).s5], (p)[(i).s6], \
       (p)[(i).s7], (p)[(i).s8], (p)[(i).s9], (p)[(i).sa], (p)[(i).sb], (p)[(i).sc], (p)[(i).sd], \
       (p)[(i).se], (p)[(i).sf]))
#endif
/* any() and all() of a mask by halving reductions: no branch (PoCL's
 * builtins test the lanes one by one) */
inline int pray_vany(pray_vm m) {
#if PRAY_LANE_WIDTH == 16
  const int8 m8 = m.lo | m.hi;
  const int4 m4 = m8.lo | m8.hi;
#elif PRAY_LANE_WIDTH == 8
  const int4 m4 = m.lo | m.hi;
#else
  const int4 m4 = m;
#endif
  const int2 m2 = m4.lo | m4.hi;
  return (m2.x | m2.y) != 0;
}
inline int pray_vall(pray_vm m) {
#if PRAY_LANE_WIDTH == 16
  const int8 m8 = m.lo & m.hi;
  const int4 m4 = m8.lo & m8.hi;
#elif PRAY_LANE_WIDTH == 8
  const int4 m4 = m.lo & m.hi;
#else
  const int4 m4 = m;
#endif
  const int2 m2 = m4.lo & m4.hi;
  return (m2.x & m2.y) != 0;
}
inline pray_vf pray_vgather_f(__global const float* p, pray_vi i) {
  return PRAY_VGATHER(pray_vf, p, i);
}
inline pray_vi pray_vgather_i(__global const int* p, pray_vi i) {
  return PRAY_VGATHER(pray_vi, p, i);
}

#else /* C++ */

#if defined(PRAY_VECTOR_AVX512) && PRAY_LANE_WIDTH == 16
/* AVX-512: thin types over the intrinsics, so that a comparison is a mask
 * register (__mmask16) and a select one masked blend, as with OpenCL's own
 * vectors on that target; the operators are the OpenCL C ones the lanes use
 * (a mask & a value: the value where set, else 0). */
struct pray_vf {
  __m512 v;
};
struct pray_vi {
  __m512i v;
};
struct pray_vm {
  __mmask16 m;
};
PRAY_HOT pray_vf pray_vsplat_f(float x) {
  return {_mm512_set1_ps(x)};
}
PRAY_HOT pray_vi pray_vsplat_i(int32_t x) {
  return {_mm512_set1_epi32(x)};
}
#define PRAY_VF_OP(OP, FN)                             \
  PRAY_HOT pray_vf operator OP(pray_vf a, pray_vf b) { \
    return {FN(a.v, b.v)};                             \
  }                                                    \
  PRAY_HOT pray_vf operator OP(pray_vf a, float b) {   \
    return {FN(a.v, _mm512_set1_ps(b))};               \
  }                                                    \
  PRAY_HOT pray_vf operator OP(float a, pray_vf b) {   \
    return {FN(_mm512_set1_ps(a), b.v)};               \
  }
PRAY_VF_OP(+, _mm512_add_ps)
PRAY_VF_OP(-, _mm512_sub_ps)
PRAY_VF_OP(*, _mm512_mul_ps)
PRAY_VF_OP(/, _mm512_div_ps)
#undef PRAY_VF_OP
PRAY_HOT pray_vf operator-(pray_vf a) {
  return {_mm512_castsi512_ps(
      _mm512_xor_si512(_mm512_castps_si512(a.v), _mm512_set1_epi32(~0x7fffffff)))};
}
#define PRAY_VF_CMP(OP, PRED)                                  \
  PRAY_HOT pray_vm operator OP(pray_vf a, pray_vf b) {         \
    return {_mm512_cmp_ps_mask(a.v, b.v, PRED)};               \
  }                                                            \
  PRAY_HOT pray_vm operator OP(pray_vf a, float b) {           \
    return {_mm512_cmp_ps_mask(a.v, _mm512_set1_ps(b), PRED)}; \
  }
PRAY_VF_CMP(<, _CMP_LT_OQ)
PRAY_VF_CMP(<=, _CMP_LE_OQ)
PRAY_VF_CMP(>, _CMP_GT_OQ)
PRAY_VF_CMP(>=, _CMP_GE_OQ)
PRAY_VF_CMP(==, _CMP_EQ_OQ)
PRAY_VF_CMP(!=, _CMP_NEQ_UQ)
#undef PRAY_VF_CMP
#define PRAY_VI_OP(OP, FN)                             \
  PRAY_HOT pray_vi operator OP(pray_vi a, pray_vi b) { \
    return {FN(a.v, b.v)};                             \
  }                                                    \
  PRAY_HOT pray_vi operator OP(pray_vi a, int32_t b) { \
    return {FN(a.v, _mm512_set1_epi32(b))};            \
  }                                                    \
  PRAY_HOT pray_vi operator OP(int32_t a, pray_vi b) { \
    return {FN(_mm512_set1_epi32(a), b.v)};            \
  }
PRAY_VI_OP(+, _mm512_add_epi32)
PRAY_VI_OP(-, _mm512_sub_epi32)
PRAY_VI_OP(&, _mm512_and_si512)
PRAY_VI_OP(|, _mm512_or_si512)
#undef PRAY_VI_OP
PRAY_HOT pray_vi operator<<(pray_vi a, int b) {
  return {_mm512_slli_epi32(a.v, unsigned(b))};
}
PRAY_HOT pray_vi operator>>(pray_vi a, int b) {
  return {_mm512_srai_epi32(a.v, unsigned(b))};
}
#define PRAY_VI_CMP(OP, PRED)                                        \
  PRAY_HOT pray_vm operator OP(pray_vi a, pray_vi b) {               \
    return {_mm512_cmp_epi32_mask(a.v, b.v, PRED)};                  \
  }                                                                  \
  PRAY_HOT pray_vm operator OP(pray_vi a, int32_t b) {               \
    return {_mm512_cmp_epi32_mask(a.v, _mm512_set1_epi32(b), PRED)}; \
  }
PRAY_VI_CMP(<, _MM_CMPINT_LT)
PRAY_VI_CMP(<=, _MM_CMPINT_LE)
PRAY_VI_CMP(>, _MM_CMPINT_NLE)
PRAY_VI_CMP(>=, _MM_CMPINT_NLT)
PRAY_VI_CMP(==, _MM_CMPINT_EQ)
PRAY_VI_CMP(!=, _MM_CMPINT_NE)
#undef PRAY_VI_CMP
PRAY_HOT pray_vm operator&(pray_vm a, pray_vm b) {
  return {__mmask16(a.m & b.m)};
}
PRAY_HOT pray_vm operator|(pray_vm a, pray_vm b) {
  return {__mmask16(a.m | b.m)};
}
PRAY_HOT pray_vm operator^(pray_vm a, pray_vm b) {
  return {__mmask16(a.m ^ b.m)};
}
PRAY_HOT pray_vm operator~(pray_vm a) {
  return {__mmask16(~a.m)};
}
PRAY_HOT pray_vi operator&(pray_vm a, pray_vi b) {
  return {_mm512_maskz_mov_epi32(a.m, b.v)};
}
PRAY_HOT pray_vi operator&(pray_vm a, int32_t b) {
  return {_mm512_maskz_mov_epi32(a.m, _mm512_set1_epi32(b))};
}
PRAY_HOT pray_vf pray_vsel(pray_vm m, pray_vf a, pray_vf b) {
  return {_mm512_mask_blend_ps(m.m, b.v, a.v)};
}
PRAY_HOT pray_vi pray_vsel(pray_vm m, pray_vi a, pray_vi b) {
  return {_mm512_mask_blend_epi32(m.m, b.v, a.v)};
}
PRAY_HOT pray_vf pray_vas_f(pray_vi v) {
  return {_mm512_castsi512_ps(v.v)};
}
PRAY_HOT pray_vi pray_vas_i(pray_vf v) {
  return {_mm512_castps_si512(v.v)};
}
PRAY_HOT pray_vi pray_vtrunc_i(pray_vf v) {
  return {_mm512_cvttps_epi32(v.v)};
}
PRAY_HOT pray_vf pray_vload_f(const float* p) {
  return {_mm512_loadu_ps(p)};
}
PRAY_HOT pray_vi pray_vload_i(const void* p) {
  return {_mm512_loadu_si512(p)};
}
PRAY_HOT void pray_vstore_f(pray_vf v, float* p) {
  _mm512_storeu_ps(p, v.v);
}
PRAY_HOT void pray_vstore_i(pray_vi v, void* p) {
  _mm512_storeu_si512(p, v.v);
}
PRAY_HOT int32_t pray_vlane0_i(pray_vi v) {
  return _mm_cvtsi128_si32(_mm512_castsi512_si128(v.v));
}
PRAY_HOT pray_vf pray_vfma(pray_vf a, pray_vf b, pray_vf c) {
  return {_mm512_fmadd_ps(a.v, b.v, c.v)};
}
PRAY_HOT pray_vf pray_vgather_f(const float* p, pray_vi i) {
  return {_mm512_i32gather_ps(i.v, p, 4)};
}
PRAY_HOT pray_vi pray_vgather_i(const int32_t* p, pray_vi i) {
  return {_mm512_i32gather_epi32(i.v, p, 4)};
}
PRAY_HOT bool pray_vany(pray_vm m) {
  return m.m != 0;
}
PRAY_HOT bool pray_vall(pray_vm m) {
  return m.m == 0xFFFF;
}

#else
/* GCC's vector extensions: the operators are OpenCL C's, a mask is an int
 * vector of -1 / 0. */
typedef float pray_vf __attribute__((vector_size(4 * PRAY_LANE_WIDTH)));
typedef int32_t pray_vi __attribute__((vector_size(4 * PRAY_LANE_WIDTH)));
typedef pray_vi pray_vm;

PRAY_HOT pray_vf pray_vsel(pray_vm m, pray_vf a, pray_vf b) {
  return m ? a : b;
}
PRAY_HOT pray_vi pray_vsel(pray_vm m, pray_vi a, pray_vi b) {
  return m ? a : b;
}
PRAY_HOT pray_vf pray_vsplat_f(float x) {
  pray_vf v;
  for (int l = 0; l < PRAY_LANE_WIDTH; ++l) v[l] = x;
  return v;
}
PRAY_HOT pray_vi pray_vsplat_i(int32_t x) {
  pray_vi v;
  for (int l = 0; l < PRAY_LANE_WIDTH; ++l) v[l] = x;
  return v;
}
PRAY_HOT pray_vf pray_vas_f(pray_vi v) {
  return (pray_vf)v;
}
PRAY_HOT pray_vi pray_vas_i(pray_vf v) {
  return (pray_vi)v;
}
PRAY_HOT pray_vi pray_vtrunc_i(pray_vf v) {
  return __builtin_convertvector(v, pray_vi);
}
PRAY_HOT pray_vf pray_vload_f(const float* p) {
  pray_vf v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
PRAY_HOT pray_vi pray_vload_i(const void* p) {
  pray_vi v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
PRAY_HOT void pray_vstore_f(pray_vf v, float* p) {
  std::memcpy(p, &v, sizeof v);
}
PRAY_HOT void pray_vstore_i(pray_vi v, void* p) {
  std::memcpy(p, &v, sizeof v);
}
PRAY_HOT int32_t pray_vlane0_i(pray_vi v) {
  return v[0];
}

#if defined(PRAY_VECTOR_AVX2) && PRAY_LANE_WIDTH == 8
PRAY_HOT pray_vf pray_vfma(pray_vf a, pray_vf b, pray_vf c) {
  return _mm256_fmadd_ps(a, b, c);
}
PRAY_HOT pray_vf pray_vgather_f(const float* p, pray_vi i) {
  return _mm256_i32gather_ps(p, (__m256i)i, 4);
}
PRAY_HOT pray_vi pray_vgather_i(const int32_t* p, pray_vi i) {
  return (pray_vi)_mm256_i32gather_epi32(p, (__m256i)i, 4);
}
PRAY_HOT bool pray_vany(pray_vm m) {
  return _mm256_movemask_ps((__m256)m) != 0;
}
PRAY_HOT bool pray_vall(pray_vm m) {
  return _mm256_movemask_ps((__m256)m) == 0xFF;
}
#else
PRAY_HOT pray_vf pray_vfma(pray_vf a, pray_vf b, pray_vf c) {
  pray_vf r;
  for (int l = 0; l < PRAY_LANE_WIDTH; ++l) r[l] = std::fma(a[l], b[l], c[l]);
  return r;
}
PRAY_HOT pray_vf pray_vgather_f(const float* p, pray_vi i) {
  pray_vf r;
  for (int l = 0; l < PRAY_LANE_WIDTH; ++l) r[l] = p[i[l]];
  return r;
}
PRAY_HOT pray_vi pray_vgather_i(const int32_t* p, pray_vi i) {
  pray_vi r;
  for (int l = 0; l < PRAY_LANE_WIDTH; ++l) r[l] = p[i[l]];
  return r;
}
PRAY_HOT bool pray_vany(pray_vm m) {
  int32_t a = 0;
  for (int l = 0; l < PRAY_LANE_WIDTH; ++l) a |= m[l];
  return a != 0;
}
PRAY_HOT bool pray_vall(pray_vm m) {
  int32_t a = -1;
  for (int l = 0; l < PRAY_LANE_WIDTH; ++l) a &= m[l];
  return a != 0;
}
#endif
#endif

#endif /* __OPENCL_VERSION__ */
