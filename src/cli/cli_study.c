/* cli_study.c - the run, validate and list subcommands. */
#include "cli/cli.h"

#include "out/figures.h"
#include "run/merge.h"
#include "out/report.h"
#include "render/gl.h"
#include "out/sensitivity.h"
#include "run/fit_study.h"
#include "run/runner.h"
#include "study/study.h"
#ifdef SAC_MPI
#include "run/mpi/farm.h"
#endif

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int parse_int(const char *v, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long x = strtol(v, &end, 10);
    if (end == v || *end || errno || x < lo || x > hi)
        return -1;
    *out = x;
    return 0;
}

/* What runs after the jobs besides the figures: the sensitivity analysis
 * (out/sensitivity.h), whose refusal makes the exit status 1. */
typedef struct cli_post {
    int quiet;
    sen_outcome sens;
    rnd_ctx *figctx; /* the figures' context, made before the jobs (or NULL) */
} cli_post;

/* run_figure_fn for the figure module: every finished job x model as a
 * fig_run (failed runs included: the figures leave them out or gap them);
 * the sensitivity analysis first (data: a cli_post). */
static int draw_figures(const study *s, const run_results *r, const char *setdir, void *data,
                        char *err, size_t errlen)
{
    cli_post *post = data;
    if (s->nfigures == 0 && !s->sens)
        return 0;
    fig_run *runs = calloc(r->njobs * SIM_NMODELS, sizeof *runs);
    if (!runs) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    size_t n = 0;
    for (size_t i = 0; i < r->njobs; i++)
        for (int m = 0; m < SIM_NMODELS; m++)
            if ((s->models & SIM_MASK(m)) && r->jobs[i].done)
                runs[n++] = (fig_run){&s->jobs[i], m, &r->jobs[i].res[m], r->jobs[i].traj[m]};
    /* sensitivity.csv and the figures are part of the output set: in the
     * new generation (outputs.c), switched into place with the rest */
    char figdir[4300];
    snprintf(figdir, sizeof figdir, "%s/figures", setdir);
    int rc = sen_study_outputs(s, runs, n, setdir, post->quiet, &post->sens, err, errlen);
    if (rc == SEN_EREFUSED)
        rc = 0; /* said; the other outputs and figures still come */
    /* post->figctx: the context figures_context made before the jobs, else none */
    if (rc == 0 && s->nfigures)
        rc = post->figctx ? fig_render_study_ctx(post->figctx, s, runs, n, figdir, err, errlen)
                          : fig_render_study(s, runs, n, figdir, err, errlen);
    free(runs);
    return rc < 0 ? -1 : 0;
}

/* The figures' GL context, made before the jobs when the study draws
 * figures: a backend that cannot start fails the run before anything is
 * written, and study.json can name the backend (written before the
 * figures are drawn).  0, or -1 with the message said. */
static int figures_context(const study *s, run_options *o, rnd_ctx **ctx)
{
    char why[512];
    *ctx = NULL;
    if (s->nfigures == 0)
        return 0;
    if (rnd_ctx_new(ctx, why, sizeof why) < 0) {
        cli_error("%s: figures: %s", s->name, why);
        return -1;
    }
    o->gl_backend = rnd_gl_backend();
    return 0;
}

/* A SIGINT or SIGTERM that came while the outputs were being switched into
 * place was held until they were: the run is complete, and its exit status
 * says so (0 or 1), not 130/143 as for a run that stopped short. */
static void signal_note(const char *name, const run_results *res)
{
    cli_error("%s: signal %d (%s) came as the outputs were being switched into place; they are "
              "complete, in %s/", name, res->signal, strsignal(res->signal), res->outdir);
}

