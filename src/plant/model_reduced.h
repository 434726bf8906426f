/* model_reduced.h - the reduced model's private state (model.h: ctx->state),
 * for model_reduced.c and its tests; nothing else reads it.
 *
 * Branch state per muscle (model_reduced.c explains the branches):
 * active: a > c, the cube-root branch; tlin: linear tendon (Ft >= Ftc);
 * preg: passive-muscle region (0 slack, 1 exponential, 2 linear).  A new
 * state holds active 1, tlin 0, preg 1 until init_branches() sets it from
 * the state vector. */
#ifndef MDL_MODEL_REDUCED_H
#define MDL_MODEL_REDUCED_H

typedef struct mdl_reduced_state {
    int active[2], tlin[2], preg[2];
} mdl_reduced_state;

#endif
