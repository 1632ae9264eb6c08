/* fastvec.c — optimized serial vector kernels (see fastvec.h). */
#include "engine/fastvec.h"

#include <math.h>

#define LEN(v) NV_LENGTH_S(v)
#define DAT(v) NV_DATA_S(v)
/* The engine's state length (engine/impact.h, CP_NSTATE): the hottest
 * kernels take a fixed-length path for it that the compiler unrolls. Any
 * other length takes the general loops. */
#define FV_N6 6

static void fv_linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
    const sunrealtype *xd = DAT(x), *yd = DAT(y);
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        zd[i] = a * xd[i] + b * yd[i];
}

static void fv_const(sunrealtype c, N_Vector z)
{
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(z); i < n; i++)
        zd[i] = c;
}

static void fv_prod(N_Vector x, N_Vector y, N_Vector z)
{
    const sunrealtype *xd = DAT(x), *yd = DAT(y);
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        zd[i] = xd[i] * yd[i];
}

static void fv_div(N_Vector x, N_Vector y, N_Vector z)
{
    const sunrealtype *xd = DAT(x), *yd = DAT(y);
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        zd[i] = xd[i] / yd[i];
}

static void fv_scale(sunrealtype c, N_Vector x, N_Vector z)
{
    const sunrealtype *xd = DAT(x);
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        zd[i] = c * xd[i];
}

static void fv_abs(N_Vector x, N_Vector z)
{
    const sunrealtype *xd = DAT(x);
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        zd[i] = fabs(xd[i]);
}

static void fv_inv(N_Vector x, N_Vector z)
{
    const sunrealtype *xd = DAT(x);
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        zd[i] = 1.0 / xd[i];
}

static void fv_addconst(N_Vector x, sunrealtype b, N_Vector z)
{
    const sunrealtype *xd = DAT(x);
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        zd[i] = xd[i] + b;
}

static sunrealtype fv_dotprod(N_Vector x, N_Vector y)
{
    const sunrealtype *xd = DAT(x), *yd = DAT(y);
    sunrealtype s = 0.0;
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        s += xd[i] * yd[i];
    return s;
}

static sunrealtype fv_maxnorm(N_Vector x)
{
    const sunrealtype *xd = DAT(x);
    sunrealtype m = 0.0;
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        if (fabs(xd[i]) > m)
            m = fabs(xd[i]);
    return m;
}

static sunrealtype fv_wsqrsum(N_Vector x, N_Vector w)
{
    const sunrealtype *xd = DAT(x), *wd = DAT(w);
    sunrealtype s = 0.0;
    for (sunindextype i = 0, n = LEN(x); i < n; i++) {
        sunrealtype p = xd[i] * wd[i];
        s += p * p;
    }
    return s;
}

static sunrealtype fv_wrmsnorm(N_Vector x, N_Vector w)
{
    return sqrt(fv_wsqrsum(x, w) / (sunrealtype)LEN(x));
}

static sunrealtype fv_min(N_Vector x)
{
    const sunrealtype *xd = DAT(x);
    sunrealtype m = xd[0];
    for (sunindextype i = 1, n = LEN(x); i < n; i++)
        if (xd[i] < m)
            m = xd[i];
    return m;
}

static void fv_compare(sunrealtype c, N_Vector x, N_Vector z)
{
    const sunrealtype *xd = DAT(x);
    sunrealtype *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        zd[i] = fabs(xd[i]) >= c ? 1.0 : 0.0;
}

static sunbooleantype fv_invtest(N_Vector x, N_Vector z)
{
    const sunrealtype *xd = DAT(x);
    sunrealtype *zd = DAT(z);
    sunbooleantype ok = SUNTRUE;
    for (sunindextype i = 0, n = LEN(x); i < n; i++) {
        if (xd[i] == 0.0)
            ok = SUNFALSE;
        else
            zd[i] = 1.0 / xd[i];
    }
    return ok;
}

