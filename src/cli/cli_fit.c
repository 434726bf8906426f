/* cli_fit.c - the fit subcommand: fit every saccade of one recording with
 * the defaults and print fits.csv to standard output (issue 14, item 7). */
#include "cli/cli.h"

#include "fit/detect.h"
#include "fit/fit.h"
#include "fit/fit_pool.h"
#include "run/fit_study.h"
#include "fit/recording.h"
#include "job/sim.h"
#include "out/figures.h"
#include "run/runner.h"
#include "util/util.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static const char fit_help[] =
    "usage: saccade fit DATA.csv [--time COL | --rate HZ] [--time-unit s|ms] --x COL\n"
    "                    [--unit deg|px --screen WPX,WCM --distance CM]\n"
    "                    [--labels COL=VALUE] [--threshold DEG_PER_S]\n"
    "                    [--model complete|reduced|both] [--free KEY,KEY,...]\n"
    "                    [--set KEY=VALUE]... [-j N]\n"
    "\n"
    "Fit the pulse-step controller (and any other setting) of each model to every\n"
    "saccade of an eye-tracker recording, and print fits.csv to standard output.\n"
    "\n"
    "  DATA.csv            header line of column names; comma, semicolon or tab\n"
    "  --time COL          the time column (else --rate: samples 1/HZ apart)\n"
    "  --rate HZ           sampling rate, for a file without a time column\n"
    "  --time-unit s|ms    unit of the time column (default s)\n"
    "  --x COL             the horizontal position column (required)\n"
    "  --unit deg|px       position unit (default deg); px needs --screen and\n"
    "                      --distance: angle = atan(offset from the screen\n"
    "                      centre in cm / distance)\n"
    "  --screen WPX,WCM    screen width in pixels and in cm\n"
    "  --distance CM       viewing distance in cm\n"
    "  --labels COL=VALUE  saccades are the runs of rows where COL = VALUE (e.g.\n"
    "                      lab=2); without it they are detected by velocity\n"
    "  --threshold DEG_PER_S  the detector's velocity threshold (default 30)\n"
    "  --model M           complete, reduced or both (default both)\n"
    "  --free KEY,...      the settings fitted (default input.pulse_ag,\n"
    "                      input.pulse_width,input.amplitude,input.pulse_onset);\n"
    "                      KEY=LO:HI gives bounds (input.pulse_ag above 1 only\n"
    "                      when its bounds say so, e.g. input.pulse_ag=0.05:3)\n"
    "  --set KEY=VALUE     fix a setting (repeatable; as saccade simulate --set);\n"
    "                      for a free params.* key it is the initial value\n"
    "  -j N                fit in N worker processes (output identical at any N)\n"
    "\n"
    "Windows: from 20 ms before each saccade's onset to 80 ms after its end (cut\n"
    "at the neighbouring saccades); the model starts at rest at the recorded\n"
    "start position (input.start); leftward saccades are fitted mirrored.\n"
    "\n"
    "Columns of fits.csv: saccade,model,status,start_row,end_row,onset,direction,\n"
    "amplitude,rms,max_error,peak_velocity_data,peak_velocity_fit,duration_data,\n"
    "duration_fit,iterations,simulations, then KEY,KEY_se for each free setting.\n"
    "saccade counts from 1; start_row and end_row are the window's data rows\n"
    "(the first row after the header is 0); onset in s from the file's first\n"
    "sample; KEY values in the model's frame (input.pulse_onset in s from the\n"
    "window's start).  status: ok, bound, no-convergence, solver-failed,\n"
    "too-short.\n"
    "\n"
    "Exit status: 0 every fit ok or at a bound, 1 some fit failed (its row says\n"
    "how), 2 bad arguments or input (the message names the file, row or option;\n"
    "nothing is printed to standard output).\n";

static int number_arg(const char *opt, const char *text, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(text, &end);
    if (!*text || *end || errno == ERANGE || !isfinite(*v)) {
        cli_error("fit: %s needs a number, got '%s'", opt, text);
        return 2;
    }
    return 0;
}

/* One fit of the quick form: row i of the table. */
typedef struct quick {
    const fit_opts *o;
    const fit_row *rows;
    const fit_data *data;
} quick;

static void quick_task(size_t i, void *out, void *ctx)
{
    const quick *q = ctx;
    fit_result *r = out;
    if (fit_one(q->o, q->rows[i].model, &q->data[q->rows[i].saccade], r) < 0)
        r->status = FIT_S_SOLVER;
}

