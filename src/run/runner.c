/* runner.c - run_study(): the setup, the dispatch loop and the finish of a
 * run (see runner.h for the contract).  The pieces live beside it: pool.c
 * the workers, cache.c the results cache, outputs.c the files written; the
 * state they share is run_impl.h's run_ctx. */
#include "run/runner.h"

#include "run/run_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <time.h>
#include <unistd.h>

#ifndef SAC_GIT_COMMIT
#define SAC_GIT_COMMIT "unknown"
#endif

const char *run_git_commit(void)
{
    return SAC_GIT_COMMIT;
}

void run_host_name(char *buf, size_t len)
{
    if (gethostname(buf, len) != 0)
        snprintf(buf, len, "unknown");
    buf[len - 1] = '\0';
}

const char *run_job_id(const run_ctx *c, size_t i)
{
    return c->tasks ? c->tasks->ids[i] : c->s->jobs[i].id;
}

const char *run_status_name(int status)
{
    switch (status) {
    case SIM_OK: return "ok";
    case SIM_FAILSOLVER: return "solver-failed";
    case SIM_FAILEQUIL: return "no-equilibrium";
    case SIM_FAILMATCH: return "no-matched-width";
    case RUN_STATUS_CRASHED: return "crashed";
    case RUN_STATUS_TIMEOUT: return "timeout";
    case RUN_STATUS_EXITED: return "exited";
    default: return "unknown";
    }
}

void run_options_defaults(run_options *o)
{
    memset(o, 0, sizeof *o);
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    o->jobs = n > 0 ? (int)n : 1;
    o->out_dir = "out";
    o->job_timeout = 60.0;
    o->progress = RUN_PROGRESS_AUTO;
}

void run_results_free(run_results *r)
{
    if (!r)
        return;
    for (size_t i = 0; r->jobs && i < r->njobs; i++)
        for (int m = 0; m < SIM_NMODELS; m++)
            trj_free(r->jobs[i].traj[m]);
    free(r->jobs);
    free(r->task_res);
    free(r);
}

void run_set_err(run_ctx *c, int code, const char *fmt, ...)
{
    if (c->fatal)
        return; /* keep the first cause */
    c->fatal = code;
    if (c->err && c->errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(c->err, c->errlen, fmt, ap);
        va_end(ap);
    }
}

int run_nmodels(const study *s)
{
    int n = 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        n += (s->models & SIM_MASK(m)) != 0;
    return n;
}

/* ---- progress ---------------------------------------------------------- */

static void fmt_secs(char *buf, size_t len, double s)
{
    if (s < 60)
        snprintf(buf, len, "%.1f s", s);
    else if (s < 3600)
        snprintf(buf, len, "%dm%02ds", (int)(s / 60), (int)fmod(s, 60));
    else
        snprintf(buf, len, "%dh%02dm", (int)(s / 3600), (int)fmod(s / 60, 60));
}

/* The progress line on stderr: a bar redrawn at most 10 times a second, or
 * a plain line per quarter (runner.h, RUN_PROGRESS_*). */
static void progress(run_ctx *c, int final)
{
    if (c->o->quiet)
        return;
    const run_results *r = c->r;
    double now = ut_now_mono(), el = now - c->t0;
    char els[32], eta[32] = "?";
    fmt_secs(els, sizeof els, el);
    if (r->ndone)
        fmt_secs(eta, sizeof eta, el / (double)r->ndone * (double)(r->nwant - r->ndone));
    if (c->bar) {
        if (!final && now - c->last_draw < 0.1)
            return;
        c->last_draw = now;
        enum { W = 24 };
        char bar[W + 1];
        size_t fill = r->nwant ? r->ndone * W / r->nwant : W;
        for (size_t i = 0; i < W; i++)
            bar[i] = i < fill ? '#' : '.';
        bar[W] = '\0';
        fprintf(stderr, "\r%s [%s] %zu/%zu jobs, %zu failed, %s, ETA %s  ", c->s->name, bar,
                r->ndone, r->nwant, r->nfailed, els, final ? "0.0 s" : eta);
        if (final)
            fputc('\n', stderr);
        fflush(stderr);
    } else {
        /* one line each time a quarter is passed (several at once: one line) */
        int q = r->nwant ? (int)(r->ndone * 4 / r->nwant) : 4;
        if (q > c->plain_q) {
            c->plain_q = q;
            fprintf(stderr, "%s: %zu/%zu jobs (%d%%), %zu failed, %s\n", c->s->name, r->ndone,
                    r->nwant, r->nwant ? (int)(r->ndone * 100 / r->nwant) : 100, r->nfailed,
                    els);
        }
    }
}


/* ---- the lock ---------------------------------------------------------------- */

