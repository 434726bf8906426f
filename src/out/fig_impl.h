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

#include <math.h>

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
    /* eye3d, plant-schematic, eye3d-animation (fig_eye.c) */
    struct fig_eye_spec {
        double theta;        /* deg (eye3d without time) */
        double time;         /* s: eye3d at this moment of the runs; NaN: theta */
        double az, el;       /* camera, deg */
        int color;           /* FIG_EYE_COLOR_* */
        int samples;         /* multisampling 0, 2, 4, 8 */
        int inset;           /* position and velocity traces under the eyes */
        int values;          /* plant-schematic: Table 4.1 values beside the elements */
        int strip;           /* eye3d-animation: also <name>-frames/NNN.png */
        int job;             /* run: the job's index; -1: select and model */
        int frames;          /* eye3d-animation: 1..2000 */
        double start, duration; /* s: frame i at start + i duration / frames */
        int frame_ms;        /* how long each frame is shown */
    } eye;
} fig_spec;

enum { FIG_EYE_COLOR_NONE = 0, FIG_EYE_COLOR_ACTIVATION = 1, FIG_EYE_COLOR_FORCE = 2 };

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
    const struct fit_study_run *fit; /* a fit study's fits (fig_fit.c), else NULL */
    struct fig_eye_state *eye; /* fig_eye.c's renderers, made on first use */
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
    X("glissade", fig_opts_runs, 1, fig_check_glissade, fig_draw_glissade)              \
    X("fit-overlay", fig_opts_fit, 0, fig_check_fit, fig_draw_fit_overlay)              \
    X("fit-main-sequence", fig_opts_fit, 0, fig_check_fit, fig_draw_fit_ms)             \
    X("fit-params", fig_opts_fit, 0, fig_check_fit, fig_draw_fit_params)                \
    /* figures 2.1, 2.2 and the saccade in 3-D (fig_eye.c) */                           \
    X("eye3d", fig_opts_eye3d, 1, fig_check_eye3d, fig_draw_eye3d)                      \
    X("plant-schematic", fig_opts_schematic, 0, fig_check_schematic, fig_draw_schematic) \
    X("eye3d-animation", fig_opts_eye3d_anim, 1, fig_check_eye3d_anim, fig_draw_eye3d_anim) \
    X("sobol", fig_opts_gsa, 0, fig_check_sobol, fig_draw_sobol)                        \
    X("sobol-convergence", fig_opts_gsa, 0, fig_check_sobol, fig_draw_sobol_convergence) \
    X("morris", fig_opts_gsa, 0, fig_check_morris, fig_draw_morris)

#define FIG_KIND_PROTO(name, options, traj, check, draw)                               \
    extern const char *const options[];                                                 \
    int check(const vctx *v, fig_spec *sp);                                             \
    int draw(rctx *r, const study_figure *f, const fig_spec *sp);
FIG_KINDS(FIG_KIND_PROTO)
#undef FIG_KIND_PROTO

extern const struct fig_kind fig_kinds[];
extern const size_t fig_nkinds;

/* ---- the eye figures (fig_eye.c) ------------------------------------------------ */

/* Free what fig_eye.c made in r (its renderers and canvases); accepts an r
 * that drew none. */
void fig_eye_release(rctx *r);

/* ---- checking (fig_options.c) ------------------------------------------------ */

/* Check figure f of s (common options, then its kind's check) into sp. */
int fig_parse_spec(const study *s, const study_figure *f, fig_spec *sp, char *err,
                   size_t errlen);
/* Does job j pass the select option sel (NULL: every job)? */
int fig_job_selected(const study *s, const study_opt *sel, const study_job *j);

/* ---- names and looks (fig_common.c) ------------------------------------------ */

/* Axis label of a swept path (nicer words and units) and the factor from
 * the path's unit to the label's (s to ms: 1000). */
