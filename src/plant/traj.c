/* traj.c - sampled trajectories. */
#include "plant/traj.h"

#include <stdlib.h>
#include <string.h>

const char *const trj_columns[TRJ_NCOL] = {"t",   "theta", "dtheta", "lm1",   "dlm1",  "lm2",
                                           "dlm2", "Ft1",  "Ft2",    "a1",    "a2",    "n1",
                                           "n2",  "Fact1", "Fact2",  "Fpe1",  "Fpe2"};

trj_traj *trj_new(size_t cap)
{
    trj_traj *t = calloc(1, sizeof *t);
    if (!t)
        return NULL;
    if (cap < 16)
        cap = 16;
    t->data = malloc(cap * TRJ_NCOL * sizeof(double));
    if (!t->data) {
        free(t);
        return NULL;
    }
    t->cap = cap;
    return t;
}

void trj_free(trj_traj *t)
{
    if (!t)
        return;
    free(t->data);
    free(t);
}

double *trj_push(trj_traj *t)
{
    if (t->n == t->cap) {
        size_t cap = t->cap * 2;
        double *d = realloc(t->data, cap * TRJ_NCOL * sizeof(double));
        if (!d)
            return NULL;
        t->data = d;
        t->cap = cap;
    }
    double *row = t->data + t->n * TRJ_NCOL;
    memset(row, 0, TRJ_NCOL * sizeof(double));
    t->n++;
    return row;
}