static const char run_help[] =
    "usage: saccade run STUDY.yaml [-j N] [--out DIR] [--quiet] [--force]\n"
    "         [--job-timeout S] [--resume] [--shard I/N | --no-shard] [--mpi]\n"
    "\n"
    "Expand the study into jobs and run every model of each job in a pool of\n"
    "N worker processes, then write into DIR/<name>/:\n"
    "  summary.csv       one row per job and model, in job order then model\n"
    "                    order: job,<swept keys>,model,status,message, then the\n"
    "                    metric columns of 'saccade simulate' without\n"
    "                    cpu_seconds (so the file is the same whatever N is)\n"
    "  trajectories/     <job>-<model>.csv for the runs that succeeded, when the\n"
    "                    study sets outputs.trajectories (simulate's columns)\n"
    "  study.json        the resolved study: every job's parameters and input,\n"
    "                    status, message, CPU seconds and step levels per\n"
    "                    model; engine version, git commit, start time, host,\n"
    "                    worker count and wall time\n"
    "  figures/          the study's figures (outputs.figures), <name>.png,\n"
    "                    drawn after the jobs\n"
    "A study with a fit: section writes fits.csv, models.csv (a subject fit:\n"
    "shared.csv), study.json and figures/ instead; its jobs are the fits of\n"
    "each saccade x model (a subject fit: one per model), run, resumed and\n"
    "sharded as below (a subject fit is fitted again on --resume and refuses\n"
    "--shard).\n"
    "When every job is done the new outputs are written, figures included,\n"
    "into a fresh directory DIR/<name>/.gen-ID/, and one rename of the link\n"
    "DIR/<name>/.current switches every name above to them at once (each name\n"
    "is a link through .current); until then the previous outputs stay as\n"
    "they were, and a kill at any moment leaves the old set or the new one.\n"
    "\n"
    "  -j N, --jobs N     worker processes (default: the online cores; never\n"
    "                     more than the jobs)\n"
    "  --out DIR          output root (default out); created if missing\n"
    "  --quiet            no progress and no closing account; errors and failed\n"
    "                     jobs are still reported\n"
    "  --force            run a study that expands past its max_jobs\n"
    "  --job-timeout S    seconds a job (all its models) may take before its\n"
    "                     worker is killed and the job recorded as 'timeout'\n"
    "                     (default 60; a subject fit, one job per model that\n"
    "                     fits every saccade, has no limit unless given)\n"
    "\n"
    "Progress goes to stderr: on a terminal one line redrawn in place (jobs\n"
    "done, failures, elapsed time, ETA), otherwise a line at 25, 50, 75 and\n"
    "100 %.  The run ends with an account: jobs, ok, failed, wall time.\n"
    "\n"
    "A failed job is a row, never the end of the run.  status column:\n"
    "  ok, solver-failed, no-equilibrium, no-matched-width (the model failed;\n"
    "  the message says why), crashed (the worker died of a signal, named in\n"
    "  the message), timeout (past --job-timeout), exited (the worker exited\n"
    "  without reporting; the message gives the exit status).\n"
    "\n"
    "  --resume           reuse the results of an earlier (interrupted) run of\n"
    "                     the same study: each finished job is recorded in\n"
    "                     DIR/<name>/.results with its job key (a hash of its\n"
    "                     resolved parameters, input, time and solver settings,\n"
    "                     models and engine build) and checksums; records and\n"
    "                     trajectory files that verify are reused, the rest is\n"
    "                     computed, and the outputs are those of an\n"
    "                     uninterrupted run.  Without --resume a run starts anew.\n"
    "  --shard I/N        run only the jobs whose 0-based index i has\n"
    "                     i mod N == I-1, into DIR/<name>/shards/I-of-N/ (with a\n"
    "                     manifest.txt); 'saccade merge' joins the N shards.\n"
    "                     Inside a Slurm job array the shard is taken from\n"
    "                     SLURM_ARRAY_TASK_ID/_MIN/_STEP/_COUNT when --shard is\n"
    "                     not given; --no-shard runs the whole study anyway.\n"
    "  --mpi              MPI task farm (build with make MPI=1): under\n"
    "                     'mpirun -np N build/mpi/saccade run STUDY --mpi' rank 0\n"
    "                     hands the jobs to ranks 1..N-1 and writes the same\n"
    "                     outputs as a local run; -j is then the local pool\n"
    "                     for jobs a lost rank left (see docs-mpi.md).\n"
    "\n"
    "SIGINT (Ctrl-C) or SIGTERM stops the workers and removes the temporary\n"
    "files: the outputs of the interrupted run are not written (the previous\n"
    "ones stay), but its finished jobs are kept for --resume.  A signal that\n"
    "comes during the final switch of the outputs (one rename) waits for it:\n"
    "the outputs are complete, a note says so, and the exit status is 0 or 1.\n"
    "\n"
    "Exit status: 0 every run ok, 1 some run failed, 2 bad arguments, a study\n"
    "that does not load (its FILE:LINE:COL message is printed; nothing is\n"
    "created) or outputs that cannot be written, 130 after SIGINT, 143 after\n"
    "SIGTERM (the outputs not written).\n";

