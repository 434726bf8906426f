/* cli_fit.c - the fit subcommand: fit every saccade of one recording with
 * the defaults and print fits.csv to standard output (issue 14, item 7). */
#include "cli/cli.h"

#include "fit/detect.h"
#include "fit/fit.h"
#include "fit/recording.h"
#include "job/sim.h"

#include <errno.h>
#include <math.h>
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

/* "--opt VALUE" or "--opt=VALUE": the value, NULL when argv[*i] is not opt,
 * and *missing set when the value is absent. */
static const char *value_of(int argc, char **argv, int *i, const char *opt, int *missing)
{
    size_t len = strlen(opt);
    if (strncmp(argv[*i], opt, len) != 0)
        return NULL;
    if (argv[*i][len] == '=')
        return argv[*i] + len + 1;
    if (argv[*i][len] != '\0')
        return NULL;
    if (*i + 1 >= argc) {
        *missing = 1;
        return NULL;
    }
    return argv[++*i];
}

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

/* --set KEY=VALUE: a dotted path by sim_set(), a bare key on both models. */
static int apply_setting(sim_config *c, const char *assign)
{
    char err[256], path[128];
    const char *eq = strchr(assign, '=');
    if (!eq) {
        cli_error("fit: --set needs KEY=VALUE, got '%s'", assign);
        return 2;
    }
    size_t n = (size_t)(eq - assign);
    if (n >= sizeof path) {
        cli_error("fit: --set: key too long in '%s'", assign);
        return 2;
    }
    memcpy(path, assign, n);
    path[n] = '\0';
    if (memchr(path, '.', n)) {
        if (sim_set(c, path, eq + 1, err, sizeof err) != SIM_OK) {
            cli_error("fit: --set: %s", err);
            return 2;
        }
        return 0;
    }
    for (int m = 0; m < SIM_NMODELS; m++)
        if (prm_set_assignment(&c->prm[m], assign, err, sizeof err) != PRM_OK) {
            cli_error("fit: --set: %s", err);
            return 2;
        }
    return 0;
}

/* One fit: saccade s, model m; its result travels over the worker's pipe. */
typedef struct job {
    size_t s;
    int model;
} job;

typedef struct msg {
    size_t index;
    fit_result r;
} msg;

static void fit_job(const fit_opts *o, const fit_recording *rec, const fit_saccade *q, int model,
                    double *t, double *x, fit_result *r)
{
    fit_data d = fit_window(rec, q, t, x);
    if (fit_one(o, model, &d, r) < 0)
        r->status = FIT_S_SOLVER;
}

/* Fit jobs[w], jobs[w + nw], ... (worker w of nw) into res[]; in a child,
 * each result goes to fd instead. */
static void run_jobs(const fit_opts *o, const fit_recording *rec, const fit_saccade *sac,
                     const job *jobs, size_t njobs, size_t w, size_t nw, int fd, fit_result *res)
{
    double *t = malloc(rec->n * sizeof *t), *x = malloc(rec->n * sizeof *x);
    for (size_t i = w; i < njobs; i += nw) {
        msg m;
        memset(&m, 0, sizeof m);
        m.index = i;
        if (!t || !x) {
            m.r.status = FIT_S_SOLVER;
            snprintf(m.r.message, sizeof m.r.message, "out of memory");
        } else {
            fit_job(o, rec, &sac[jobs[i].s], jobs[i].model, t, x, &m.r);
        }
        if (fd < 0) {
            res[i] = m.r;
        } else {
            const char *p = (const char *)&m;
            size_t left = sizeof m;
            while (left) {
                ssize_t k = write(fd, p, left);
                if (k < 0 && errno == EINTR)
                    continue;
                if (k <= 0)
                    _exit(3);
                p += k;
                left -= (size_t)k;
            }
        }
    }
    free(t);
    free(x);
}

/* Fork nw workers; each reports over its own pipe, read in worker order
 * (a worker blocked on a full pipe waits only for the parent). */
