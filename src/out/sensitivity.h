/* sensitivity.h - the analysis of a study with a sobol or morris sweep
 * (issue 13): every run's metrics, by job index, into the indices of
 * src/sens, and out/<name>/sensitivity.csv.  Prefix sen_.
 *
 * The outputs.  y of model m and metric k is y[i] = metric k of job i's run
 * of model m, job i being design row i (study.h), so the analysis depends
 * on the study file and the results only, never on -j, the completion
 * order, shards or resume.  sensitivity.csv holds one block per model (in
 * sim_model_names order, the study's models) and metric (analysis.metrics
 * order), in the columns of sens/csv.h:
 *   Sobol:  model,metric,param,param2,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi,S2,S2_lo,S2_hi
 *   Morris: model,metric,param,mu,mu_star,mu_star_lo,mu_star_hi,sigma
 * param as the study names it (params.M, params.complete.Bpm, input.width_error).
 *
 * A parameter that a model's equations do not contain (M in the reduced
 * model; any params.complete.KEY there) leaves that model's runs the same
 * doubles, so its indices are exactly 0 (sens/sobol.h "Exact zeros", Morris
 * EE = +0).  Bpm is not such a parameter for the reduced model: its globe
 * viscosity is Bg_reduced = Bg + 2 Bpm unless Bg_reduced is set.
 *
 * Missing values.  A base row (a Morris trajectory) is unusable for a model
 * and metric when one of its jobs failed for that model (solver failure,
 * crash, timeout: any status but ok) or the metric is undefined in an ok run
 * (duration, skewness and glissade are NaN when the movement never crossed
 * 20 deg/s or was still moving at t_end: metrics.h).  Either way the row
 * cannot be used, and leaving it out silently would bias the indices: the
 * analysis refuses (SEN_EREFUSED: sensitivity.csv not written, any old one
 * removed, the message counting the rows of each kind) unless
 * analysis.drop_failed is true; then the rows are left out and counted in
 * the notes.
 *
 * Return codes: 0 ok, < 0 SEN_E*, with a one-line message in err. */
#ifndef OUT_SENSITIVITY_H
#define OUT_SENSITIVITY_H

#include <stddef.h>

#include "out/figures.h"
#include "sens/morris.h"
#include "sens/sobol.h"
#include "study/study.h"

enum {
    SEN_OK = 0,
    SEN_ENOMEM = -1,
    SEN_EIO = -2,      /* sensitivity.csv could not be written */
    SEN_EREFUSED = -3, /* unusable rows and drop_failed not set (see above) */
    SEN_EARG = -4,     /* no sensitivity design, or results missing */
    SEN_EANALYSIS = -5 /* src/sens refused (e.g. fewer than 2 usable rows) */
};

/* The analysis of every model x metric of a study.  cell c = mi * nmetrics
 * + k is model model[mi], metric s->sens->metric[k]. */
typedef struct sen_table {
    const study *s;      /* not owned */
    size_t n_base;       /* base rows (trajectories) analysed */
    size_t nmodels;
    int model[SIM_NMODELS];
    size_t nmetrics;
    sens_sobol_result **sobol;   /* nmodels x nmetrics (Sobol), else NULL */
    sens_morris_result **morris; /* nmodels x nmetrics (Morris), else NULL */
    size_t *n_failed;    /* per cell: base rows with a failed run */
    size_t *n_undef;     /* per cell: base rows (ok runs) with the metric undefined */
    int refused;         /* some cell had unusable rows, drop_failed not set */
} sen_table;

/* Analyse the runs (every job x model of the study, in any order; the ones
 * not there count as failed) for s->sens.  n_base: the first n_base base
 * rows of a Sobol design (the convergence prefix, 1..N), 0 for all;
 * bootstrap: resamples (SIZE_MAX: the study's analysis.bootstrap).  On
 * success *out is the caller's (sen_table_free).  With unusable rows and
 * drop_failed not set the table is made all the same, refused = 1 (its
 * indices NaN) and SEN_EREFUSED returned with the message in err; *out is
 * then the caller's too.  Other errors: *out NULL. */
int sen_analyze(const study *s, const fig_run *runs, size_t nruns, size_t n_base, size_t bootstrap,
                sen_table **out, char *err, size_t errlen);
void sen_table_free(sen_table *t); /* NULL ok */

/* Write t as CSV (columns above) to path through ut_write_file. */
int sen_write_csv(const sen_table *t, const char *path, char *err, size_t errlen);

/* The cell of model m and metric index k (sim_metric_table), or -1. */
int sen_cell(const sen_table *t, int model, int metric);

/* What sen_study_outputs did, for the caller's account. */
typedef struct sen_outcome {
    int ran;          /* 1: the study has a sensitivity design and every job a result */
    int refused;      /* 1: SEN_EREFUSED (message printed) */
    double seconds;   /* wall time of the analysis and the write */
} sen_outcome;

/* After a run (or a merge) of s, whose outputs are in outdir: analyse and
 * write outdir/sensitivity.csv; notes (rows dropped, parameters without
 * effect in a model) and a refusal on stderr, unless quiet (a refusal is
 * printed always).  A study without a sensitivity design: nothing, 0.  A
 * partial run (a shard: some job without a result for a model the study
 * runs) writes nothing and returns 0 (merge analyses).  Returns 0,
 * SEN_EREFUSED (message printed, file removed), or another SEN_E* (err). */
int sen_study_outputs(const study *s, const fig_run *runs, size_t nruns, const char *outdir,
                      int quiet, sen_outcome *o, char *err, size_t errlen);

#endif
