/* model.c - what the two models share: making a context (model.h). */
#include "plant/model.h"
#include "plant/traj.h"

#include <stddef.h>

int mdl_ctx_init(mdl_ctx *ctx, const mdl_model *m, const prm_values *p, const inp_pulse *u)
{
    *ctx = (mdl_ctx){p, u, 0.0, NULL};
    if (m->state_new && !(ctx->state = m->state_new()))
        return -1;
    return 0;
}

void mdl_ctx_release(mdl_ctx *ctx, const mdl_model *m)
{
    if (m->state_free)
        m->state_free(ctx->state);
    ctx->state = NULL;
}

void mdl_row_common(const mdl_ctx *ctx, double t, const double *y, const int *idx, double *row)
{
    row[TRJ_T] = t;
    row[TRJ_THETA] = y[0];
    row[TRJ_DTHETA] = y[1];
    row[TRJ_FT1] = y[idx[0]];
    row[TRJ_FT2] = y[idx[1]];
    row[TRJ_A1] = y[idx[2]];
    row[TRJ_A2] = y[idx[3]];
    row[TRJ_N1] = inp_n(ctx->u, 0, t);
    row[TRJ_N2] = inp_n(ctx->u, 1, t);
}