static int run_parallel(const fit_opts *o, const fit_recording *rec, const fit_saccade *sac,
                        const job *jobs, size_t njobs, size_t nw, fit_result *res)
{
    unsigned char *got = calloc(njobs, 1);
    int *fds = malloc(nw * sizeof *fds);
    pid_t *pids = malloc(nw * sizeof *pids);
    size_t started = 0;
    int rc = -1;
    if (!got || !fds || !pids)
        goto out;
    /* all workers first, so that they run side by side */
    for (; started < nw; started++) {
        int fd[2];
        if (pipe(fd) != 0)
            goto out;
        fflush(NULL);
        pid_t pid = fork();
        if (pid < 0) {
            close(fd[0]);
            close(fd[1]);
            goto out;
        }
        if (pid == 0) {
            close(fd[0]);
            for (size_t w = 0; w < started; w++)
                close(fds[w]);
            run_jobs(o, rec, sac, jobs, njobs, started, nw, fd[1], NULL);
            close(fd[1]);
            _exit(0);
        }
        close(fd[1]);
        fds[started] = fd[0];
        pids[started] = pid;
    }
    rc = 0;
out:
    /* Read in worker order: a worker blocked on its full pipe waits only
     * for the parent, which gets to it. */
    for (size_t w = 0; w < started; w++) {
        msg m;
        for (;;) {
            size_t have = 0;
            char *p = (char *)&m;
            while (have < sizeof m) {
                ssize_t k = read(fds[w], p + have, sizeof m - have);
                if (k < 0 && errno == EINTR)
                    continue;
                if (k <= 0)
                    break;
                have += (size_t)k;
            }
            if (have < sizeof m)
                break;
            if (m.index < njobs) {
                res[m.index] = m.r;
                got[m.index] = 1;
            }
        }
        close(fds[w]);
        int status;
        while (waitpid(pids[w], &status, 0) < 0 && errno == EINTR)
            ;
    }
    /* a worker that died leaves its fits as failed rows */
    for (size_t i = 0; rc == 0 && i < njobs; i++)
        if (!got[i]) {
            memset(&res[i], 0, sizeof res[i]);
            res[i].status = FIT_S_SOLVER;
            for (size_t k = 0; k < FIT_MAXFREE; k++)
                res[i].value[k] = res[i].se[k] = NAN;
            res[i].rms = res[i].max_error = res[i].peak_velocity = res[i].duration = NAN;
            snprintf(res[i].message, sizeof res[i].message, "the worker process died");
        }
    free(got);
    free(fds);
    free(pids);
    return rc;
}

/* ",%.9g", or "," for NaN. */
static void put(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, ",%.9g", v);
    else
        fputc(',', f);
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
    job *jobs = NULL;
    fit_result *res = NULL;
    char *out = NULL;
    size_t outlen = 0;
    FILE *mem = NULL;

    for (int i = 1; i < argc; i++) {
        const char *v;
        int missing = 0;
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(fit_help, stdout);
            return 0;
        }
#define OPT(name) ((v = value_of(argc, argv, &i, name, &missing)) || missing)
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
            if (v && apply_setting(&fo.base, v))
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
        if (missing) {
            cli_error("fit: %s needs a value", a);
            return 2;
        }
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
    size_t njobs = 0;
    if (!(jobs = malloc(2 * ns * sizeof *jobs)) ||
        !(res = calloc(2 * ns, sizeof *res)))
        goto nomem;
    for (size_t s = 0; s < ns; s++)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (models & SIM_MASK(m))
                jobs[njobs++] = (job){s, m};
    size_t nw = (size_t)nworkers < njobs ? (size_t)nworkers : njobs;
    if (nw <= 1)
        run_jobs(&fo, rec, sac, jobs, njobs, 0, 1, -1, res);
    else if (run_parallel(&fo, rec, sac, jobs, njobs, nw, res) != 0) {
        cli_error("fit: cannot start %zu workers: %s", nw, strerror(errno));
        goto out;
    }

    /* the whole table in memory, then out at once */
    if (!(mem = open_memstream(&out, &outlen)))
        goto nomem;
    fputs("saccade,model,status,start_row,end_row,onset,direction,amplitude,rms,max_error,"
          "peak_velocity_data,peak_velocity_fit,duration_data,duration_fit,iterations,"
          "simulations", mem);
    for (size_t k = 0; k < fo.nfree; k++)
        fprintf(mem, ",%s,%s_se", fo.free[k].key, fo.free[k].key);
    fputc('\n', mem);
    int failed = 0;
    for (size_t i = 0; i < njobs; i++) {
        const fit_saccade *q = &sac[jobs[i].s];
        const fit_result *r = &res[i];
        fprintf(mem, "%zu,%s,%s,%ld,%ld", jobs[i].s + 1, sim_model_names[jobs[i].model],
                fit_status_names[r->status], rec->row[q->first], rec->row[q->last]);
        put(mem, rec->t[q->onset]);
        fprintf(mem, ",%d", q->direction);
        put(mem, q->amplitude);
        put(mem, r->rms);
        put(mem, r->max_error);
        put(mem, q->peak_velocity);
        put(mem, r->peak_velocity);
        put(mem, q->duration);
        put(mem, r->duration);
        fprintf(mem, ",%ld,%ld", r->iterations, r->simulations);
        for (size_t k = 0; k < fo.nfree; k++) {
            put(mem, r->value[k]);
            put(mem, r->se[k]);
        }
        fputc('\n', mem);
        if (r->status != FIT_S_OK && r->status != FIT_S_BOUND) {
            failed = 1;
            fprintf(stderr, "saccade: fit: saccade %zu (rows %ld-%ld), %s model: %s: %s\n",
                    jobs[i].s + 1, rec->row[q->onset], rec->row[q->end],
                    sim_model_names[jobs[i].model], fit_status_names[r->status], r->message);
        }
    }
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
    free(sac);
    fit_rec_free(rec);
    return rc;
}