int cli_run(int argc, char **argv)
{
    run_options o;
    const char *path = NULL;
    int force = 0, status = 2, no_shard = 0, use_mpi = 0, timeout_given = 0;
    study *s = NULL;
    run_results *res = NULL;
    rnd_ctx *figctx = NULL;
    fit_study_run *fr = NULL;
    char err[1024];
    run_options_defaults(&o);
    for (int i = 1; i < argc; i++) {
        const char *v = NULL;
        long n;
        int k;
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(run_help, stdout);
            return 0;
        } else if ((k = cli_opt(argc, argv, &i, "-j", "", &v)) ||
                   (k = cli_opt(argc, argv, &i, "--jobs", "", &v))) {
            if (k < 0)
                return 2;
            if (parse_int(v, 1, 4096, &n) != 0) {
                cli_error("-j must be an integer in [1, 4096], got '%s'", v);
                return 2;
            }
            o.jobs = (int)n;
        } else if ((k = cli_opt(argc, argv, &i, "--out", "", &v))) {
            if (k < 0)
                return 2;
            if (!*v) {
                cli_error("--out needs a directory");
                return 2;
            }
            o.out_dir = v;
        } else if ((k = cli_opt(argc, argv, &i, "--job-timeout", "", &v))) {
            char *end;
            if (k < 0)
                return 2;
            double t = strtod(v, &end);
            if (end == v || *end || !(t > 0) || !isfinite(t)) {
                cli_error("--job-timeout must be a positive number of seconds, got '%s'", v);
                return 2;
            }
            o.job_timeout = t;
            timeout_given = 1;
        } else if (!strcmp(argv[i], "--quiet") || !strcmp(argv[i], "-q")) {
            o.quiet = 1;
        } else if (!strcmp(argv[i], "--force")) {
            force = 1;
        } else if (!strcmp(argv[i], "--resume")) {
            o.resume = 1;
        } else if (!strcmp(argv[i], "--no-shard")) {
            no_shard = 1;
        } else if (!strcmp(argv[i], "--mpi")) {
#ifndef SAC_MPI
            cli_error("run: this build has no MPI support (make MPI=1)");
            return 2;
#endif
            use_mpi = 1; /* run/mpi/farm.h; under mpirun every rank gets here */
        } else if ((k = cli_opt(argc, argv, &i, "--shard", "", &v))) {
            if (k < 0)
                return 2;
            if (shard_parse(v, &o.shard, err, sizeof err) != SHARD_OK) {
                cli_error("%s", err);
                return 2;
            }
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("run: unknown option '%s' (see saccade run --help)", argv[i]);
            return 2;
        } else if (path) {
            cli_error("run: one study at a time ('%s' and '%s')", path, argv[i]);
            return 2;
        } else {
            path = argv[i];
        }
    }
    if (!path) {
        cli_error("run: which study? (see saccade run --help)");
        return 2;
    }
    if (no_shard && o.shard.count) {
        cli_error("run: --shard and --no-shard together");
        return 2;
    }
    /* a Slurm array task runs its shard without being told (not under
     * --mpi: the ranks of one mpirun are one run) */
    if (!no_shard && !use_mpi && !o.shard.count &&
        shard_from_env(&o.shard, err, sizeof err) < 0) {
        cli_error("run: %s", err);
        return 2;
    }
    /* Load and check everything before anything is created under --out.
     * The file is read once and those bytes are both hashed and parsed: the
     * shard manifest names the bytes that were parsed, and a file that can
     * be read only once (a FIFO, <(...)) works. */
    char *text = NULL;
    size_t len = 0;
    if (shard_read_study(path, &text, &len, &o.study_hash, err, sizeof err) != 0 ||
        study_load_string(path, text, len, force, &s, err, sizeof err) != STUDY_OK) {
        fprintf(stderr, "%s\n", err);
        free(text);
        return 2;
    }
    free(text);
    o.study_hash_set = 1;
    if (s->warning)
        fprintf(stderr, "%s\n", s->warning);
    /* Figure options are checked before anything is created, like the
     * rest of the study.  The figures read the trajectories from memory
     * when kept (else they simulate again). */
    if (fig_validate(s, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        goto out;
    }
    if (s->fit) { /* fits as the runner's jobs (cli_fit.c, run/fit_study.h) */
        if (use_mpi) {
            cli_error("run: %s: a fit study does not run under --mpi (use --shard and merge)",
                      s->name);
            goto out;
        }
        if ((status = cli_fit_prepare(s, &o, timeout_given, &fr)) != 0)
            goto out;
        int frc = run_study(s, &o, &res, err, sizeof err);
        status = cli_fit_account(s, &o, fr, res, frc, err, "run: ");
        goto out;
    }
    /* a shard holds part of the jobs: its figures and the sensitivity
     * analysis would be of a part, so merge makes them from the whole */
    cli_post post = {o.quiet, {0}, NULL};
    if (!o.shard.count) {
        o.keep_trajectories = fig_needs_trajectories(s);
        o.figures = draw_figures;
        o.figures_data = &post;
        /* not under --mpi: every rank would make one */
        if (!use_mpi && figures_context(s, &o, &figctx) != 0)
            goto out;
        post.figctx = figctx;
    }

#ifdef SAC_MPI
    int rc = use_mpi ? mpi_run_study(s, &o, &res, err, sizeof err)
                     : run_study(s, &o, &res, err, sizeof err);
#else
    int rc = run_study(s, &o, &res, err, sizeof err);
#endif
    if (res && o.resume && (!o.quiet || res->nrejected))
        cli_error("%s: resume: %zu job%s reused, %zu recomputed, %zu record%s rejected (damaged), "
                  "%zu not of this study", s->name, res->nreused, res->nreused == 1 ? "" : "s",
                  res->nwant - res->nreused, res->nrejected, res->nrejected == 1 ? "" : "s",
                  res->nstale);
    if (rc < 0 && rc != RUN_EINTERRUPTED) {
        cli_error("run: %s", err);
        status = 2;
        goto out;
    }
    if (rc == RUN_EINTERRUPTED) {
        cli_error("%s: %s", s->name, err);
        status = 128 + (res->signal ? res->signal : SIGINT);
        goto out;
    }
    if (res->signal)
        signal_note(s->name, res);
    /* the failed jobs are errors: listed even with --quiet */
    size_t shown = 0;
    for (size_t i = 0; i < res->njobs; i++)
        for (int m = 0; m < SIM_NMODELS; m++) {
            const sim_result *r = &res->jobs[i].res[m];
            if (!(s->models & SIM_MASK(m)) || r->status == SIM_OK)
                continue;
            if (shown++ < 10)
                cli_error("job %s %s: %s: %s", s->jobs[i].id, sim_model_names[m],
                          run_status_name(r->status), r->message);
        }
    if (shown > 10)
        cli_error("... and %zu more failed runs (see %s/summary.csv)", shown - 10, res->outdir);
    if (!o.quiet && o.shard.count)
        fprintf(stderr, "saccade: %s: shard %d of %d: %zu of %zu jobs, %zu ok, %zu failed, %.2f s wall (-j %d); %s/\n",
                s->name, o.shard.index, o.shard.count, res->nwant, res->njobs, res->nok,
                res->nfailed, res->wall_seconds, res->workers, res->outdir);
    else if (!o.quiet)
        fprintf(stderr, "saccade: %s: %zu job%s, %zu ok, %zu failed, %.2f s wall (-j %d); %s/\n",
                s->name, res->njobs, res->njobs == 1 ? "" : "s", res->nok, res->nfailed, res->wall_seconds, res->workers,
                res->outdir);
    status = rc == RUN_OK && !post.sens.refused ? 0 : 1;
out:
    run_results_free(res);
    rnd_ctx_free(figctx);
    fit_study_free(fr);
    study_free(s);
    return status;
}

