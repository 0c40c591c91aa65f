/* kernels/shared/math.h — one instantiation of the precision-dependent maths.
 * Include (without guard) after defining PRAY_REAL (float | double) and
 * PRAY_FN(name) (a suffix per precision), once per precision:
 *   OpenCL: the kernels/ .cl files, with -DPRAY_USE_DOUBLE for double programs;
 *   C++:    host/util/kernel_math.h, float and double side by side.
 */
/* The order is the dependency order. */
/* clang-format off */
#include "predicates.h"
#include "tf.h"
#include "special.h"
#include "integrate.h"
#include "lens.h"
#include "traverse.h"
/* clang-format on */
