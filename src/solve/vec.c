/* vec.c - serial N_Vector kernels with this project's optimization (vec.h).
 *
 * Each kernel follows SUNDIALS 6.4.1's nvector_serial.c loop for loop,
 * including its special cases: the cases are not only shortcuts, some round
 * differently (c (x + y) is not c x + c y), and bit-identical results are
 * the point.  No kernel may be reassociated: the build has no -ffast-math,
 * and -ffp-contract=off (Makefile) keeps a * b + c from becoming an FMA,
 * which clang would do by default on a machine that has them. */
#include "solve/vec.h"

#include <math.h>
#include <nvector/nvector_serial.h>

#define LEN(v) NV_LENGTH_S(v)
#define DATA(v) NV_DATA_S(v)

/* sqrt as SUNDIALS's SUNRsqrt: 0 for x <= 0 */
static double rsqrt0(double x) { return x <= 0.0 ? 0.0 : sqrt(x); }

static void axpy(double a, N_Vector x, N_Vector y) /* y += a x */
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *yd = DATA(y);
    if (a == 1.0) {
        for (sunindextype i = 0; i < n; i++)
            yd[i] += xd[i];
    } else if (a == -1.0) {
        for (sunindextype i = 0; i < n; i++)
            yd[i] -= xd[i];
    } else {
        for (sunindextype i = 0; i < n; i++)
            yd[i] += a * xd[i];
    }
}

static void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *yd = DATA(y), *zd = DATA(z);
    if (b == 1.0 && z == y) {
        axpy(a, x, y);
        return;
    }
    if (a == 1.0 && z == x) {
        axpy(b, y, x);
        return;
    }
    if (a == 1.0 && b == 1.0) {
        for (sunindextype i = 0; i < n; i++)
            zd[i] = xd[i] + yd[i];
        return;
    }
    int test;
    if ((test = (a == 1.0 && b == -1.0)) || (a == -1.0 && b == 1.0)) {
        double *pd = test ? xd : yd, *md = test ? yd : xd; /* z = p - m */
        for (sunindextype i = 0; i < n; i++)
            zd[i] = pd[i] - md[i];
        return;
    }
    if ((test = (a == 1.0)) || b == 1.0) { /* z = c v1 + v2 */
        double c = test ? b : a, *v1 = test ? yd : xd, *v2 = test ? xd : yd;
        for (sunindextype i = 0; i < n; i++)
            zd[i] = c * v1[i] + v2[i];
        return;
    }
    if ((test = (a == -1.0)) || b == -1.0) { /* z = c v1 - v2 */
        double c = test ? b : a, *v1 = test ? yd : xd, *v2 = test ? xd : yd;
        for (sunindextype i = 0; i < n; i++)
            zd[i] = c * v1[i] - v2[i];
        return;
    }
    if (a == b) {
        for (sunindextype i = 0; i < n; i++)
            zd[i] = a * (xd[i] + yd[i]);
        return;
    }
    if (a == -b) {
        for (sunindextype i = 0; i < n; i++)
            zd[i] = a * (xd[i] - yd[i]);
        return;
    }
    for (sunindextype i = 0; i < n; i++)
        zd[i] = (a * xd[i]) + (b * yd[i]);
}

static void constant(double c, N_Vector z)
{
    sunindextype n = LEN(z);
    double *zd = DATA(z);
    for (sunindextype i = 0; i < n; i++)
        zd[i] = c;
}

static void prod(N_Vector x, N_Vector y, N_Vector z)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *yd = DATA(y), *zd = DATA(z);
    for (sunindextype i = 0; i < n; i++)
        zd[i] = xd[i] * yd[i];
}

static void quotient(N_Vector x, N_Vector y, N_Vector z)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *yd = DATA(y), *zd = DATA(z);
    for (sunindextype i = 0; i < n; i++)
        zd[i] = xd[i] / yd[i];
}

static void scale(double c, N_Vector x, N_Vector z)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *zd = DATA(z);
    if (z == x) {
        for (sunindextype i = 0; i < n; i++)
            xd[i] *= c;
    } else if (c == 1.0) {
        for (sunindextype i = 0; i < n; i++)
            zd[i] = xd[i];
    } else if (c == -1.0) {
        for (sunindextype i = 0; i < n; i++)
            zd[i] = -xd[i];
    } else {
        for (sunindextype i = 0; i < n; i++)
            zd[i] = c * xd[i];
    }
}

static void absolute(N_Vector x, N_Vector z)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *zd = DATA(z);
    for (sunindextype i = 0; i < n; i++)
        zd[i] = fabs(xd[i]);
}

static void inverse(N_Vector x, N_Vector z)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *zd = DATA(z);
    for (sunindextype i = 0; i < n; i++)
        zd[i] = 1.0 / xd[i];
}