static const char merge_help[] =
    "usage: saccade merge [--out DIR] [--study FILE] [--quiet] SHARD_DIR...\n"
    "\n"
    "Join the shards of a study run with 'saccade run STUDY --shard I/N' into\n"
    "DIR/<name>/ (default DIR: out), as one run on one machine writes it:\n"
    "summary.csv and the trajectories byte for byte, study.json the same but\n"
    "for timings, workers and host; the figures drawn.  Each SHARD_DIR is a\n"
    "shard's directory (DIR/<name>/shards/I-of-N) or a directory holding them\n"
    "(DIR/<name>/shards).  Every result is verified (record checksums, job keys,\n"
    "trajectory sizes and checksums) before it is used; nothing is recomputed.\n"
    "\n"
    "  --out DIR      output root (default out)\n"
    "  --study FILE   the study file (default: the path each manifest names);\n"
    "                 it must be byte for byte the file the shards ran\n"
    "  --quiet        no closing account\n"
    "\n"
    "Refused, naming them: shards of another study, of another version of\n"
    "the study file or of another engine version; shards of different splits\n"
    "(N); a shard given twice; missing shards; a result missing or damaged.\n"
    "\n"
    "Exit status: 0 merged (every run ok), 1 merged with failed runs, 2 refused\n"
    "or the outputs cannot be written.\n";

