/* traj.h - a sampled trajectory: the rows of the --trajectory CSV.
 *
 * Row-major doubles, TRJ_NCOL per row, rows on the fixed output grid
 * t = k dt.  Columns in the order of the CSV (after "model"):
 * t,theta,dtheta,lm1,dlm1,lm2,dlm2,Ft1,Ft2,a1,a2,n1,n2,Fact1,Fact2,Fpe1,Fpe2
 * Units: s, deg, deg/s, cm, cm/s, gt, activation and innervation are 0..1.
 * Owner: whoever called trj_new(); trj_free() accepts NULL. */
#ifndef TRJ_TRAJ_H
#define TRJ_TRAJ_H

#include <stddef.h>

enum {
    TRJ_T, TRJ_THETA, TRJ_DTHETA, TRJ_LM1, TRJ_DLM1, TRJ_LM2, TRJ_DLM2, TRJ_FT1, TRJ_FT2,
    TRJ_A1, TRJ_A2, TRJ_N1, TRJ_N2, TRJ_FACT1, TRJ_FACT2, TRJ_FPE1, TRJ_FPE2, TRJ_NCOL
};

typedef struct trj_traj {
    size_t n;     /* rows in use */
    size_t cap;   /* rows allocated */
    double *data; /* n * TRJ_NCOL */
} trj_traj;

/* Column names, TRJ_NCOL of them. */
extern const char *const trj_columns[TRJ_NCOL];

/* NULL when out of memory. */
trj_traj *trj_new(size_t cap);
void trj_free(trj_traj *t);
/* Row i (no bounds check). */
static inline double *trj_row(const trj_traj *t, size_t i) { return t->data + i * TRJ_NCOL; }
/* Append a zeroed row, growing as needed; NULL when out of memory. */
double *trj_push(trj_traj *t);

#endif
