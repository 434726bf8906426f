/* model.c - what the two models share: making a context (model.h). */
#include "plant/model.h"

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