int cli_merge(int argc, char **argv)
{
    run_options o;
    const char *study_path = NULL;
    const char **dirs = NULL;
    int ndirs = 0, status = 2;
    mrg_set *set = NULL;
    study *s = NULL;
    run_results *res = NULL;
    rnd_ctx *figctx = NULL;
    fit_study_run *fr = NULL;
    char err[1024];
    run_options_defaults(&o);
    o.jobs = 1;
    o.progress = RUN_PROGRESS_PLAIN;
    if (!(dirs = calloc((size_t)argc + 1, sizeof *dirs))) {
        cli_error("merge: out of memory");
        return 2;
    }
    for (int i = 1; i < argc; i++) {
        const char *v = NULL;
        int k;
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(merge_help, stdout);
            status = 0;
            goto out;
        } else if ((k = cli_opt(argc, argv, &i, "--out", "", &v))) {
            if (k < 0 || !*v) {
                if (k > 0)
                    cli_error("--out needs a directory");
                goto out;
            }
            o.out_dir = v;
        } else if ((k = cli_opt(argc, argv, &i, "--study", "", &v))) {
            if (k < 0)
                goto out;
            study_path = v;
        } else if (!strcmp(argv[i], "--quiet") || !strcmp(argv[i], "-q")) {
            o.quiet = 1;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("merge: unknown option '%s' (see saccade merge --help)", argv[i]);
            goto out;
        } else {
            dirs[ndirs++] = argv[i];
        }
    }
    if (ndirs == 0) {
        cli_error("merge: which shard directories? (see saccade merge --help)");
        goto out;
    }
    if (mrg_collect(dirs, ndirs, &set, err, sizeof err) != MRG_OK) {
        cli_error("merge: %s", err);
        goto out;
    }
    /* the manifest's absolute path first (merge may run elsewhere than the
     * shards did), then the path as given to run */
    const shard_manifest *m0 = set->m[0];
    int given = study_path != NULL;
    if (!given)
        study_path = m0->study_abs[0] && access(m0->study_abs, F_OK) == 0 ? m0->study_abs
                                                                          : m0->study_file;
    /* read once: hashed and parsed from the same bytes (a FIFO works) */
    char *text = NULL;
    size_t len = 0;
    uint64_t h;
    if (shard_read_study(study_path, &text, &len, &h, err, sizeof err) != 0) {
        if (given)
            cli_error("merge: --study: %s", err);
        else
            cli_error("merge: %s (the study file named by '%s/manifest.txt'%s%s%s): give it "
                      "with --study FILE", err, m0->dir, m0->study_abs[0] ? ", also as '" : "",
                      m0->study_abs[0] ? m0->study_abs : "", m0->study_abs[0] ? "'" : "");
        goto out;
    }
    if (study_load_string(study_path, text, len, 1, &s, err, sizeof err) != STUDY_OK) {
        fprintf(stderr, "%s\n", err);
        free(text);
        goto out;
    }
    free(text);
    o.seed_dirs = set->dirs;
    o.nseed = (int)set->n;
    if (s->fit) { /* a fit study's shards: the fits are its jobs (cli_fit.c) */
        if (fig_validate(s, err, sizeof err) != 0) {
            cli_error("merge: %s", err);
            goto out;
        }
        if (cli_fit_prepare(s, &o, 0, &fr) != 0)
            goto out;
        if (mrg_check_study(set, s, o.tasks->njobs, o.tasks->keys, study_path, h, err,
                            sizeof err) != MRG_OK) {
            cli_error("merge: %s", err);
            goto out;
        }
        int frc = run_study(s, &o, &res, err, sizeof err);
        status = cli_fit_account(s, &o, fr, res, frc, err, "merge: ");
        if (status <= 1 && !o.quiet)
            fprintf(stderr, "saccade: %s: merged %zu shards\n", s->name, set->n);
        goto out;
    }
    if (mrg_check_study(set, s, 0, NULL, study_path, h, err, sizeof err) != MRG_OK ||
        fig_validate(s, err, sizeof err) != 0) {
        cli_error("merge: %s", err);
        goto out;
    }
    o.keep_trajectories = 0; /* the figures simulate again what they draw */
    o.figures = draw_figures;
    cli_post post = {o.quiet, {0}, NULL};
    o.figures_data = &post;
    if (figures_context(s, &o, &figctx) != 0)
        goto out;
    post.figctx = figctx;
    int rc = run_study(s, &o, &res, err, sizeof err);
    if (rc == RUN_EINTERRUPTED) {
        cli_error("merge: %s: %s", s->name, err);
        status = 128 + (res->signal ? res->signal : SIGINT);
        goto out;
    }
    if (rc < 0) {
        cli_error("merge: %s", err);
        goto out;
    }
    if (res->signal)
        signal_note(s->name, res);
    if (!o.quiet)
        fprintf(stderr, "saccade: %s: merged %zu shards: %zu jobs, %zu ok, %zu failed; %s/\n",
                s->name, set->n, res->njobs, res->nok, res->nfailed, res->outdir);
    status = rc == RUN_OK && !post.sens.refused ? 0 : 1;