/* z = sum_j c[j] x[j]; z may alias x[0] (SUNDIALS allows it). Each
 * element is summed in a register and stored once: accumulating into z[i]
 * makes every term wait for the previous store. Reading all x[j][i] before
 * writing z[i] keeps the aliasing safe. Every element adds its terms in the
 * order j = 0, 1, ..., whichever path runs, so the paths agree bit for bit. */
#define FV_MAXV 16
static int fv_linearcombination(int nv, sunrealtype *c, N_Vector *x, N_Vector z)
{
    sunindextype n = LEN(z);
    sunrealtype *zd = DAT(z);
    if (n == FV_N6) {
        /* the engine's state length: six accumulators that stay in
         * registers across the whole combination (the hot kernel of every
         * Runge-Kutta stage and of the dense output) */
        sunrealtype a0 = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0, a4 = 0.0, a5 = 0.0;
        for (int j = 0; j < nv; j++) {
            const sunrealtype *p = DAT(x[j]);
            sunrealtype cj = c[j];
            a0 += cj * p[0];
            a1 += cj * p[1];
            a2 += cj * p[2];
            a3 += cj * p[3];
            a4 += cj * p[4];
            a5 += cj * p[5];
        }
        zd[0] = a0;
        zd[1] = a1;
        zd[2] = a2;
        zd[3] = a3;
        zd[4] = a4;
        zd[5] = a5;
        return 0;
    }
    if (nv > FV_MAXV) {
        const sunrealtype *x0 = DAT(x[0]);
        for (sunindextype i = 0; i < n; i++)
            zd[i] = c[0] * x0[i];
        for (int j = 1; j < nv; j++) {
            const sunrealtype *xj = DAT(x[j]);
            for (sunindextype i = 0; i < n; i++)
                zd[i] += c[j] * xj[i];
        }
        return 0;
    }
    const sunrealtype *xp[FV_MAXV];
    for (int j = 0; j < nv; j++)
        xp[j] = DAT(x[j]);
    for (sunindextype i = 0; i < n; i++) {
        sunrealtype acc = 0.0;
        for (int j = 0; j < nv; j++)
            acc += c[j] * xp[j][i];
        zd[i] = acc;
    }
    return 0;
}

/* z[j] = a[j] x + y[j] */
static int fv_scaleaddmulti(int nv, sunrealtype *a, N_Vector x, N_Vector *y, N_Vector *z)
{
    sunindextype n = LEN(x);
    const sunrealtype *xd = DAT(x);
    for (int j = 0; j < nv; j++) {
        const sunrealtype *yd = DAT(y[j]);
        sunrealtype *zd = DAT(z[j]);
        for (sunindextype i = 0; i < n; i++)
            zd[i] = a[j] * xd[i] + yd[i];
    }
    return 0;
}

void cp_fastvec_attach(N_Vector v)
{
    N_Vector_Ops o = v->ops;
    o->nvlinearsum = fv_linearsum;
    o->nvconst = fv_const;
    o->nvprod = fv_prod;
    o->nvdiv = fv_div;
    o->nvscale = fv_scale;
    o->nvabs = fv_abs;
    o->nvinv = fv_inv;
    o->nvaddconst = fv_addconst;
    o->nvdotprod = fv_dotprod;
    o->nvdotprodlocal = fv_dotprod;
    o->nvmaxnorm = fv_maxnorm;
    o->nvmaxnormlocal = fv_maxnorm;
    o->nvwrmsnorm = fv_wrmsnorm;
    o->nvwsqrsumlocal = fv_wsqrsum;
    o->nvmin = fv_min;
    o->nvminlocal = fv_min;
    o->nvcompare = fv_compare;
    o->nvinvtest = fv_invtest;
    o->nvinvtestlocal = fv_invtest;
    o->nvlinearcombination = fv_linearcombination;
    o->nvscaleaddmulti = fv_scaleaddmulti;
}
