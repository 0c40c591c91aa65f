/* kernels/shared/cl_prelude.h — first lines of every .cl program: strict
 * IEEE rounding (no contraction into FMA, so that the kernels round exactly
 * like the C++ backends built with -ffp-contract=off) and the precision of
 * this build (-DPRAY_USE_DOUBLE selects double, needs cl_khr_fp64). */
#ifndef PRAY_SHARED_CL_PRELUDE_H
#define PRAY_SHARED_CL_PRELUDE_H
#pragma OPENCL FP_CONTRACT OFF
#ifdef PRAY_USE_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#define PRAY_REAL double
#define PRAY_FN(name) name##_d
#else
#define PRAY_REAL float
#define PRAY_FN(name) name##_f
#endif
#endif