out:
    run_results_free(res);
    rnd_ctx_free(figctx);
    fit_study_free(fr);
    study_free(s);
    mrg_set_free(set);
    free(dirs);
    return status;
}

static const char validate_help[] =
    "usage: saccade validate STUDY.yaml [--force]\n"
    "\n"
    "Load and check a study file (every key, value and job, and the figures'\n"
    "options) without running it, and print\n"
    "    STUDY: ok, N jobs (R runs of K models)\n"
    "or the first error as FILE:LINE:COL: key 'KEY': MESSAGE.  A study with a\n"
    "fit: section has its recording read and its saccades found, and prints\n"
    "    STUDY: ok, N jobs (fits of S saccades x K models)\n"
    "or, for a subject fit (fit.shared), one job per model:\n"
    "    STUDY: ok, K jobs (subject fits of S saccades, one per model)\n"
    "\n"
    "  --force   accept a study that expands past its max_jobs\n"
    "\n"
    "Exit status: 0 valid, 2 not.\n";

int cli_validate(int argc, char **argv)
{
    const char *path = NULL;
    int force = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(validate_help, stdout);
            return 0;
        } else if (!strcmp(argv[i], "--force")) {
            force = 1;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("validate: unknown option '%s' (see saccade validate --help)", argv[i]);
            return 2;
        } else if (path) {
            cli_error("validate: one study at a time ('%s' and '%s')", path, argv[i]);
            return 2;
        } else {
            path = argv[i];
        }
    }
    if (!path) {
        cli_error("validate: which study? (see saccade validate --help)");
        return 2;
    }
    study *s = NULL;
    char err[1024];
    if (study_load(path, force, &s, err, sizeof err) != STUDY_OK) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    if (fig_validate(s, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        study_free(s);
        return 2;
    }
    if (s->warning)
        fprintf(stderr, "%s\n", s->warning);
    int k = 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        k += (s->models & SIM_MASK(m)) != 0;
    if (s->fit) { /* its jobs are its fits: the recording says how many */
        fit_study_run *fr = NULL;
        if (fit_study_prepare(s, stderr, &fr, err, sizeof err) != 0) {
            fprintf(stderr, "saccade: %s\n", err);
            study_free(s);
            return 2;
        }
        if (fr->nshared)
            printf("%s: ok, %zu job%s (subject fits of %zu saccade%s, one per model)\n", path,
                   fr->njobs, fr->njobs == 1 ? "" : "s", fr->ns, fr->ns == 1 ? "" : "s");
        else
            printf("%s: ok, %zu job%s (fits of %zu saccade%s x %d model%s)\n", path, fr->njobs,
                   fr->njobs == 1 ? "" : "s", fr->ns, fr->ns == 1 ? "" : "s", k,
                   k == 1 ? "" : "s");
        fit_study_free(fr);
        study_free(s);
        return 0;
    }
    size_t runs = s->njobs * (size_t)k;
    printf("%s: ok, %zu job%s (%zu run%s of %d model%s)\n", path, s->njobs,
           s->njobs == 1 ? "" : "s", runs, runs == 1 ? "" : "s", k, k == 1 ? "" : "s");
    study_free(s);
    return 0;
}

