/* curves.h - constitutive relations of the muscle and tendon (spec section 3).
 *
 * Pure functions of the parameters (which must have been prm_finalize()d, for
 * G).  Lengths in cm, forces in gt, muscle velocities in cm/s (lengthening
 * positive), stiffness Kt in gt/deg as in the thesis, so that
 * dFt/dt = Kt(Ft) G dlt/dt. */
#ifndef CRV_CURVES_H
#define CRV_CURVES_H

#include "plant/params.h"

/* Force-length (3.3), clamped at 0. */
double crv_fl(const prm_values *p, double lm);
/* dFl/dlm (0 where clamped). */
double crv_dfl(const prm_values *p, double lm);

/* Force-velocity (3.6) in the normalized velocity v = G dlm/dt / Vmax. */
double crv_fv(double v);
/* Normalized velocity of a muscle velocity in cm/s, and back. */
double crv_vnorm(const prm_values *p, double dlm);
double crv_vmuscle(const prm_values *p, double v);
/* Inverse of Fv (5.5): the v with Fv(v) = fv (a real cube root, any sign). */
double crv_fv_inv(double fv);

/* Active force (3.1). */
double crv_fact(const prm_values *p, double a, double lm, double dlm);

/* Passive muscle force (3.17) and its slope f(lm) = dFpe/dlm (5.8), gt/cm. */
double crv_fpe(const prm_values *p, double lm);
double crv_dfpe(const prm_values *p, double lm);

/* Tendon stiffness (3.11), gt/deg, and its derivative dKt/dFt (1/deg). */
double crv_kt(const prm_values *p, double ft);
double crv_dkt(const prm_values *p, double ft);

/* Tendon force from length (3.12) and its inverse (5.15, 5.17).  crv_lt()
 * of a negative force returns lts (the slack tendon carries no force). */
double crv_ft(const prm_values *p, double lt);
double crv_lt(const prm_values *p, double ft);

/* The same curves with their branch given instead of chosen from the
 * argument.  A DAE solver must not see the small jumps that the printed
 * Table 4.1 values leave at ltc/Ftc and lmc (spec section 2): the reduced
 * model holds the branch as state and switches it at a root instead.
 * Tendon: linear = (Ft >= Ftc).  Passive muscle: region 0 below lms,
 * 1 exponential, 2 linear (lm >= lmc). */
int crv_tendon_linear(const prm_values *p, double ft);
int crv_fpe_region(const prm_values *p, double lm);
double crv_lt_branch(const prm_values *p, double ft, int linear);
double crv_kt_branch(const prm_values *p, double ft, int linear);
double crv_fpe_branch(const prm_values *p, double lm, int region);
double crv_dfpe_branch(const prm_values *p, double lm, int region);
/* Derivatives on a given branch, for the reduced model's Jacobian:
 * dKt/dFt (1/deg) and d2Fpe/dlm2 (gt/cm^2).  dlt/dFt on a branch is
 * 1 / (G crv_kt_branch()) on every branch, the slack extension below zero
 * force included. */
double crv_dkt_branch(const prm_values *p, double ft, int linear);
double crv_ddfpe_branch(const prm_values *p, double lm, int region);

#endif
