/* figures.h - the figure kinds of a study: simulation results into PNGs.
 *
 * A study's outputs.figures lists figures; each has a kind, a name (the file
 * <figdir>/<name>.png) and options.  This module checks the kinds and their
 * options before any job runs (fig_validate), tells the runner whether it
 * must keep trajectories (fig_needs_trajectories), and after the jobs draws
 * every figure (fig_render_study).
 *
 * ---- the figure kinds and their options ----------------------------------
 *
 * Options common to the kinds that draw runs (every kind but curves):
 *   select: {PATH: VALUE | [VALUES], ...}   keep the jobs whose swept value of
 *            PATH (a swept path of the study) equals VALUE (numbers compared
 *            to 1e-9 relative, words as text) or one of VALUES; default all
 *   model:  complete | reduced | both | [complete, reduced]; default the
 *           study's models (a model the study does not run is an error)
 *   width, height: canvas size in pixels (16..8000); default per kind
 *   scale:  font and line scale (> 0); default automatic
 *   t_max:  right end of the time axes, s (> 0); default the run's end
 *
 *   trajectory   theta vs t            one panel, every selected run
 *   velocity     dtheta vs t           overlaid, legend keyed by the swept
 *   phase        dtheta vs theta       values that differ between the
 *   force        Ft1, Ft2 vs t         runs and by model (complete solid,
 *   activation   n1, n2, a1, a2 vs t   reduced dashed)
 *   overlay      y: one trajectory column (theta, dtheta, lm1, dlm1, lm2,
 *                dlm2, Ft1, Ft2, a1, a2, n1, n2, Fact1, Fact2, Fpe1, Fpe2)
 *   four-panel   figures 6.1-6.3: position vs time, phase portrait, tendon
 *                forces (agonist, antagonist), innervation and activation;
 *                select and model must leave exactly ONE run
 *   metric       y: METRIC or [METRICS] (peak_velocity, t_peak, duration,
 *                amplitude, final_position, overshoot, glissade, skewness,
 *                peak_force_ag, peak_force_ant, min_force_ant, pulse_width),
 *                one panel each; x: a swept path (required); one line per
 *                model; reference: main-sequence | none (main-sequence needs
 *                x: input.amplitude and draws spec section 11 for
 *                peak_velocity, duration and skewness).  Times in ms.
 *   sensitivity  x: a swept path (required, its values > 0); y: metrics
 *                (default [peak_velocity, duration, overshoot]); panels of
 *                d ln(metric) / d ln(x) by centred differences over the
 *                sweep (one-sided at the ends), one line per model; also
 *                writes <figdir>/<name>.csv: model,metric,x,value,coefficient
 *   curves       which: force-length | force-velocity | tendon | passive
 *                (figures 3.1, 3.2, 3.4, 3.5) from the parameters of the
 *                study's first job; no runs needed
 *   glissade     figure 6.4: two panels, theta vs t of the runs with a
 *                pulse-width error (input.width_error != 0 or both errors 0)
 *                and of those with a pulse-height error; writes
 *                <figdir>/<name>.csv: kind,error,peak_velocity,amplitude,
 *                final_position,glissade,overshoot (errors in ms and %)
 *   eye3d        figure 2.1 in 3-D: theta (deg, +-50), or time (s) with the
 *                runs (select/model or run: JOB_ID, 1..4 side by side) at
 *                that moment; color: activation | force | none; inset;
 *                azimuth, elevation, samples (README "Figures 2.1, 2.2")
 *   plant-schematic  figure 2.2; values: true prints Table 4.1
 *   eye3d-animation  eye3d over the runs: frames, start, duration, fps or
 *                slowdown, strip; writes <figdir>/<name>.webp (and with
 *                strip <name>-frames/NNN.png)
 *
 * Failed runs (status != SIM_OK) are left out of trajectory plots and are
 * gaps in metric plots.  A run without a kept trajectory is simulated again
 * here (sim_run) when a figure needs it.
 *
 * Return codes: 0 ok, < 0 error (FIG_E*); err receives one line.  Option
 * errors have the study parser's form FILE:LINE:COL: key 'KEY': MESSAGE. */
#ifndef FIG_FIGURES_H
#define FIG_FIGURES_H

#include <stddef.h>

#include "render/figure.h"
#include "job/sim.h"
#include "study/study.h"
#include "plant/traj.h"

enum {
    FIG_OK = 0,
    FIG_EOPTION = -1, /* unknown kind or option, bad value, empty selection */
    FIG_ENOMEM = -2,
    FIG_ERENDER = -3, /* the renderer failed (context, GL, PNG) */
    FIG_EIO = -4,     /* a PNG or CSV could not be written (errno kept) */
    FIG_ESIM = -5     /* re-simulating a run for its trajectory failed */
};

/* One job x model, as the runner keeps it.  Nothing here is owned by the
 * figure module; everything must live until fig_render_study returns. */
typedef struct fig_run {
    const study_job *job;  /* its id, cfg, swept_text, swept_value */
    int model;             /* SIM_COMPLETE or SIM_REDUCED */
    const sim_result *res; /* never NULL */
    const trj_traj *traj;  /* NULL when not kept */
} fig_run;

/* Check every figure's kind and options against the study (swept paths,
 * models, selections that match at least one job).  Returns 0 or
 * FIG_EOPTION with the first problem in err. */
int fig_validate(const study *s, char *err, size_t errlen);

/* 1 when some figure draws trajectories (so the runner should keep them),
 * else 0. */
int fig_needs_trajectories(const study *s);

/* Draw every figure of s into figdir (which must exist), one rnd_ctx for
 * all of them.  Goes on after a failed figure and returns the first error
 * (its message in err), 0 when all were written. */
int fig_render_study(const study *s, const fig_run *runs, size_t nruns, const char *figdir,
                     char *err, size_t errlen);

/* The same with a context the caller owns (tests; a worker that draws
 * several studies). */
int fig_render_study_ctx(rnd_ctx *ctx, const study *s, const fig_run *runs, size_t nruns,
                         const char *figdir, char *err, size_t errlen);

/* The figures of a fit study (fig_fit.c: kinds fit-overlay,
 * fit-main-sequence, fit-params) from its fitted run into figdir. */
struct fit_study_run;
int fig_render_fit(const study *s, const struct fit_study_run *fit, const char *figdir,
                   char *err, size_t errlen);

/* The figure kinds are the rows of one table (fig_impl.h); fig_kind_find()
 * gives the row of a kind name, NULL for a name that is no kind (so
 * fig_validate refuses it).  fig_kind_name(i) is the name of row i, NULL
 * past the last, for listing the kinds. */
typedef struct fig_kind fig_kind;
const fig_kind *fig_kind_find(const char *name);
const char *fig_kind_name(size_t i);

#endif
