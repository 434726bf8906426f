/* fit_study.h - a study's fit: section run (issue 14): the recording read,
 * its saccades found, every saccade x model fitted (or, with shared
 * settings, one subject fit per model), and the tables written.
 *
 * Layer: above src/study (it reads the study) and src/run's public headers,
 * below src/out (whose fit figures read fit_study_run) and src/cli.
 *
 * The fits are jobs of the runner (runner.h, run_tasks; fit_study_tasks()):
 *   per-saccade fits  one job per saccade x model (fits.csv's rows, in
 *                     order), its result one fit_result, recorded in the
 *                     results cache under a key of what it computes: the
 *                     tag "saccade-fit-key/1", key_job() of the base
 *                     settings for that model (engine id, parameters,
 *                     input, time and solver settings), the free settings
 *                     with their bounds, the iteration limit, and the
 *                     window's samples themselves (times, positions, start,
 *                     amplitude, onset: the recording's content as far as
 *                     the fit reads it).  So they run in parallel, resume
 *                     (--resume takes a finished fit's record) and shard
 *                     (--shard I/N, then saccade merge) like sim jobs.
 *   subject fits      one job per model: the whole joint problem (fit_subject.h),
 *                     its saccades evaluated in parallel inside the job
 *                     over the job's share of the workers.  Its result
 *                     (every saccade's row) is larger than a cache record
 *                     and is not recorded: --resume fits it again, and it
 *                     cannot be sharded (the caller refuses --shard).
 *
 * Outputs in the run's new generation (gen.h: written whole, then one
 * rename switches them in; a kill leaves the old set or the new), each
 * through ut_out:
 *   fits.csv    one row per saccade x model, the columns of `saccade fit`
 *               (cli_fit.c's help): saccade,model,status,start_row,end_row,
 *               onset,direction,amplitude,rms,max_error,peak_velocity_data,
 *               peak_velocity_fit,duration_data,duration_fit,iterations,
 *               simulations, then KEY,KEY_se for each fitted setting (a
 *               subject fit: each saccade's own, then the shared ones)
 *   shared.csv  subject fits only: model,key,value,se,lo,hi,status,
 *               saccades,samples,unknowns,rms,iterations,simulations
 *   models.csv  the model comparison: model,fits,samples,rms_mean,aic,
 *               better_rms,better_aic (below)
 *   study.json  name, title, description, notes, kind "fit", source, engine
 *               version, git commit, started, host, the recording, counts,
 *               runner jobs, reused, workers and wall time (for the report)
 * A shard writes fits.csv with its slice's rows, study.json and the
 * manifest; merge writes the whole set.
 *
 * The comparison.  Over the saccades fitted by every model (a finite rms
 * for each), per saccade and model AIC = n ln(SSR / n) + 2 k (n the
 * window's valid samples, SSR = n rms^2, k the saccade's own fitted
 * settings); aic is their sum (+ 2 x the shared settings once, for a
 * subject fit); better_rms and better_aic count the saccades where the
 * model has the lowest rms, the lowest AIC.  With the same settings free
 * in both models k is equal, so per saccade AIC ranks as rms does; the sums
 * weigh the saccades differently (log of the residual).
 *
 * Determinism: a fit depends only on its job (computed in a worker from
 * the memory it inherited), so every table is byte-identical at any number
 * of workers, after --resume and from merged shards (wall time, host and
 * start only in study.json).
 *
 * Return codes: 0, FIT_EDATA/FIT_EARG/FIT_EIO (bad input: err names the
 * file and row or the study key), FIT_ENOMEM. */
#ifndef FIT_FIT_STUDY_H
#define FIT_FIT_STUDY_H

#include <stdio.h>

#include "fit/detect.h"
#include "fit/fit.h"
#include "fit/fit_subject.h"
#include "fit/recording.h"
#include "run/runner.h"
#include "study/study.h"

typedef struct fit_row {
    size_t saccade; /* 0-based */
    int model;
} fit_row;

typedef struct fit_study_run {
    const study *s;           /* not owned */
    fit_recording *rec;
    fit_saccade *sac;
    size_t ns;
    fit_opts fo;              /* the per-saccade free settings */
    fit_opts all;             /* fo's free settings, then the shared: fits.csv's columns */
    fit_free shared[FIT_MAXFREE];
    size_t nshared;
    unsigned models;
    size_t nrows;             /* saccades x models, saccade slowest */
    fit_row *rows;
    fit_result *res;          /* nrows: value[] in the order of all.free */
    fit_subject_result sub[SIM_NMODELS]; /* subject fits */
    double *tbuf, *xbuf;      /* the windows' samples, one part each */
    fit_data *data;           /* ns windows (into tbuf, xbuf) */
    int workers;
    double wall_seconds;
    /* the runner's jobs (fit_study_tasks) */
    size_t njobs;             /* nrows, or a subject fit's models */
    int job_model[SIM_NMODELS]; /* a subject fit: job k's model */
    uint64_t *keys;           /* njobs */
    char (*idbuf)[32];
    const char **ids;         /* njobs, into idbuf */
    run_tasks tasks;
    int inner;                /* a subject fit's workers inside its job */
    size_t nreused;           /* of the run that wrote the tables */
    char started[32];
} fit_study_run;

/* Read s->fit's recording, find its saccades, check the fitted settings.
 * Prints the recording's issues (fit_rec_report_print) to stderr when
 * report is not NULL.  *out owned by the caller (fit_study_free). */
int fit_study_prepare(const study *s, FILE *report, fit_study_run **out, char *err,
                      size_t errlen);

/* The runner's jobs for r (above), run with `jobs` workers (a subject
 * fit's job evaluates its saccades over `jobs` processes of its own).  The tasks' write()
 * puts the results into r->res and r->sub and writes the tables; r owns
 * them, valid while r lives. */
const run_tasks *fit_study_tasks(fit_study_run *r, int jobs);

/* Fit everything in this process and nworkers forked ones (fit_pool.h),
 * without the runner and its files: the same jobs, the same results.
 * Returns 0 (every fit ok or at a bound), 1 (some fit failed: its row says
 * how), FIT_ENOMEM. */
int fit_study_fit(fit_study_run *r, int nworkers);

void fit_study_free(fit_study_run *r);

/* fits.csv of rows[0..n) with results res[] to f (the quick CLI prints it
 * too): cols are the fitted settings, in order. */
void fit_csv_write(FILE *f, const fit_recording *rec, const fit_saccade *sac,
                   const fit_opts *cols, const fit_row *rows, size_t n, const fit_result *res);

/* The model comparison of models.csv for model m: over the saccades every
 * model fitted, *nfit of them, *nsamp samples, mean rms, total AIC, and
 * the saccades where m is best by rms and by AIC.  0 fits: NANs. */
void fit_study_compare(const fit_study_run *r, int m, size_t *nfit, size_t *nsamp,
                       double *rms_mean, double *aic, size_t *better_rms, size_t *better_aic);

#endif