int run_lock(const char *dir, int *code, char *err, size_t errlen)
{
    char path[4200];
    *code = RUN_EIO;
    if (snprintf(path, sizeof path, "%s/.lock", dir) >= (int)sizeof path) {
        snprintf(err, errlen, "output directory name too long");
        return -1;
    }
    /* O_NOFOLLOW: a symlink there is not the lock, and never opened */
    int fd = open(path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) {
        snprintf(err, errlen, "cannot open the lock '%s': %s", path, strerror(errno));
        return -1;
    }
    while (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno == EINTR)
            continue;
        int e = errno;
        close(fd);
        if (e == EWOULDBLOCK) {
            *code = RUN_EBUSY;
            snprintf(err, errlen, "'%s' is in use by another run (it holds '%s'): wait for it "
                     "to end, or use another --out", dir, path);
        } else {
            snprintf(err, errlen, "cannot lock '%s': %s", path, strerror(e));
        }
        return -1;
    }
    return fd;
}


/* ---- the run ---------------------------------------------------------------- */

static int parse_faults(run_ctx *c)
{
    const char *env = getenv("SACCADE_TEST_FAULT");
    if (ut_faults_parse(env, &c->faults, &c->nfaults) == 0)
        return 0;
    if (errno == ENOMEM)
        run_set_err(c, RUN_ENOMEM, "out of memory");
    else
        run_set_err(c, RUN_EARG,
                    "SACCADE_TEST_FAULT: expected JOBID:KIND[,JOBID:KIND...] with KIND 1-4, got '%s'",
                    env);
    return -1;
}

/* The options, the output directory's name and the start time, before
 * anything is touched. */