int cli_fit(int argc, char **argv)
{
    fit_rec_opts ro;
    fit_det_opts dop;
    fit_opts fo;
    fit_rec_opts_defaults(&ro);
    fit_det_opts_defaults(&dop);
    fit_opts_defaults(&fo);
    const char *data = NULL, *unit = "deg", *screen = NULL, *labels = NULL, *model = "both";
    const char *free_list = NULL;
    double distance = NAN;
    long nworkers = 1;
    char label_col[128] = "";
    char err[512];
    int rc = 2;
    fit_recording *rec = NULL;
    fit_saccade *sac = NULL;
    fit_row *jobs = NULL;
    fit_result *res = NULL;
    fit_data *win = NULL;
    double *tb = NULL, *xb = NULL;
    unsigned char *done = NULL;
    char *out = NULL;
    size_t outlen = 0;
    FILE *mem = NULL;

    for (int i = 1; i < argc; i++) {
        const char *v = NULL;
        int k = 0;
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(fit_help, stdout);
            return 0;
        }
#define OPT(name) ((k = cli_opt(argc, argv, &i, name, "fit: ", &v)) != 0)
        if (OPT("--time")) {
            if (v) ro.time_col = v;
        } else if (OPT("--rate")) {
            if (v && number_arg("--rate", v, &ro.rate))
                return 2;
            if (v && !(ro.rate > 0)) {
                cli_error("fit: --rate must be > 0, got %s", v);
                return 2;
            }
        } else if (OPT("--time-unit")) {
            if (v && strcmp(v, "s") && strcmp(v, "ms")) {
                cli_error("fit: --time-unit must be s or ms, got '%s'", v);
                return 2;
            }
            if (v) ro.time_ms = !strcmp(v, "ms");
        } else if (OPT("--x")) {
            if (v) ro.x_col = v;
        } else if (OPT("--unit")) {
            if (v) unit = v;
        } else if (OPT("--screen")) {
            if (v) screen = v;
        } else if (OPT("--distance")) {
            if (v && number_arg("--distance", v, &distance))
                return 2;
        } else if (OPT("--labels")) {
            if (v) labels = v;
        } else if (OPT("--threshold")) {
            if (v && number_arg("--threshold", v, &dop.threshold))
                return 2;
            if (v && !(dop.threshold > 0)) {
                cli_error("fit: --threshold must be > 0 deg/s, got %s", v);
                return 2;
            }
        } else if (OPT("--model")) {
            if (v) model = v;
        } else if (OPT("--free")) {
            if (v) free_list = v;
        } else if (OPT("--set")) {
            if (v && cli_apply_set(&fo.base, v, "fit: "))
                return 2;
        } else if (OPT("-j")) {
            double j;
            if (v && (number_arg("-j", v, &j) || j < 1 || j > 256 || j != floor(j))) {
                cli_error("fit: -j needs a whole number in [1, 256], got '%s'", v);
                return 2;
            }
            if (v) nworkers = (long)j;
        } else if (a[0] == '-' && a[1]) {
            cli_error("fit: unknown option '%s' (see saccade fit --help)", a);
            return 2;
        } else if (!data) {
            data = a;
        } else {
            cli_error("fit: one recording at a time, got '%s' and '%s'", data, a);
            return 2;
        }
        if (k < 0)
            return 2; /* the missing value is said */
#undef OPT
    }
    if (!data) {
        cli_error("fit: no recording given (see saccade fit --help)");
        return 2;
    }
    if (!ro.x_col) {
        cli_error("fit: --x COL is required (the horizontal position column)");
        return 2;
    }
    if (ro.time_col && ro.rate > 0) {
        cli_error("fit: --time and --rate exclude each other");
        return 2;
    }
    if (!ro.time_col && !(ro.rate > 0)) {
        cli_error("fit: --time COL or --rate HZ is required");
        return 2;
    }
    if (!strcmp(unit, "px")) {
        ro.unit_px = 1;
        char *end;
        if (!screen || (ro.width_px = strtod(screen, &end), *end != ',') ||
            (ro.width_cm = strtod(end + 1, &end), *end) || !(ro.width_px > 0) ||
            !(ro.width_cm > 0)) {
            cli_error("fit: --unit px needs --screen WPX,WCM (two numbers > 0)%s%s",
                      screen ? ", got " : "", screen ? screen : "");
            return 2;
        }
        if (!(distance > 0)) {
            cli_error("fit: --unit px needs --distance CM > 0");
            return 2;
        }
        ro.distance_cm = distance;
    } else if (strcmp(unit, "deg")) {
        cli_error("fit: --unit must be deg or px, got '%s'", unit);
        return 2;
    } else if (screen || !isnan(distance)) {
        cli_error("fit: --screen and --distance go with --unit px");
        return 2;
    }
    if (labels) {
        const char *eq = strrchr(labels, '=');
        size_t n = eq ? (size_t)(eq - labels) : 0;
        if (!eq || !n || n >= sizeof label_col || number_arg("--labels VALUE", eq + 1,
                                                             &dop.label_value)) {
            cli_error("fit: --labels needs COL=VALUE (e.g. lab=2), got '%s'", labels);
            return 2;
        }
        memcpy(label_col, labels, n);
        label_col[n] = '\0';
        ro.label_col = label_col;
        dop.use_labels = 1;
    }
    unsigned models;
    if (!strcmp(model, "both"))
        models = SIM_MASK(SIM_COMPLETE) | SIM_MASK(SIM_REDUCED);
    else if (!strcmp(model, "complete"))
        models = SIM_MASK(SIM_COMPLETE);
    else if (!strcmp(model, "reduced"))
        models = SIM_MASK(SIM_REDUCED);
    else {
        cli_error("fit: --model must be complete, reduced or both, got '%s'", model);
        return 2;
    }
    if (free_list && fit_free_parse(&fo, free_list, err, sizeof err) != FIT_OK) {
        cli_error("fit: --free: %s", err);
        return 2;
    }
    if (sim_config_finalize(&fo.base, err, sizeof err) != SIM_OK) {
        cli_error("fit: --set: %s", err);
        return 2;
    }

    if (fit_rec_read(data, &ro, &rec, err, sizeof err) != FIT_OK) {
        cli_error("fit: %s", err);
        goto out;
    }
    if (rec->report.nissues)
        fit_rec_report_print(stderr, rec);
    size_t ns;
    if (fit_detect(rec, &dop, &sac, &ns, err, sizeof err) != FIT_OK) {
        cli_error("fit: %s", err);
        goto out;
    }
    size_t njobs = 0, total = 0;
    for (size_t q = 0; q < ns; q++)
        total += sac[q].last - sac[q].first + 1;
    if (!(jobs = malloc(2 * ns * sizeof *jobs)) || !(res = calloc(2 * ns, sizeof *res)) ||
        !(win = calloc(ns, sizeof *win)) || !(tb = malloc(total * sizeof *tb)) ||
        !(xb = malloc(total * sizeof *xb)) || !(done = malloc(2 * ns)))
        goto nomem;
    for (size_t q = 0, at = 0; q < ns; q++) {
        win[q] = fit_window(rec, &sac[q], tb + at, xb + at);
        at += sac[q].last - sac[q].first + 1;
    }
    for (size_t q = 0; q < ns; q++)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (models & SIM_MASK(m))
                jobs[njobs++] = (fit_row){q, m};
    quick qk = {&fo, jobs, win};
    if (fit_pool_run(njobs, sizeof *res, quick_task, &qk, (size_t)nworkers, res, done) != 0) {
        cli_error("fit: cannot start %ld workers: %s", nworkers, strerror(errno));
        goto out;
    }
    int failed = 0;
    for (size_t i = 0; i < njobs; i++) {
        const fit_saccade *q = &sac[jobs[i].saccade];
        fit_result *r = &res[i];
        if (!done[i]) {
            memset(r, 0, sizeof *r);
            r->status = FIT_S_SOLVER;
            for (size_t k = 0; k < FIT_MAXFREE; k++)
                r->value[k] = r->se[k] = NAN;
            r->rms = r->max_error = r->peak_velocity = r->duration = NAN;
            snprintf(r->message, sizeof r->message, "the worker process died");
        }
        if (r->status != FIT_S_OK && r->status != FIT_S_BOUND) {
            failed = 1;
            fprintf(stderr, "saccade: fit: saccade %zu (rows %ld-%ld), %s model: %s: %s\n",
                    jobs[i].saccade + 1, rec->row[q->onset], rec->row[q->end],
                    sim_model_names[jobs[i].model], fit_status_names[r->status], r->message);
        }
    }

    /* the whole table in memory, then out at once */
    if (!(mem = open_memstream(&out, &outlen)))
        goto nomem;
    fit_csv_write(mem, rec, sac, &fo, jobs, njobs, res);
    if (fclose(mem) != 0) {
        mem = NULL;
        goto nomem;
    }
    mem = NULL;
    if (fwrite(out, 1, outlen, stdout) != outlen || fflush(stdout) != 0) {
        cli_error("fit: writing standard output: %s", strerror(errno));
        rc = 1;
        goto out;
    }
    rc = failed ? 1 : 0;
    goto out;
