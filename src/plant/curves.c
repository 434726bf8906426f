/* curves.c - constitutive relations (spec section 3). */
#include "plant/curves.h"

#include <math.h>

double crv_fl(const prm_values *p, double lm)
{
    double x = (lm / p->lopt - 1.0) / p->w;
    double fl = 1.0 - x * x;
    return fl > 0.0 ? fl : 0.0;
}

double crv_dfl(const prm_values *p, double lm)
{
    double x = (lm / p->lopt - 1.0) / p->w;
    if (1.0 - x * x <= 0.0)
        return 0.0;
    return -2.0 * x / (p->w * p->lopt);
}

double crv_fv(double v) { return 1.0 + v * v * v; }

double crv_vnorm(const prm_values *p, double dlm) { return p->G * dlm / p->Vmax; }

double crv_vmuscle(const prm_values *p, double v) { return v * p->Vmax / p->G; }

double crv_fv_inv(double fv) { return cbrt(fv - 1.0); }

double crv_fact(const prm_values *p, double a, double lm, double dlm)
{
    return a * p->Fmax * crv_fl(p, lm) * crv_fv(crv_vnorm(p, dlm));
}

double crv_fpe(const prm_values *p, double lm)
{
    if (lm < p->lms)
        return 0.0;
    if (lm < p->lmc)
        return (p->kml / p->kme) * expm1(p->kme * p->G * (lm - p->lms));
    return p->kpm * p->G * (lm - p->lmc) + p->Fmc;
}

double crv_dfpe(const prm_values *p, double lm)
{
    if (lm < p->lms)
        return 0.0;
    if (lm < p->lmc)
        return p->G * p->kml * exp(p->kme * p->G * (lm - p->lms));
    return p->G * p->kpm;
}

double crv_kt(const prm_values *p, double ft)
{
    /* Below zero the thesis gives nothing; the tendon keeps its minimum
     * stiffness so that the dynamics stay smooth through a (numerical)
     * excursion below zero force. */
    if (ft < 0.0)
        return p->ktl;
    if (ft < p->Ftc)
        return p->kte * ft + p->ktl;
    return p->ks;
}

double crv_dkt(const prm_values *p, double ft)
{
    return (ft >= 0.0 && ft < p->Ftc) ? p->kte : 0.0;
}

double crv_ft(const prm_values *p, double lt)
{
    if (lt < p->lts)
        return 0.0;
    if (lt < p->ltc)
        return (p->ktl / p->kte) * expm1(p->kte * p->G * (lt - p->lts));
    return p->ks * p->G * (lt - p->ltc) + p->Ftc;
}

double crv_lt(const prm_values *p, double ft)
{
    if (ft <= 0.0)
        return p->lts;
    if (ft < p->Ftc)
        return p->lts + log1p(p->kte * ft / p->ktl) / (p->kte * p->G);
    return p->ltc + (ft - p->Ftc) / (p->ks * p->G);
}

int crv_tendon_linear(const prm_values *p, double ft) { return ft >= p->Ftc; }

int crv_fpe_region(const prm_values *p, double lm) { return lm < p->lms ? 0 : lm < p->lmc ? 1 : 2; }

double crv_lt_branch(const prm_values *p, double ft, int linear)
{
    if (linear)
        return p->ltc + (ft - p->Ftc) / (p->ks * p->G);
    double x = p->kte * ft / p->ktl;
    /* below zero force the slack tendon keeps its minimum stiffness */
    return p->lts + (x > 0.0 ? log1p(x) : x) / (p->kte * p->G);
}

double crv_kt_branch(const prm_values *p, double ft, int linear)
{
    if (linear)
        return p->ks;
    return ft > 0.0 ? p->kte * ft + p->ktl : p->ktl;
}

double crv_fpe_branch(const prm_values *p, double lm, int region)
{
    switch (region) {
    case 0: return 0.0;
    case 1: return (p->kml / p->kme) * expm1(p->kme * p->G * (lm - p->lms));
    default: return p->kpm * p->G * (lm - p->lmc) + p->Fmc;
    }
}

double crv_dfpe_branch(const prm_values *p, double lm, int region)
{
    switch (region) {
    case 0: return 0.0;
    case 1: return p->G * p->kml * exp(p->kme * p->G * (lm - p->lms));
    default: return p->G * p->kpm;
    }
}

double crv_dkt_branch(const prm_values *p, double ft, int linear)
{
    return !linear && ft > 0.0 ? p->kte : 0.0;
}

double crv_ddfpe_branch(const prm_values *p, double lm, int region)
{
    return region == 1 ? p->kme * p->G * crv_dfpe_branch(p, lm, 1) : 0.0;
}
