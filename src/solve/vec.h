/* vec.h - the serial N_Vector kernels CVODE and IDA spend their time in,
 * compiled with this project's flags.
 *
 * Debian's SUNDIALS 6.4.1 is built without optimization: SUNDIALS before 7.0
 * set no CMAKE_BUILD_TYPE by default, so its code is -O0 (every loop
 * variable lives on the stack; see README, Speed).  The solvers reach the
 * vector kernels through each vector's ops table, which the N_Vector API
 * lets a user fill, so vec_tune() puts optimized builds (-O3, Makefile) of
 * the hot serial kernels there.  They are the same loops in the same order,
 * with the same special cases (a == 1, b == -1, z == x, ...), so every
 * number they produce is bit-identical to the library's (a NaN may come out
 * with the other sign; tests/unit_vec.c compares each kernel and whole
 * runs).  Clones (the solvers' work vectors) inherit the ops.
 *
 * vec_tune() takes a serial vector (N_VNew_Serial) and returns 0, or -1 for
 * any other kind, which it leaves alone.  Call it after
 * N_VEnableFusedOps_Serial(), which would put the library's fused kernels
 * back. */
#ifndef VEC_VEC_H
#define VEC_VEC_H

#include <sundials/sundials_nvector.h>

int vec_tune(N_Vector v);

#endif