nomem:
    cli_error("fit: out of memory");
    rc = 1;
out:
    if (mem)
        fclose(mem);
    free(out);
    free(res);
    free(jobs);
    free(win);
    free(tb);
    free(xb);
    free(done);
    free(sac);
    fit_rec_free(rec);
    return rc;
}

/* ---- a study's fit: section (saccade run STUDY with fit:) ------------------- */

/* run_figure_fn: the fit figures of the study into the new generation's
 * figures/ (the tables were written just before, so fr holds every fit). */
static int draw_fit_figures(const study *s, const run_results *res, const char *setdir,
                            void *data, char *err, size_t errlen)
{
    char figdir[4300];
    (void)res;
    if (s->nfigures == 0)
        return 0;
    snprintf(figdir, sizeof figdir, "%s/figures", setdir);
    return fig_render_fit(s, data, figdir, err, errlen) != 0 ? -1 : 0;
}

int cli_fit_prepare(const study *s, run_options *o, int timeout_given, fit_study_run **fr)
{
    char err[1024];
    *fr = NULL;
    if (fit_study_prepare(s, stderr, fr, err, sizeof err) != 0) {
        fprintf(stderr, "saccade: %s\n", err);
        return 2;
    }
    fit_study_run *r = *fr;
    if (r->nshared && (o->shard.count || o->nseed)) {
        cli_error("%s: a subject fit is one joint problem per model (fit.shared): it is not "
                  "sharded; run it whole (--no-shard inside a Slurm array)", s->name);
        fit_study_free(r);
        *fr = NULL;
        return 2;
    }
    /* a subject fit is one long job per model: no timeout unless asked */
    if (r->nshared && !timeout_given)
        o->job_timeout = 1e9;
    o->tasks = fit_study_tasks(r, o->jobs);
    o->keep_trajectories = 0;
    if (!o->shard.count) { /* a shard's figures would be of a part: merge draws them */
        o->figures = draw_fit_figures;
        o->figures_data = r;
    }
    return 0;
}