void fig_path_label(const char *path, char *out, size_t len, double *factor);
/* The short name of a swept path for a legend entry "A 10". */
const char *fig_path_short(const char *path);
/* Model m's name with a capital ("Complete"). */
void fig_model_title(int m, char *out, size_t len);
/* How many models the mask names. */
int fig_model_count(unsigned mask);
/* Give se model m's look: its palette colour, marker (size msize) and
 * dash, the parts what says (FIG_LOOK_*). */
enum { FIG_LOOK_COLOR = 1, FIG_LOOK_MARKER = 2, FIG_LOOK_DASH = 4, FIG_LOOK_ALL = 7 };
void fig_model_look(rnd_series *se, int m, unsigned what, double msize);

/* ---- runs and files (fig_common.c) ---------------------------------------- */

/* The trajectory of run i, simulated again when the runner kept none (NULL
 * when that fails; said on stderr; the run is left out like a failed one). */
const trj_traj *fig_run_traj(rctx *r, size_t i);
/* The successful runs the figure selects, in run order: *n indices into
 * r->runs, malloc'ed (NULL when out of memory). */
size_t *fig_selected_ok(const rctx *r, const fig_spec *sp, size_t *n);
/* Right end of the time axes: the t_max option, else the run's end. */
double fig_run_tmax(const fig_spec *sp, const trj_traj *t);
/* A figure of rows x cols panels, w x h pixels unless width and height
 * say otherwise (NULL: out of memory). */
rnd_fig *fig_new(const fig_spec *sp, int rows, int cols, int w, int h);
/* Lines of column ycol against xcol of the n runs idx into p: colours by
 * the swept values, legend entries (when labels) by what varies, the
 * models told apart by dash; dash2 (when not solid) for all of them;
 * suffix appended to each label. */
void fig_overlay_lines(rctx *r, const fig_spec *sp, const size_t *idx, size_t n, rnd_panel *p,
                       int xcol, int ycol, rnd_dash dash2, const char *suffix, int labels);
/* Render fig (titled title when not NULL) and write <figdir>/<f->name>.png
 * through ut_out.  0 or FIG_ENOMEM / FIG_ERENDER / FIG_EIO, said in r->err. */
int fig_write_png(rctx *r, const study_figure *f, rnd_fig *fig, const char *title);
/* Write text[0..len-1] (or, text NULL, r->canvas as a PNG with meta) to
 * path through ut_out.  0 or FIG_E*, said in r->err. */
int fig_write_file(rctx *r, const char *path, const char *text, size_t len,
                   const rnd_png_meta *meta);
/* The end of a draw function: fig and tmp freed (both may be NULL), an out
 * of memory said unless r->err already says something; returns rc. */
int fig_draw_done(rctx *r, const study_figure *f, rnd_fig *fig, void *tmp, int rc);

/* The main-sequence references of spec section 11 over [lo, hi] deg of
 * amplitude (fig_metric.c; the fit figures draw them too). */
#define FIG_NREF 200
typedef struct fig_refs {
    double a[FIG_NREF], inch_v[FIG_NREF], exp_lo[FIG_NREF], exp_hi[FIG_NREF];
    double bahill[FIG_NREF], baloh[FIG_NREF], inch_d[FIG_NREF], skew[FIG_NREF];
} fig_refs;
void fig_make_refs(fig_refs *q, double lo, double hi);

/* A growing text buffer for CSVs; oom is set by the first failed growth
 * and later writes do nothing.  Zero-initialize; free(p) when done. */
typedef struct fig_sbuf {
    char *p;
    size_t n, cap;
    int oom;
} fig_sbuf;
void fig_sb_printf(fig_sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A number (%.9g), nothing for NaN or Inf. */
void fig_sb_num(fig_sbuf *b, double v);
/* Write csv as <figdir>/<f->name>.csv (FIG_ENOMEM when csv ran out). */
int fig_write_csv(rctx *r, const study_figure *f, const fig_sbuf *csv);

#define FIG_NAN ((double)NAN)

#pragma GCC diagnostic error "-Wmissing-prototypes"

#endif
