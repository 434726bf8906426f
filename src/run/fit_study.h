/* fit_study.h - a study's fit: section run (issue 14): the recording read,
 * its saccades found, every saccade x model fitted (or, with shared
 * settings, one subject fit per model), and the tables written.
 *
 * Layer: above src/study (it reads the study) and src/run's public headers,
 * below src/out (whose fit figures read fit_study_run) and src/cli.
 *
 * Outputs in DIR (out/<name>/), each through ut_out (a temporary name, then
 * renamed: nothing half-written):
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
 *   study.json  name, title, description, notes, the recording, counts,
 *               workers and wall time (for the report)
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
 * Determinism: the fits are tasks of fit_pool.h, so every table is
 * byte-identical at any number of workers (wall time only in study.json).
 * Not runner jobs: no --resume, no --shard (cli refuses them for a fit
 * study).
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
} fit_study_run;

/* Read s->fit's recording, find its saccades, check the fitted settings.
 * Prints the recording's issues (fit_rec_report_print) to stderr when
 * report is not NULL.  *out owned by the caller (fit_study_free). */
int fit_study_prepare(const study *s, FILE *report, fit_study_run **out, char *err,
                      size_t errlen);

/* Fit everything over nworkers processes.  Returns 0 (every fit ok or at a
 * bound), 1 (some fit failed: its row says how), FIT_ENOMEM. */
int fit_study_fit(fit_study_run *r, int nworkers);

/* The tables above into dir (which exists). */
int fit_study_write(const fit_study_run *r, const char *dir, char *err, size_t errlen);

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