static const char list_help[] =
    "usage: saccade list [DIR]\n"
    "\n"
    "List the studies DIR/*.yaml (default DIR: studies), sorted by file name,\n"
    "one per line: NAME  TITLE.  A file that does not load is listed as\n"
    "FILE  error: MESSAGE; one that only expands past its max_jobs says so.\n"
    "\n"
    "Exit status: 0 every file loads, 1 some do not, 2 DIR cannot be read.\n";

int cli_list(int argc, char **argv)
{
    const char *dir = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(list_help, stdout);
            return 0;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("list: unknown option '%s' (see saccade list --help)", argv[i]);
            return 2;
        } else if (dir) {
            cli_error("list: one directory at a time");
            return 2;
        } else {
            dir = argv[i];
        }
    }
    if (!dir)
        dir = "studies";
    int rc = study_list(dir, stdout);
    fflush(stdout);
    if (rc == STUDY_EIO) {
        cli_error("list: cannot read '%s': %s", dir, strerror(errno));
        return 2;
    }
    if (rc < 0) {
        cli_error("list: %s", study_strerror(rc));
        return 2;
    }
    return rc > 0 ? 1 : 0;
}

static const char report_help[] =
    "usage: saccade report [--out DIR]\n"
    "\n"
    "Write a static HTML report of the studies already run into DIR (default\n"
    "out): DIR/<study>/report.html for every DIR/<study>/ that holds a\n"
    "summary.csv, and the index DIR/report.html.  The pages are self-contained\n"
    "(inline CSS, no scripts, relative links to the figures): the figures, the\n"
    "summary table, the parameters with the derived-relation residuals,\n"
    "provenance (engine version, git commit, date, host, CPU time) and notes\n"
    "where the model departs from the thesis or the empirical main sequence.\n"
    "\n"
    "Exit status: 0 ok, 2 bad arguments or nothing to report, 1 a page could\n"
    "not be written.\n";

int cli_report(int argc, char **argv)
{
    const char *out = "out";
    char err[512];
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(report_help, stdout);
            return 0;
        } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            out = argv[++i];
        } else if (!strncmp(argv[i], "--out=", 6)) {
            out = argv[i] + 6;
        } else {
            cli_error("report: unknown argument '%s' (see saccade report --help)", argv[i]);
            return 2;
        }
    }
    int rc = rep_write(out, err, sizeof err);
    if (rc != REP_OK) {
        cli_error("report: %s", err);
        return rc == REP_ENONE ? 2 : 1;
    }
    printf("report: %s/report.html\n", out);
    return 0;
}
