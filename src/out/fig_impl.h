/* fig_impl.h - what the figure module's files share; nothing outside
 * src/out/fig*.c and tests/unit_figures.c includes it.
 *
 * A figure kind is one row of fig_kinds[] (figures.c): its name, the
 * options it accepts, whether it draws trajectories, a check of its options
 * against the study (run before any job, fig_validate) and a draw function
 * (after the jobs, fig_render_study).  Adding a kind is adding a row and
 * those two functions; nothing dispatches on kinds anywhere else. */
#ifndef FIG_IMPL_H
#define FIG_IMPL_H

#include "out/figures.h"

typedef sim_metric_info metric_info;

/* Where option errors go. */
typedef struct vctx {
    const study *s;
    const study_figure *f;
    char *err;
    size_t errlen;
} vctx;

/* Everything a figure's options say, checked. */
typedef struct fig_spec {
    const struct fig_kind *kind;
    const study_opt *select;
    unsigned models;
    double width, height, scale, t_max;
    int ycol;                           /* overlay */
    const metric_info *y[SIM_NMETRICS]; /* metric, sensitivity */
    size_t ny;
    int xaxis;         /* metric, sensitivity: swept index */
    int reference;     /* metric: main-sequence */
    const char *which; /* curves */
} fig_spec;

/* One fig_render_study call. */
typedef struct rctx {
    rnd_ctx *ctx;
    const study *s;
    const fig_run *runs;
    size_t nruns;
    const trj_traj **traj; /* per run: kept or re-simulated */
    trj_traj **own;        /* the re-simulated ones, freed at the end */
    const char *figdir;
    char *err;
    size_t errlen;
    rnd_canvas canvas; /* every figure is rendered here, then encoded */
} rctx;

struct fig_kind {
    const char *name;
    const char *const *options; /* NULL-terminated; title is the parser's */
    int needs_trajectories;
    /* The kind's options after the common ones (width, height, scale,
     * t_max): fill sp, or FIG_EOPTION with the message in v->err. */
    int (*check)(const vctx *v, fig_spec *sp);
    /* Draw f into r->figdir; < 0 with the message in r->err. */
    int (*draw)(rctx *r, const study_figure *f, const fig_spec *sp);
};

/* ---- the figure kinds ------------------------------------------------------
 * One row per kind: X(name, options, needs trajectories, check, draw).  The
 * rows become fig_kinds[] (figures.c) and the prototypes of the check and
 * draw functions named here; a kind is a row and its functions.  In the
 * fig*.c files a function with no prototype is a build error, so a draw
 * function missing from the table cannot go unnoticed (unit_figures.c
 * checks the rows). */
#define FIG_KINDS(X)                                                                    \
    X("trajectory", fig_opts_runs, 1, fig_check_runs, fig_draw_trajectory)              \
    X("velocity", fig_opts_runs, 1, fig_check_runs, fig_draw_velocity)                  \
    X("phase", fig_opts_runs, 1, fig_check_runs, fig_draw_phase)                        \
    X("force", fig_opts_runs, 1, fig_check_runs, fig_draw_force)                        \
    X("activation", fig_opts_runs, 1, fig_check_runs, fig_draw_activation)              \
    X("overlay", fig_opts_overlay, 1, fig_check_overlay, fig_draw_overlay)              \
    X("four-panel", fig_opts_runs, 1, fig_check_four, fig_draw_four)                    \
    X("metric", fig_opts_metric, 0, fig_check_metric, fig_draw_metric)                  \
    X("sensitivity", fig_opts_sens, 0, fig_check_sens, fig_draw_sens)                   \
    X("curves", fig_opts_curves, 0, fig_check_curves, fig_draw_curves)                  \
    X("glissade", fig_opts_runs, 1, fig_check_glissade, fig_draw_glissade)

#define FIG_KIND_PROTO(name, options, traj, check, draw)                               \
    extern const char *const options[];                                                 \
    int check(const vctx *v, fig_spec *sp);                                             \
    int draw(rctx *r, const study_figure *f, const fig_spec *sp);
FIG_KINDS(FIG_KIND_PROTO)
#undef FIG_KIND_PROTO

extern const struct fig_kind fig_kinds[];
extern const size_t fig_nkinds;

#pragma GCC diagnostic error "-Wmissing-prototypes"

#endif