int cli_fit_account(const study *s, const run_options *o, const fit_study_run *r,
                    const run_results *res, int rc, const char *err, const char *who)
{
    if (res && o->resume && (!o->quiet || res->nrejected))
        cli_error("%s: resume: %zu job%s reused, %zu recomputed, %zu record%s rejected (damaged), "
                  "%zu not of this study%s", s->name, res->nreused, res->nreused == 1 ? "" : "s",
                  res->nwant - res->nreused, res->nrejected, res->nrejected == 1 ? "" : "s",
                  res->nstale, r->nshared ? " (a subject fit is fitted again)" : "");
    if (rc == RUN_EINTERRUPTED) {
        cli_error("%s%s: %s", who, s->name, err);
        return 128 + (res && res->signal ? res->signal : SIGINT);
    }
    if (rc < 0) {
        cli_error("%s%s", who, err);
        return 2;
    }
    if (res->signal)
        cli_error("%s: signal %d (%s) came as the outputs were being switched into place; they "
                  "are complete, in %s/", s->name, res->signal, strsignal(res->signal),
                  res->outdir);
    size_t shown = 0, bad = 0, rows = 0;
    long sims = 0;
    for (size_t i = 0; i < r->nrows; i++) {
        const fit_result *x = &r->res[i];
        size_t job = r->nshared ? 0 : i;
        for (size_t j = 0; r->nshared && j < r->njobs; j++)
            if (r->job_model[j] == r->rows[i].model)
                job = j;
        if (!res->jobs[job].done)
            continue; /* another shard's */
        rows++;
        sims += x->simulations;
        if (x->status == FIT_S_OK || x->status == FIT_S_BOUND)
            continue;
        bad++;
        if (shown++ < 10)
            cli_error("%s: saccade %zu %s: %s: %s", s->name, r->rows[i].saccade + 1,
                      sim_model_names[r->rows[i].model], fit_status_names[x->status], x->message);
    }
    if (!o->quiet) {
        char part[96] = "";
        if (o->shard.count)
            snprintf(part, sizeof part, " shard %d of %d: %zu of %zu fits,", o->shard.index,
                     o->shard.count, rows, r->nrows);
        size_t nm = r->ns ? r->nrows / r->ns : 0;
        char pool[32] = ""; /* merge computes nothing: no pool to name */
        if (!o->nseed)
            snprintf(pool, sizeof pool, " (-j %d)", res->workers);
        fprintf(stderr, "saccade: %s:%s %zu saccade%s x %zu model%s%s, %zu job%s, %zu fitted, "
                        "%zu failed, %ld simulations, %.2f s wall%s; %s/\n",
                s->name, part, r->ns, r->ns == 1 ? "" : "s", nm, nm == 1 ? "" : "s",
                r->nshared ? " (subject fit)" : "", res->nwant, res->nwant == 1 ? "" : "s",
                rows - bad, bad, sims, res->wall_seconds, pool, res->outdir);
    }
    return rc == RUN_OK ? 0 : 1;
}