static int check_options(run_ctx *c)
{
    const run_options *o = c->o;
    run_results *r = c->r;
    if (o->jobs < 1 || !(o->job_timeout > 0) || !o->out_dir) {
        run_set_err(c, RUN_EARG, "bad run options (jobs %d, timeout %g)", o->jobs, o->job_timeout);
        return -1;
    }
    int ol = o->shard.count
                 ? snprintf(r->outdir, sizeof r->outdir, "%s/%s/shards/%d-of-%d", o->out_dir,
                            c->s->name, o->shard.index, o->shard.count)
                 : snprintf(r->outdir, sizeof r->outdir, "%s/%s", o->out_dir, c->s->name);
    if (o->shard.count && (o->shard.index < 1 || o->shard.index > o->shard.count)) {
        run_set_err(c, RUN_EARG, "bad shard %d of %d", o->shard.index, o->shard.count);
        return -1;
    }
    if (ol < 0 || ol >= (int)sizeof r->outdir) {
        run_set_err(c, RUN_EARG, "output directory name too long");
        return -1;
    }
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(r->started, sizeof r->started, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return parse_faults(c);
}

/* Everything before the first job goes out: the results, the checks, the
 * signal handlers, the directories, the lock, the cache and the pool. */
static int setup(run_ctx *c, pool_sigsave *sig)
{
    const study *s = c->s;
    const run_options *o = c->o;
    run_results *r = c->r;
    r->study = s;
    r->shard = &o->shard;
    if (check_options(c) != 0)
        return -1;
    if (c->tasks && (c->tasks->record && c->tasks->size > CACHE_TASK_MAX)) {
        run_set_err(c, RUN_EARG, "a recorded job result of %zu bytes does not fit a record (%zu)",
                    c->tasks->size, (size_t)CACHE_TASK_MAX);
        return -1;
    }
    /* tasks have no trajectories: they are not sim runs */
    c->traj = !c->tasks && s->trajectories;
    c->keep = !c->tasks && o->keep_trajectories;
    c->want_traj = c->traj || c->keep;
    c->bar = o->progress == RUN_PROGRESS_BAR ||
             (o->progress == RUN_PROGRESS_AUTO && isatty(STDERR_FILENO));
    /* handlers before any fork or file: a signal could come at any time */
    if (pool_signals_catch(c, sig) != 0 || outputs_make_dirs(c) != 0)
        return -1;
    /* the lock before anything is read or swept: another runner's temporary
     * files and records are not ours to touch */
    if (!o->locked) {
        char lerr[4600];
        int code;
        if ((c->lock_fd = run_lock(r->outdir, &code, lerr, sizeof lerr)) < 0) {
            run_set_err(c, code, "%s", lerr);
            return -1;
        }
    }
    if (cache_prepare(c) != 0)
        return -1;
    /* the pool: never more workers than jobs to compute */
    int nw = o->jobs < (long)c->ntodo ? o->jobs : (int)c->ntodo;
    r->workers = nw;
    return pool_new(c, nw);
}

/* Hand out jobs and take the replies until every job is done, a signal
 * comes or something beyond a job fails.  On the last two: the workers are
 * killed and the temporaries removed; the cache keeps what finished. */
static int dispatch(run_ctx *c)
{
    run_results *r = c->r;
    while (r->ndone < r->nwant && !pool_signal() && !c->fatal) {
        if (pool_fill(c) != 0) /* keep every slot forked while jobs are left */
            break;
        pool_feed(c);                /* up to POOL_DEPTH jobs in flight each */
        pool_wait(c);                /* replies, a signal or the next deadline */
        pool_check(c, ut_now_mono()); /* timeouts killed, the dead reaped */
        progress(c, 0);
    }
    if (!pool_signal() && !c->fatal)
        return 0;
    pool_stop(c, 1);
    if (c->bar && c->last_draw > 0 && !c->o->quiet)
        fputc('\n', stderr); /* end the bar's line before the message */
    outputs_sweep_tmps(c);
    if (!c->fatal) {
        r->signal = pool_signal();
        run_set_err(c, RUN_EINTERRUPTED,
                    "interrupted (signal %d, %s): %zu of %zu jobs done, outputs not written "
                    "(the finished jobs are kept for --resume)",
                    r->signal, strsignal(r->signal), r->ndone, r->nwant);
    }
    return -1;
}

/* With every job done: the cache made durable, the outputs committed, the
 * figures drawn. */
static void finish(run_ctx *c)
{
    const run_options *o = c->o;
    run_results *r = c->r;
    pool_stop(c, 0);
    outputs_sweep_tmps(c); /* what killed workers (timeouts, crashes) left in the cache */
    if (c->rec_fd >= 0 && fdatasync(c->rec_fd) != 0)
        run_set_err(c, RUN_EIO, "cannot write '%s/.results': %s", r->outdir, strerror(errno));
    if (c->fatal)
        return;
    progress(c, 1);
    r->wall_seconds = ut_now_mono() - c->t0;
    if (o->mpi_ranks > 0) {
        /* study.json tells what the farm did: its ranks, its wall time, and
         * as reused only what was done before it began */
        r->workers = o->mpi_ranks - 1;
        r->nfarmed = r->nreused > o->mpi_prior ? r->nreused - o->mpi_prior : 0;
        r->nreused -= r->nfarmed;
        r->wall_seconds = ut_now_mono() - o->mpi_t0;
    }
    if (outputs_commit(c) != 0) {
        if (!c->fatal && pool_signal()) {
            r->signal = pool_signal();
            run_set_err(c, RUN_EINTERRUPTED,
                        "interrupted (signal %d, %s) while the outputs were prepared: they are "
                        "not written, the previous ones stay (the finished jobs are kept for "
                        "--resume)",
                        r->signal, strsignal(r->signal));
        }
        return;
    }
    /* a signal held over the switch: the outputs are complete, and the
     * run's status is theirs (the caller notes the signal) */
    r->signal = pool_signal();
}

int run_study(const study *s, const run_options *o, run_results **out, char *err, size_t errlen)
{
    run_ctx ctx = {0};
    run_ctx *c = &ctx;
    pool_sigsave sig = {0};
    if (err && errlen)
        err[0] = '\0';
    c->s = s;
    c->o = o;
    c->err = err;
    c->errlen = errlen;
    c->self = (long)getpid();
    c->t0 = ut_now_mono();
    c->rec_fd = -1;
    c->lock_fd = -1;
    c->out_fd = -1;
    c->tasks = o->tasks;
    size_t njobs = c->tasks ? c->tasks->njobs : s->njobs;
    run_results *r = calloc(1, sizeof *r);
    if (r)
        r->njobs = njobs;
    if (!r || !(r->jobs = calloc(njobs + 1, sizeof *r->jobs)) ||
        (c->tasks && !(r->task_res = calloc(njobs * c->tasks->size + 1, 1)))) {
        run_results_free(r);
        *out = NULL;
        run_set_err(c, RUN_ENOMEM, "out of memory");
        return c->fatal;
    }
    *out = c->r = r;

    if (setup(c, &sig) == 0 && dispatch(c) == 0)
        finish(c);

    /* the descriptors last: what was recorded survives a crash of the
     * machine, the lock is released once the outputs and cache are whole */
    if (c->rec_fd >= 0) {
        fdatasync(c->rec_fd);
        close(c->rec_fd);
    }
    if (c->lock_fd >= 0)
        close(c->lock_fd);
    if (c->out_fd >= 0)
        close(c->out_fd);
    pool_signals_restore(&sig);
    pool_free(c->pool);
    free(c->faults);
    free(c->keys);
    free(c->kix);
    free(c->todo);
    free(c->acc);
    free(c->reused_key);
    if (!r->wall_seconds)
        r->wall_seconds = ut_now_mono() - c->t0;
    if (c->fatal)
        return c->fatal;
    return r->nfailed ? RUN_FAILED : RUN_OK;
}