static void add_const(N_Vector x, double b, N_Vector z)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *zd = DATA(z);
    for (sunindextype i = 0; i < n; i++)
        zd[i] = xd[i] + b;
}

static double max_norm(N_Vector x)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), max = 0.0;
    for (sunindextype i = 0; i < n; i++)
        if (fabs(xd[i]) > max)
            max = fabs(xd[i]);
    return max;
}

static double wrms_norm(N_Vector x, N_Vector w)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *wd = DATA(w), sum = 0.0;
    for (sunindextype i = 0; i < n; i++) {
        double p = xd[i] * wd[i];
        sum += p * p;
    }
    return rsqrt0(sum / (double)n);
}

static double wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id)
{
    sunindextype n = LEN(x);
    double *xd = DATA(x), *wd = DATA(w), *idd = DATA(id), sum = 0.0;
    for (sunindextype i = 0; i < n; i++)
        if (idd[i] > 0.0) {
            double p = xd[i] * wd[i];
            sum += p * p;
        }
    return rsqrt0(sum / (double)n);
}

static int linear_combination(int nvec, double *c, N_Vector *X, N_Vector z)
{
    if (nvec < 1)
        return -1;
    if (nvec == 1) {
        scale(c[0], X[0], z);
        return 0;
    }
    if (nvec == 2) {
        linear_sum(c[0], X[0], c[1], X[1], z);
        return 0;
    }
    sunindextype n = LEN(z);
    double *zd = DATA(z);
    if (X[0] == z && c[0] == 1.0) {
        for (int k = 1; k < nvec; k++) {
            double *xd = DATA(X[k]);
            for (sunindextype i = 0; i < n; i++)
                zd[i] += c[k] * xd[i];
        }
        return 0;
    }
    if (X[0] == z) {
        for (sunindextype i = 0; i < n; i++)
            zd[i] *= c[0];
    } else {
        double *xd = DATA(X[0]);
        for (sunindextype i = 0; i < n; i++)
            zd[i] = c[0] * xd[i];
    }
    for (int k = 1; k < nvec; k++) {
        double *xd = DATA(X[k]);
        for (sunindextype i = 0; i < n; i++)
            zd[i] += c[k] * xd[i];
    }
    return 0;
}

static int scale_add_multi(int nvec, double *a, N_Vector x, N_Vector *Y, N_Vector *Z)
{
    if (nvec < 1)
        return -1;
    if (nvec == 1) {
        linear_sum(a[0], x, 1.0, Y[0], Z[0]);
        return 0;
    }
    sunindextype n = LEN(x);
    double *xd = DATA(x);
    for (int k = 0; k < nvec; k++) {
        double *yd = DATA(Y[k]), *zd = DATA(Z[k]);
        if (Y == Z)
            for (sunindextype i = 0; i < n; i++)
                yd[i] += a[k] * xd[i];
        else
            for (sunindextype i = 0; i < n; i++)
                zd[i] = a[k] * xd[i] + yd[i];
    }
    return 0;
}

static int scale_vector_array(int nvec, double *c, N_Vector *X, N_Vector *Z)
{
    if (nvec < 1)
        return -1;
    if (nvec == 1) {
        scale(c[0], X[0], Z[0]);
        return 0;
    }
    sunindextype n = LEN(Z[0]);
    for (int k = 0; k < nvec; k++) {
        double *xd = DATA(X[k]), *zd = DATA(Z[k]);
        if (X == Z)
            for (sunindextype i = 0; i < n; i++)
                xd[i] *= c[k];
        else
            for (sunindextype i = 0; i < n; i++)
                zd[i] = c[k] * xd[i];
    }
    return 0;
}

int vec_tune(N_Vector v)
{
    if (!v || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL)
        return -1;
    N_Vector_Ops o = v->ops;
    o->nvlinearsum = linear_sum;
    o->nvconst = constant;
    o->nvprod = prod;
    o->nvdiv = quotient;
    o->nvscale = scale;
    o->nvabs = absolute;
    o->nvinv = inverse;
    o->nvaddconst = add_const;
    o->nvmaxnorm = max_norm;
    o->nvwrmsnorm = wrms_norm;
    o->nvwrmsnormmask = wrms_norm_mask;
    /* the fused kernels only where they are enabled (NULL: CVODE and IDA
     * fall back to the standard ones, which are tuned above) */
    if (o->nvlinearcombination)
        o->nvlinearcombination = linear_combination;
    if (o->nvscaleaddmulti)
        o->nvscaleaddmulti = scale_add_multi;
    if (o->nvscalevectorarray)
        o->nvscalevectorarray = scale_vector_array;
    return 0;
}
