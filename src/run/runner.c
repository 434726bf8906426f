/* runner.c - the worker pool, the wire format between workers and parent,
 * and the outputs of a study run (see runner.h for the contract). */
#include "run/runner.h"

#include "job/jobkey.h"
#include "util/util.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#ifndef SAC_VERSION
#define SAC_VERSION "unknown"
#endif
#ifndef SAC_GIT_COMMIT
#define SAC_GIT_COMMIT "unknown"
#endif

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
    free(r);
}

/* ---- signals -------------------------------------------------------------
 * The handler only records the signal and pokes the self-pipe, so that a
 * signal arriving between the flag check and poll() still wakes poll(). */

static volatile sig_atomic_t got_signal;
static int sig_pipe[2] = {-1, -1};

static void on_signal(int sig)
{
    int saved = errno; /* the interrupted code may be about to read errno */
    if (!got_signal)
        got_signal = sig;
    if (sig_pipe[1] >= 0) {
        char c = 0;
        ssize_t k = write(sig_pipe[1], &c, 1);
        (void)k; /* a full pipe already wakes poll */
    }
    errno = saved;
}

/* ---- the wire ------------------------------------------------------------
 * Parent -> worker: a uint32_t job index per job (atomic: < PIPE_BUF); EOF
 * means "no more jobs, exit 0".  Worker -> parent, per job: a wire_head,
 * then one sim_result per model of the study in model order, then, when
 * trajectories are kept, per model a uint64_t row count and the rows.  Both
 * ends are the same executable (fork without exec), so raw structs are safe. */

#define WIRE_MAGIC 0x53414331u /* "SAC1" */

typedef struct wire_head {
    uint32_t magic;
    uint32_t job;
    int32_t io_errno; /* the worker could not write a trajectory file */
    uint32_t nmodels;
    uint64_t payload; /* bytes after the head */
    uint64_t tsize[SIM_NMODELS]; /* the trajectory files written, bytes */
    uint64_t tsum[SIM_NMODELS];  /* and their key_hash() */
} wire_head;

/* ---- the results cache -------------------------------------------------
 * One record per finished job in OUT/<name>/.results (see runner.h).  The
 * record is memset before it is filled, so its padding is zero and the
 * checksum covers defined bytes. */

#define CACHE_SYNC_SECONDS 1.0

static uint64_t rec_check(const run_record *r) { return run_record_checksum(r); }

uint64_t run_record_checksum(const run_record *r)
{
    return key_hash(KEY_SEED, r, offsetof(run_record, check));
}

/* A job key and the job, sorted by key: the records find their jobs. */
typedef struct key_ix {
    uint64_t key;
    size_t job;
} key_ix;

static int key_ix_cmp(const void *a, const void *b)
{
    const key_ix *x = a, *y = b;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return x->job < y->job ? -1 : x->job > y->job;
}

/* ---- state ---------------------------------------------------------------- */

/* Jobs in flight per worker: the one it runs and one waiting in its pipe,
 * so that a worker never idles while the parent stores its last result
 * (this halves the per-job overhead at -j 1). */
#define RUN_DEPTH 2

typedef struct worker {
    pid_t pid;      /* 0: empty slot */
    int job_fd;     /* parent's write end; -1 once closed (retired or dying) */
    int res_fd;     /* parent's read end; -1 after EOF */
    long q[RUN_DEPTH]; /* jobs sent, oldest first: q[0] is the one running */
    int nq;
    double started; /* monotonic time q[0] started (was sent, or its predecessor replied) */
    unsigned char *buf;
    size_t len, cap;
} worker;

typedef struct run_ctx {
    const study *s;
    const run_options *o;
    run_results *r;
    worker *w;
    int nw;
    size_t next; /* the next job never handed out */
    size_t *requeue; /* jobs handed out but never started (their worker died) */
    size_t nrequeue;
    int keep;    /* send trajectories back to the parent */
    int want_traj; /* workers compute full trajectories */
    long self;   /* parent pid, in temporary names */
    ut_fault *faults;
    size_t nfaults;
    uint64_t *keys;  /* njobs job keys */
    key_ix *kix;     /* njobs, sorted by key */
    size_t *todo;    /* the jobs to compute, in job order */
    size_t ntodo;
    int rec_fd;      /* OUT/<name>/.results, appended; -1 when not open */
    int lock_fd;     /* OUT/<name>/.lock, held for the run; -1 when not ours */
    double last_sync;
    run_record *acc;       /* the records accepted from the caches */
    size_t nacc, capacc;
    uint64_t *reused_key;  /* their keys, sorted (the cache sweep keeps these) */
    size_t nreused_key;
    double t0;
    int fatal; /* a RUN_E* code once something went wrong beyond a job */
    char *err;
    size_t errlen;
    /* progress */
    int bar, plain_q;
    double last_draw;
} run_ctx;

static void set_err(run_ctx *c, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void set_err(run_ctx *c, int code, const char *fmt, ...)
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

static int nmodels_of(const study *s)
{
    int n = 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        n += (s->models & SIM_MASK(m)) != 0;
    return n;
}

/* OUTDIR/trajectories/<id>-<model>.csv, or with the temporary suffix. */
static int traj_path(char *buf, size_t len, const run_ctx *c, size_t job, int m, int tmp)
{
    int k = tmp ? snprintf(buf, len, "%s/trajectories/%s-%s.csv.tmp.%ld", c->r->outdir,
                           c->s->jobs[job].id, sim_model_names[m], c->self)
                : snprintf(buf, len, "%s/trajectories/%s-%s.csv", c->r->outdir,
                           c->s->jobs[job].id, sim_model_names[m]);
    return k < 0 || (size_t)k >= len ? -1 : 0;
}

/* OUTDIR/.cache/<key>-<model>.csv, or with ".tmp.<pid>" when pid > 0. */
static int cache_path(char *buf, size_t len, const char *outdir, uint64_t key, int m, long pid)
{
    char hex[17];
    int k = pid > 0 ? snprintf(buf, len, "%s/.cache/%s-%s.csv.tmp.%ld", outdir, key_hex(key, hex),
                               sim_model_names[m], pid)
                    : snprintf(buf, len, "%s/.cache/%s-%s.csv", outdir, key_hex(key, hex),
                               sim_model_names[m]);
    return k < 0 || (size_t)k >= len ? -1 : 0;
}

int run_write_all(int fd, const void *p, size_t n)
{
    const char *q = p;
    while (n) {
        ssize_t k = write(fd, q, n);
        if (k < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        q += k;
        n -= (size_t)k;
    }
    return 0;
}

/* ---- the worker ----------------------------------------------------------- */

/* Grow-only reply buffer; a worker aborts on OOM (allocation policy). */
static unsigned char *wbuf;
static size_t wlen, wcap;

static void wput(const void *p, size_t n)
{
    if (wlen + n > wcap) {
        size_t cap = wcap ? wcap : 65536;
        while (cap < wlen + n)
            cap *= 2;
        unsigned char *b = realloc(wbuf, cap);
        if (!b)
            abort();
        wbuf = b;
        wcap = cap;
    }
    memcpy(wbuf + wlen, p, n);
    wlen += n;
}

void run_test_fault_enact(int kind)
{
    switch (kind) {
    case 2: {
        struct rlimit no_core = {0, 0};
        setrlimit(RLIMIT_CORE, &no_core); /* no core file in the user's directory */
        signal(SIGSEGV, SIG_DFL);         /* a sanitizer's handler would turn it into an exit */
        raise(SIGSEGV);
        break;
    }
    case 3:
        for (;;)
            pause();
    case 4:
        _exit(3);
    default:
        break; /* 1 (a solver failure) is the job's own, through sim_config.fault */
    }
}

static int fault_of(const run_ctx *c, size_t job)
{
    return ut_fault_of(c->faults, c->nfaults, job);
}

/* A FILE that hashes what it writes: the trajectory's checksum costs no
 * second pass over the file. */
typedef struct hash_sink {
    int fd;
    key_state st;
    uint64_t size;
} hash_sink;

static ssize_t sink_write(void *cookie, const char *p, size_t n)
{
    hash_sink *k = cookie;
    if (run_write_all(k->fd, p, n) != 0)
        return -1;
    key_add(&k->st, p, n);
    k->size += n;
    return (ssize_t)n;
}

int run_write_trajectory_file(const char *tmp, const char *fin, const char *model,
                              const trj_traj *t, uint64_t *size, uint64_t *sum)
{
    hash_sink k = {-1, {0, 0, {0}, 0}, 0};
    key_init(&k.st, KEY_SEED);
    if ((k.fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666)) < 0)
        return errno;
    cookie_io_functions_t io = {NULL, sink_write, NULL, NULL};
    FILE *f = fopencookie(&k, "w", io);
    int e = 0;
    if (!f) {
        e = errno ? errno : ENOMEM;
    } else {
        static char fbuf[1 << 16];
        setvbuf(f, fbuf, _IOFBF, sizeof fbuf);
        errno = 0;
        if (sim_write_trajectory(f, model, t, 1) != 0)
            e = errno ? errno : EIO;
        if (fclose(f) != 0 && !e)
            e = errno ? errno : EIO;
    }
    if (close(k.fd) != 0 && !e)
        e = errno;
    if (!e && rename(tmp, fin) != 0)
        e = errno;
    if (e) {
        unlink(tmp);
        return e;
    }
    *size = k.size;
    *sum = key_final(&k.st);
    return 0;
}

/* Write one trajectory to the cache.  Returns 0 or an errno. */
static int worker_traj(const run_ctx *c, size_t job, int m, const trj_traj *t, uint64_t *size,
                       uint64_t *sum)
{
    char tmp[4300], fin[4300];
    uint64_t key = c->keys[job];
    if (cache_path(tmp, sizeof tmp, c->r->outdir, key, m, (long)getpid()) != 0 ||
        cache_path(fin, sizeof fin, c->r->outdir, key, m, 0) != 0)
        return ENAMETOOLONG;
    return run_write_trajectory_file(tmp, fin, sim_model_names[m], t, size, sum);
}

/* Run one job's models; trajectory files are written here, in parallel, into
 * the cache.  Returns the errno of a failed file write. */
static int worker_job(const run_ctx *c, size_t job, sim_result *res, trj_traj **traj,
                      wire_head *h)
{
    const study *s = c->s;
    sim_config cfg = s->jobs[job].cfg;
    int io = 0;
    if (fault_of(c, job) == 1)
        cfg.fault = 1;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(s->models & SIM_MASK(m)))
            continue;
        sim_run(&cfg, m, &res[m], c->want_traj ? traj[m] : NULL);
        if (s->trajectories && res[m].status == SIM_OK && !io)
            io = worker_traj(c, job, m, traj[m], &h->tsize[m], &h->tsum[m]);
    }
    return io;
}

static void worker_main(const run_ctx *c, int job_fd, int res_fd) __attribute__((noreturn));
static void worker_main(const run_ctx *c, int job_fd, int res_fd)
{
    /* the parent decides what a signal means; workers just die of it */
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGPIPE, SIG_DFL);
    /* Die with the parent: a runner killed by SIGKILL must not leave workers
     * writing into the cache under the next run's feet. */
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != (pid_t)c->self)
        _exit(0); /* the parent died before prctl() */
    trj_traj *traj[SIM_NMODELS] = {NULL, NULL};
    if (c->want_traj)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (!(traj[m] = trj_new(4096)))
                _exit(70);
    for (;;) {
        uint32_t idx;
        size_t got = 0;
        while (got < sizeof idx) {
            ssize_t k = read(job_fd, (char *)&idx + got, sizeof idx - got);
            if (k == 0)
                _exit(0); /* no more jobs */
            if (k < 0 && errno == EINTR)
                continue;
            if (k < 0)
                _exit(71);
            got += (size_t)k;
        }
        size_t job = idx;
        run_test_fault_enact(fault_of(c, job)); /* test-only, see runner.h */
        sim_result res[SIM_NMODELS];
        memset(res, 0, sizeof res);
        wire_head h;
        memset(&h, 0, sizeof h);
        int io = worker_job(c, job, res, traj, &h);
        h.magic = WIRE_MAGIC;
        h.job = idx;
        h.io_errno = io;
        h.nmodels = (uint32_t)nmodels_of(c->s);
        wlen = 0;
        wput(&h, sizeof h);
        for (int m = 0; m < SIM_NMODELS; m++)
            if (c->s->models & SIM_MASK(m))
                wput(&res[m], sizeof res[m]);
        for (int m = 0; c->keep && m < SIM_NMODELS; m++) {
            if (!(c->s->models & SIM_MASK(m)))
                continue;
            uint64_t n = res[m].status == SIM_OK ? traj[m]->n : 0;
            wput(&n, sizeof n);
            wput(traj[m]->data, (size_t)n * TRJ_NCOL * sizeof(double));
        }
        ((wire_head *)wbuf)->payload = wlen - sizeof h;
        if (run_write_all(res_fd, wbuf, wlen) != 0)
            _exit(72); /* the parent is gone */
    }
}

/* ---- the parent: workers ---------------------------------------------- */

static int live_workers(const run_ctx *c)
{
    int n = 0;
    for (int i = 0; i < c->nw; i++)
        n += c->w[i].pid != 0;
    return n;
}

static void close_fd(int *fd)
{
    if (*fd >= 0)
        close(*fd);
    *fd = -1;
}

static int spawn(run_ctx *c, int slot)
{
    int jp[2] = {-1, -1}, rp[2] = {-1, -1};
    if (pipe(jp) != 0 || pipe(rp) != 0)
        goto fail;
    fflush(NULL); /* nothing buffered may be written twice */
    pid_t pid = fork();
    if (pid < 0)
        goto fail;
    if (pid == 0) {
        /* Close the other workers' pipe ends: a copy of a job pipe's write
         * end here would keep that worker from ever seeing EOF. */
        for (int i = 0; i < c->nw; i++) {
            close_fd(&c->w[i].job_fd);
            close_fd(&c->w[i].res_fd);
        }
        close_fd(&sig_pipe[0]);
        close_fd(&sig_pipe[1]);
        /* nor the parent's files: a worker never writes .results, and a
         * worker alive after its parent must not keep the lock */
        close_fd(&c->rec_fd);
        close_fd(&c->lock_fd);
        close(jp[1]);
        close(rp[0]);
        worker_main(c, jp[0], rp[1]);
    }
    close(jp[0]);
    close(rp[1]);
    fcntl(rp[0], F_SETFL, fcntl(rp[0], F_GETFL) | O_NONBLOCK);
    worker *w = &c->w[slot];
    w->pid = pid;
    w->job_fd = jp[1];
    w->res_fd = rp[0];
    w->nq = 0;
    w->len = 0;
    return 0;
fail:;
    int e = errno;
    for (int i = 0; i < 2; i++) {
        close_fd(&jp[i]);
        close_fd(&rp[i]);
    }
    errno = e;
    return -1;
}

static void append_record(run_ctx *c, size_t job, const sim_result *res, const wire_head *h);

/* Record a job whose worker did not report: every model gets the status. */
static void record_failure(run_ctx *c, long job, int status, const char *msg)
{
    run_job *j = &c->r->jobs[job];
    const sim_config *cfg = &c->s->jobs[job].cfg;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(c->s->models & SIM_MASK(m)))
            continue;
        sim_result *res = &j->res[m];
        memset(res, 0, sizeof *res);
        res->model = m;
        res->status = status;
        snprintf(res->message, sizeof res->message, "%s", msg);
        /* what was asked, as sim_run() keeps it for a failed run */
        res->m.amplitude_target = cfg->input.amplitude;
        res->m.pulse_width = cfg->input.matched ? (double)NAN : cfg->input.pulse_width;
        res->step_ag = res->step_ant = (double)NAN;
        res->m.cpu_seconds = (double)NAN;
    }
    /* Recorded too, so that a shard with a crashed job can be merged (merge
     * takes the row as it is); --resume sees the runner status and runs the
     * job again (a hang or a crash may have been the machine's). */
    wire_head none;
    memset(&none, 0, sizeof none);
    append_record(c, (size_t)job, j->res, &none);
    /* a worker killed mid-write leaves a partial ".tmp." file in the cache:
     * remove_tmps() sweeps it at the end of the run */
    j->done = 1;
    c->r->ndone++;
    c->r->nfailed++;
}

static size_t jobs_left(const run_ctx *c)
{
    return c->nrequeue + (c->ntodo - c->next);
}

static void send_job(run_ctx *c, worker *w)
{
    size_t job = c->nrequeue ? c->requeue[c->nrequeue - 1] : c->todo[c->next];
    uint32_t idx = (uint32_t)job;
    if (run_write_all(w->job_fd, &idx, sizeof idx) != 0) {
        /* EPIPE: the worker died; it is reaped and replaced later */
        close_fd(&w->job_fd);
        return;
    }
    if (c->nrequeue)
        c->nrequeue--;
    else
        c->next++;
    if (w->nq == 0)
        w->started = ut_now_mono();
    w->q[w->nq++] = (long)job;
    c->r->jobs[job].worker_pid = (int)w->pid;
}

/* The worker is gone or going: its running job has been dealt with; the
 * jobs queued behind it never started and go to another worker. */
static void requeue_rest(run_ctx *c, worker *w)
{
    for (int k = 1; k < w->nq; k++)
        c->requeue[c->nrequeue++] = (size_t)w->q[k];
    w->nq = 0;
}

/* Record a finished job in .results: one write() (a few hundred bytes into
 * the page cache, microseconds), made durable by fdatasync() at most once a
 * second and at the end. */
static void append_record(run_ctx *c, size_t job, const sim_result *res, const wire_head *h)
{
    if (c->rec_fd < 0)
        return;
    run_record rec;
    memset(&rec, 0, sizeof rec);
    rec.magic = RUN_REC_MAGIC;
    rec.size = (uint32_t)sizeof rec;
    snprintf(rec.engine, sizeof rec.engine, "%s", key_engine_id());
    rec.key = c->keys[job];
    rec.models = c->s->models;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(c->s->models & SIM_MASK(m)))
            continue;
        rec.res[m] = res[m];
        rec.tsize[m] = h->tsize[m];
        rec.tsum[m] = h->tsum[m];
    }
    rec.check = rec_check(&rec);
    if (run_write_all(c->rec_fd, &rec, sizeof rec) != 0) {
        set_err(c, RUN_EIO, "cannot write '%s/.results': %s", c->r->outdir, strerror(errno));
        close_fd(&c->rec_fd);
        return;
    }
    double now = ut_now_mono();
    if (now - c->last_sync >= CACHE_SYNC_SECONDS) {
        c->last_sync = now;
        fdatasync(c->rec_fd);
    }
}

/* A complete reply in w->buf: store it.  Returns the bytes used, 0 if the
 * reply is not complete yet, -1 if it is malformed. */
static long take_reply(run_ctx *c, worker *w)
{
    wire_head h;
    if (w->len < sizeof h)
        return 0;
    memcpy(&h, w->buf, sizeof h);
    int nm = nmodels_of(c->s);
    if (h.magic != WIRE_MAGIC || (long)h.job != w->q[0] || h.nmodels != (uint32_t)nm ||
        h.payload < (uint64_t)nm * sizeof(sim_result))
        return -1;
    if (w->len - sizeof h < h.payload)
        return 0;
    run_job *j = &c->r->jobs[h.job];
    const unsigned char *p = w->buf + sizeof h;
    int ok = 1;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(c->s->models & SIM_MASK(m)))
            continue;
        memcpy(&j->res[m], p, sizeof j->res[m]);
        p += sizeof j->res[m];
        ok &= j->res[m].status == SIM_OK;
    }
    for (int m = 0; c->keep && m < SIM_NMODELS; m++) {
        if (!(c->s->models & SIM_MASK(m)))
            continue;
        uint64_t n;
        memcpy(&n, p, sizeof n);
        p += sizeof n;
        if (n && !(j->traj[m] = trj_new((size_t)n))) {
            set_err(c, RUN_ENOMEM, "out of memory keeping trajectories");
        } else if (n) {
            memcpy(j->traj[m]->data, p, (size_t)n * TRJ_NCOL * sizeof(double));
            j->traj[m]->n = (size_t)n;
        }
        p += n * TRJ_NCOL * sizeof(double);
    }
    if (h.io_errno)
        set_err(c, RUN_EIO, "cannot write the trajectories of job %s under %s/.cache: %s",
                c->s->jobs[h.job].id, c->r->outdir, strerror(h.io_errno));
    else if (!fault_of(c, h.job))
        append_record(c, h.job, j->res, &h);
    j->done = 1;
    j->wall_seconds = ut_now_mono() - w->started;
    c->r->ndone++;
    if (ok)
        c->r->nok++;
    else
        c->r->nfailed++;
    /* the next queued job starts now */
    memmove(w->q, w->q + 1, (size_t)(w->nq - 1) * sizeof w->q[0]);
    w->nq--;
    w->started = ut_now_mono();
    return (long)(sizeof h + h.payload);
}

static void kill_worker(worker *w)
{
    if (w->pid)
        kill(w->pid, SIGKILL);
    close_fd(&w->job_fd);
}

/* Read what the worker sent; store complete replies. */
static void drain(run_ctx *c, worker *w)
{
    while (w->res_fd >= 0) {
        if (w->cap - w->len < 65536) {
            size_t cap = w->cap ? w->cap * 2 : 1 << 17;
            unsigned char *b = realloc(w->buf, cap);
            if (!b) {
                set_err(c, RUN_ENOMEM, "out of memory reading results");
                return;
            }
            w->buf = b;
            w->cap = cap;
        }
        ssize_t k = read(w->res_fd, w->buf + w->len, w->cap - w->len);
        if (k == 0) {
            close_fd(&w->res_fd); /* the worker exited (or is about to) */
            break;
        }
        if (k < 0) {
            if (errno == EINTR)
                continue;
            if (errno != EAGAIN && errno != EWOULDBLOCK)
                close_fd(&w->res_fd);
            break;
        }
        w->len += (size_t)k;
        long used = 0;
        while (w->nq > 0 && (used = take_reply(c, w)) > 0) {
            memmove(w->buf, w->buf + used, w->len - (size_t)used);
            w->len -= (size_t)used;
        }
        if (w->nq > 0 && used < 0) {
            long job = w->q[0];
            requeue_rest(c, w);
            kill_worker(w);
            record_failure(c, job, RUN_STATUS_CRASHED, "malformed reply from the worker");
            close_fd(&w->res_fd);
        }
    }
}

/* Reap the workers whose result pipe reached EOF; record the job a dead
 * worker was running.  Returns how many dead-looking workers are not
 * reaped yet (the kernel may report EOF before the exit status). */
static int reap(run_ctx *c)
{
    int pending = 0;
    for (int i = 0; i < c->nw; i++) {
        worker *w = &c->w[i];
        if (!w->pid || w->res_fd >= 0)
            continue;
        int st;
        pid_t p = waitpid(w->pid, &st, WNOHANG);
        if (p == 0) {
            pending++;
            continue;
        }
        if (w->nq > 0) {
            long job = w->q[0];
            char msg[160];
            int status;
            if (p < 0) {
                status = RUN_STATUS_EXITED;
                snprintf(msg, sizeof msg, "worker lost (waitpid: %s)", strerror(errno));
            } else if (WIFSIGNALED(st)) {
                status = RUN_STATUS_CRASHED;
                snprintf(msg, sizeof msg, "worker killed by signal %d (%s)", WTERMSIG(st),
                         strsignal(WTERMSIG(st)));
            } else {
                status = RUN_STATUS_EXITED;
                snprintf(msg, sizeof msg, "worker exited with status %d before reporting",
                         WIFEXITED(st) ? WEXITSTATUS(st) : -1);
            }
            double started = w->started;
            requeue_rest(c, w);
            record_failure(c, job, status, msg);
            c->r->jobs[job].wall_seconds = ut_now_mono() - started;
        }
        close_fd(&w->job_fd);
        w->pid = 0;
        w->nq = 0;
        w->len = 0;
    }
    return pending;
}

static void check_timeouts(run_ctx *c, double now)
{
    for (int i = 0; i < c->nw; i++) {
        worker *w = &c->w[i];
        if (!w->pid || w->nq == 0 || now - w->started <= c->o->job_timeout)
            continue;
        char msg[160];
        snprintf(msg, sizeof msg, "no result after %g s (--job-timeout); worker killed",
                 c->o->job_timeout);
        long job = w->q[0];
        requeue_rest(c, w); /* recorded now: its death is not the job's any more */
        kill_worker(w);
        record_failure(c, job, RUN_STATUS_TIMEOUT, msg);
        c->r->jobs[job].wall_seconds = now - w->started;
    }
}

/* Stop every worker and wait for it.  SIGKILLed or told EOF, each exits
 * promptly, so the blocking waitpid() cannot hang. */
static void stop_workers(run_ctx *c, int force)
{
    for (int i = 0; i < c->nw; i++) {
        worker *w = &c->w[i];
        if (!w->pid)
            continue;
        if (force)
            kill(w->pid, SIGKILL);
        close_fd(&w->job_fd);
    }
    for (int i = 0; i < c->nw; i++) {
        worker *w = &c->w[i];
        if (!w->pid)
            continue;
        int st;
        while (waitpid(w->pid, &st, 0) < 0 && errno == EINTR)
            ;
        close_fd(&w->res_fd);
        w->pid = 0;
    }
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

/* ---- outputs ------------------------------------------------------------ */

static void csv_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

int run_write_summary(FILE *f, const study *s, const run_results *r)
{
    fputs("job", f);
    for (size_t k = 0; k < s->nswept; k++) {
        fputc(',', f);
        csv_field(f, s->swept_paths[k]);
    }
    fprintf(f, ",model,status,message,%s\n", sim_csv_metrics_header(0));
    for (size_t i = 0; i < s->njobs && i < r->njobs; i++) {
        const run_job *j = &r->jobs[i];
        if (!j->done)
            continue;
        for (int m = 0; m < SIM_NMODELS; m++) {
            if (!(s->models & SIM_MASK(m)))
                continue;
            char row[2048];
            fputs(s->jobs[i].id, f);
            for (size_t k = 0; k < s->nswept; k++) {
                fputc(',', f);
                csv_field(f, s->jobs[i].swept_text[k]);
            }
            fprintf(f, ",%s,%s,", sim_model_names[m], run_status_name(j->res[m].status));
            csv_field(f, j->res[m].message);
            if (sim_csv_metrics(&j->res[m], 0, row, sizeof row) < 0)
                row[0] = '\0';
            fprintf(f, ",%s\n", row);
        }
    }
    return ferror(f) ? -1 : 0;
}

static void json_str(FILE *f, const char *s)
{
    if (!s) {
        fputs("null", f);
        return;
    }
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        switch (*p) {
        case '"': fputs("\\\"", f); break;
        case '\\': fputs("\\\\", f); break;
        case '\n': fputs("\\n", f); break;
        case '\r': fputs("\\r", f); break;
        case '\t': fputs("\\t", f); break;
        default:
            if (*p < 0x20)
                fprintf(f, "\\u%04x", *p);
            else
                fputc(*p, f);
        }
    }
    fputc('"', f);
}

/* The shortest of %.15g / %.17g that reads back exactly; NaN, Inf as null. */
static void json_num(FILE *f, double v)
{
    if (!isfinite(v)) {
        fputs("null", f);
        return;
    }
    char b[40];
    snprintf(b, sizeof b, "%.15g", v);
    if (strtod(b, NULL) != v)
        snprintf(b, sizeof b, "%.17g", v);
    fputs(b, f);
}

static void json_key(FILE *f, const char *k, int *first)
{
    if (!*first)
        fputc(',', f);
    *first = 0;
    json_str(f, k);
    fputc(':', f);
}

static void json_job(FILE *f, const study *s, const run_results *r, size_t i)
{
    const study_job *sj = &s->jobs[i];
    const sim_config *cfg = &sj->cfg;
    const run_job *j = &r->jobs[i];
    int first = 1;
    fputs("    {", f);
    json_key(f, "id", &first);
    json_str(f, sj->id);
    json_key(f, "swept", &first);
    fputc('{', f);
    for (size_t k = 0; k < s->nswept; k++) {
        int kf = k == 0;
        json_key(f, s->swept_paths[k], &kf);
        if (isnan(sj->swept_value[k]))
            json_str(f, sj->swept_text[k]);
        else
            json_num(f, sj->swept_value[k]);
    }
    fputc('}', f);
    json_key(f, "time", &first);
    fputs("{\"end\":", f);
    json_num(f, cfg->t_end);
    fputs(",\"dt\":", f);
    json_num(f, cfg->dt);
    fputc('}', f);
    json_key(f, "solver", &first);
    fputs("{\"rtol\":", f);
    json_num(f, cfg->rtol);
    fputs(",\"atol\":", f);
    json_num(f, cfg->atol);
    fputc('}', f);
    const inp_config *in = &cfg->input;
    json_key(f, "input", &first);
    fputs("{\"amplitude\":", f);
    json_num(f, in->amplitude);
    fputs(",\"pulse_width\":", f);
    if (in->matched)
        json_str(f, "matched");
    else
        json_num(f, in->pulse_width);
    fputs(",\"pulse_onset\":", f);
    json_num(f, in->pulse_onset);
    fputs(",\"pulse_ag\":", f);
    json_num(f, in->pulse_ag);
    fputs(",\"pulse_ant\":", f);
    json_num(f, in->pulse_ant);
    fputs(",\"step_ag\":", f); /* null: solved per model (see models.*.step_ag) */
    json_num(f, in->step_ag);
    fputs(",\"step_ant\":", f);
    json_num(f, in->step_ant);
    fputs(",\"initial\":", f);
    json_str(f, in->initial == INP_INITIAL_EQUILIBRIUM ? "equilibrium" : "thesis");
    fputc('}', f);
    json_key(f, "done", &first);
    fputs(j->done ? "true" : "false", f);
    json_key(f, "wall_seconds", &first);
    json_num(f, j->wall_seconds);
    json_key(f, "models", &first);
    fputc('{', f);
    int mf = 1;
    size_t nt;
    const prm_info *t = prm_table(&nt);
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(s->models & SIM_MASK(m)))
            continue;
        const sim_result *res = &j->res[m];
        json_key(f, sim_model_names[m], &mf);
        fputs("{\"status\":", f);
        json_str(f, j->done ? run_status_name(res->status) : "not-run");
        fputs(",\"message\":", f);
        json_str(f, res->message);
        fputs(",\"cpu_seconds\":", f);
        json_num(f, j->done ? res->m.cpu_seconds : (double)NAN);
        fputs(",\"pulse_width\":", f);
        json_num(f, j->done && res->status == SIM_OK ? res->m.pulse_width : (double)NAN);
        fputs(",\"step_ag\":", f);
        json_num(f, j->done ? res->step_ag : (double)NAN);
        fputs(",\"step_ant\":", f);
        json_num(f, j->done ? res->step_ant : (double)NAN);
        fputs(",\"params\":{", f);
        const prm_values *p = &cfg->prm[m];
        for (size_t k = 0; k < nt; k++) {
            int pf = k == 0;
            json_key(f, t[k].key, &pf);
            json_num(f, prm_get(p, &t[k]));
        }
        fputs("},\"derived\":{\"G\":", f);
        json_num(f, p->G);
        fputs(",\"Bg_reduced_effective\":", f);
        json_num(f, p->Bg_red_eff);
        fputs(",\"ltmp\":", f);
        json_num(f, p->ltmp);
        fputs("}}", f);
    }
    fputs("}}", f);
}

static int write_json(FILE *f, const study *s, const run_results *r, const run_options *o)
{
    char host[256] = "unknown";
    if (gethostname(host, sizeof host) != 0)
        snprintf(host, sizeof host, "unknown");
    host[sizeof host - 1] = '\0';
    fputs("{\n  \"name\": ", f);
    json_str(f, s->name);
    fputs(",\n  \"title\": ", f);
    json_str(f, s->title);
    fputs(",\n  \"description\": ", f);
    json_str(f, s->description);
    fputs(",\n  \"source\": ", f);
    json_str(f, s->path);
    fputs(",\n  \"engine_version\": ", f);
    json_str(f, SAC_VERSION);
    fputs(",\n  \"git_commit\": ", f);
    json_str(f, SAC_GIT_COMMIT);
    fputs(",\n  \"started\": ", f);
    json_str(f, r->started);
    fputs(",\n  \"host\": ", f);
    json_str(f, host);
    fprintf(f, ",\n  \"workers\": %d,\n  \"job_timeout\": ", r->workers);
    json_num(f, o->job_timeout);
    fputs(",\n  \"wall_seconds\": ", f);
    json_num(f, r->wall_seconds);
    fputs(",\n  \"models\": [", f);
    int first = 1;
    for (int m = 0; m < SIM_NMODELS; m++)
        if (s->models & SIM_MASK(m)) {
            if (!first)
                fputc(',', f);
            first = 0;
            json_str(f, sim_model_names[m]);
        }
    fputs("],\n  \"swept\": [", f);
    for (size_t k = 0; k < s->nswept; k++) {
        if (k)
            fputc(',', f);
        json_str(f, s->swept_paths[k]);
    }
    fprintf(f, "],\n  \"trajectories\": %s,\n  \"njobs\": %zu,\n  \"ok\": %zu,\n  \"failed\": %zu,\n",
            s->trajectories ? "true" : "false", s->njobs, r->nok, r->nfailed);
    fprintf(f, "  \"reused\": %zu,\n", r->nreused);
    if (o->shard.count)
        fprintf(f, "  \"shard\": {\"index\": %d, \"count\": %d, \"jobs\": %zu},\n",
                o->shard.index, o->shard.count, r->nwant);
    fputs("  \"jobs\": [\n", f);
    size_t left = r->nwant;
    for (size_t i = 0; i < s->njobs; i++) {
        if (!shard_owns(&o->shard, i))
            continue; /* a shard's study.json lists its own jobs */
        json_job(f, s, r, i);
        fputs(--left ? ",\n" : "\n", f);
    }
    fputs("  ]\n}\n", f);
    return ferror(f) ? -1 : 0;
}

static int make_dirs(run_ctx *c)
{
    char d[4200];
    const char *sub[] = {"", "/figures", "/.cache", "/trajectories"};
    for (int i = 0; i < 4; i++) {
        if (i == 3 && !c->s->trajectories)
            break;
        snprintf(d, sizeof d, "%s%s", c->r->outdir, sub[i]);
        if (ut_mkdir_p(d) != 0) {
            set_err(c, RUN_EIO, "cannot create directory '%s': %s", d, strerror(errno));
            return -1;
        }
    }
    return 0;
}

int run_lock(const char *dir, int *code, char *err, size_t errlen)
{
    char path[4200];
    *code = RUN_EIO;
    if (snprintf(path, sizeof path, "%s/.lock", dir) >= (int)sizeof path) {
        snprintf(err, errlen, "output directory name too long");
        return -1;
    }
    int fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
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

/* Phase 1 of one output: written under ut_out's temporary name and synced
 * now, so that a failing disk shows before anything moved; phase 2 is
 * ut_out_commit(), the rename. */
static int stage(run_ctx *c, ut_out *o, const char *fin, int (*fill)(FILE *, void *), void *ctx)
{
    int rc = -1;
    if (ut_out_open(o, fin) == 0) {
        errno = 0;
        rc = fill(o->f, ctx);
        if (rc == 0 && (fflush(o->f) != 0 || (!o->direct && fsync(fileno(o->f)) != 0)))
            rc = -1;
        if (rc) {
            int e = errno ? errno : EIO;
            ut_out_abort(o);
            errno = e;
        }
    }
    if (rc)
        set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(errno));
    return rc;
}

static int fill_summary(FILE *f, void *ctx)
{
    const run_ctx *c = ctx;
    return run_write_summary(f, c->s, c->r);
}

static int fill_json(FILE *f, void *ctx)
{
    const run_ctx *c = ctx;
    return write_json(f, c->s, c->r, c->o);
}

/* Remove the files of OUTDIR/sub whose name holds ".tmp." (a killed
 * runner's or worker's leftovers; this run's own at its end), and with
 * cache != 0 also the cache files whose key no accepted record has (all of
 * them on a fresh run). */
static void sweep_dir(run_ctx *c, const char *sub, int cache)
{
    char dir[4200], path[4600];
    snprintf(dir, sizeof dir, "%s%s", c->r->outdir, sub);
    DIR *d = opendir(dir);
    if (!d)
        return; /* not there: nothing to sweep */
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *n = e->d_name;
        int drop = ut_is_temp_name(n);
        if (!drop && cache && n[0] != '.') {
            /* <16 hex>-<model>.csv: kept while a reused record names it */
            char hex[17] = "";
            uint64_t k;
            if (strlen(n) >= 17)
                memcpy(hex, n, 16);
            drop = strlen(n) < 17 || n[16] != '-' || key_parse(hex, &k) != 0 ||
                   !c->reused_key || !bsearch(&k, c->reused_key, c->nreused_key,
                                               sizeof *c->reused_key, ut_cmp_u64);
        }
        if (drop && snprintf(path, sizeof path, "%s/%s", dir, n) < (int)sizeof path)
            unlink(path);
    }
    closedir(d);
}

static void remove_tmps(run_ctx *c)
{
    sweep_dir(c, "", 0);
    sweep_dir(c, "/trajectories", 0);
    sweep_dir(c, "/.cache", 0);
}

/* Put one file in place under a temporary name: a hard link to the cache
 * file (no copy, and the cache keeps it for a later resume), or a copy where
 * links do not work (another file system).  Returns 0 or an errno. */
static int copy_file(const char *from, const char *to)
{
    int in = open(from, O_RDONLY | O_CLOEXEC), out = -1, e = 0;
    if (in < 0)
        return errno;
    if ((out = open(to, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666)) < 0) {
        e = errno;
        close(in);
        return e;
    }
    char buf[1 << 16];
    for (;;) {
        ssize_t k = read(in, buf, sizeof buf);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            e = errno;
            break;
        }
        if (k == 0)
            break;
        if (run_write_all(out, buf, (size_t)k) != 0) {
            e = errno;
            break;
        }
    }
    close(in);
    if (close(out) != 0 && !e)
        e = errno;
    if (e)
        unlink(to);
    return e;
}

static int link_or_copy(const char *from, const char *to)
{
    if (link(from, to) == 0)
        return 0;
    if (errno == EEXIST) { /* a stale name the sweep could not remove */
        unlink(to);
        if (link(from, to) == 0)
            return 0;
    }
    return copy_file(from, to);
}

typedef struct manifest_fill {
    shard_manifest m;
    const char **ids;
} manifest_fill;

static int fill_manifest(FILE *f, void *ctx)
{
    manifest_fill *mf = ctx;
    return shard_manifest_write(f, &mf->m, mf->ids);
}

/* OUTDIR/manifest.txt of a shard, staged into o: commit() renames it. */
static int stage_manifest(run_ctx *c, ut_out *o, const char *fin)
{
    manifest_fill mf;
    shard_manifest *m = &mf.m;
    memset(&mf, 0, sizeof mf);
    snprintf(m->study, sizeof m->study, "%s", c->s->name);
    snprintf(m->study_file, sizeof m->study_file, "%s", c->s->path);
    snprintf(m->engine, sizeof m->engine, "%s", key_engine_id());
    m->spec = c->o->shard;
    m->njobs_total = c->s->njobs;
    if (c->o->study_hash_set) {
        m->study_hash = c->o->study_hash;
    } else if (shard_file_hash(c->s->path, &m->study_hash) != 0) {
        set_err(c, RUN_EIO, "cannot read the study file '%s' for the manifest: %s", c->s->path,
                strerror(errno));
        return -1;
    }
    m->job = calloc(c->r->nwant + 1, sizeof *m->job);
    m->key = calloc(c->r->nwant + 1, sizeof *m->key);
    mf.ids = calloc(c->r->nwant + 1, sizeof *mf.ids);
    int rc = -1;
    if (!m->job || !m->key || !mf.ids) {
        set_err(c, RUN_ENOMEM, "out of memory");
        goto out;
    }
    for (size_t i = 0; i < c->s->njobs; i++)
        if (shard_owns(&m->spec, i)) {
            m->job[m->n] = i;
            m->key[m->n] = c->keys[i];
            mf.ids[m->n++] = c->s->jobs[i].id;
        }
    rc = stage(c, o, fin, fill_manifest, &mf);
out:
    free(m->job);
    free(m->key);
    free(mf.ids);
    return rc;
}

/* Does this run put job i's trajectory of model m in place? */
static int traj_wanted(const run_ctx *c, size_t i, int m)
{
    return c->s->trajectories && (c->s->models & SIM_MASK(m)) && shard_owns(&c->o->shard, i) &&
           c->r->jobs[i].res[m].status == SIM_OK;
}

/* After summary.csv is in place: remove the files of trajectories/ this run
 * did not produce (a failed run's, a job no longer in the study), so that
 * the directory holds what a fresh run would write. */
static void remove_stale_trajs(run_ctx *c)
{
    char dir[4200], path[4600];
    snprintf(dir, sizeof dir, "%s/trajectories", c->r->outdir);
    size_t n = 0, cap = 0, bytes = 0, used = 0;
    for (size_t i = 0; i < c->s->njobs; i++)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (traj_wanted(c, i, m)) {
                cap++;
                bytes += strlen(c->s->jobs[i].id) + strlen(sim_model_names[m]) + 6;
            }
    char **keep = calloc(cap + 1, sizeof *keep);
    char *names = malloc(bytes + 1);
    if (!keep || !names)
        goto out; /* out of memory: the stale files stay, nothing is wrong */
    for (size_t i = 0; i < c->s->njobs; i++)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (traj_wanted(c, i, m)) {
                keep[n] = names + used;
                used += (size_t)snprintf(keep[n], bytes + 1 - used, "%s-%s.csv",
                                         c->s->jobs[i].id, sim_model_names[m]) + 1;
                n++;
            }
    if (n)
        qsort(keep, n, sizeof *keep, ut_cmp_str);
    DIR *d = opendir(dir);
    if (!d)
        goto out;
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *nm = e->d_name;
        size_t len = strlen(nm);
        if (nm[0] == '.' || len < 4 || strcmp(nm + len - 4, ".csv") != 0)
            continue;
        if (n && bsearch(&nm, keep, n, sizeof *keep, ut_cmp_str))
            continue;
        if (snprintf(path, sizeof path, "%s/%s", dir, nm) < (int)sizeof path)
            unlink(path);
    }
    closedir(d);
    if (!c->s->trajectories)
        rmdir(dir); /* as a fresh run without trajectories has none (fails if not empty) */
out:
    free(keep);
    free(names);
}

/* The outputs, in two phases.  First every file is prepared under its
 * temporary name (summary.csv, study.json, the manifest, each trajectory
 * linked or copied from the cache), each checked; a failure there removes
 * the temporaries and leaves every old output as it was.  Only then are
 * they renamed: the trajectories, the manifest, study.json, and summary.csv
 * last (when it is there, so is the rest of this run).  The files of the
 * previous run that this one does not produce go after that. */
static int commit(run_ctx *c)
{
    char sum[4200], js[4200], mf[4200], tdir[4200];
    ut_out o_sum = {0}, o_js = {0}, o_mf = {0};
    snprintf(sum, sizeof sum, "%s/summary.csv", c->r->outdir);
    snprintf(js, sizeof js, "%s/study.json", c->r->outdir);
    snprintf(mf, sizeof mf, "%s/manifest.txt", c->r->outdir);
    snprintf(tdir, sizeof tdir, "%s/trajectories", c->r->outdir);
    int shard = c->o->shard.count != 0;

    /* phase 1: everything under its temporary name */
    if (stage(c, &o_sum, sum, fill_summary, c) != 0 || stage(c, &o_js, js, fill_json, c) != 0 ||
        (shard && stage_manifest(c, &o_mf, mf) != 0))
        goto fail;
    for (size_t i = 0; i < c->s->njobs && !c->fatal; i++)
        for (int m = 0; m < SIM_NMODELS && !c->fatal; m++) {
            if (!traj_wanted(c, i, m))
                continue;
            char tmp[4200], fin[4200], src[4300];
            struct stat st;
            traj_path(tmp, sizeof tmp, c, i, m, 1);
            traj_path(fin, sizeof fin, c, i, m, 0);
            /* what would make the rename fail, found before anything moved */
            if (lstat(fin, &st) == 0 && S_ISDIR(st.st_mode)) {
                set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(EISDIR));
                break;
            }
            cache_path(src, sizeof src, c->r->outdir, c->keys[i], m, 0);
            int e = link_or_copy(src, tmp);
            if (e)
                set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(e));
        }
    if (c->fatal)
        goto fail;

    /* phase 2: the renames, summary.csv last */
    for (size_t i = 0; i < c->s->njobs && !c->fatal; i++)
        for (int m = 0; m < SIM_NMODELS && !c->fatal; m++) {
            if (!traj_wanted(c, i, m))
                continue;
            char tmp[4200], fin[4200];
            traj_path(tmp, sizeof tmp, c, i, m, 1);
            traj_path(fin, sizeof fin, c, i, m, 0);
            if (rename(tmp, fin) != 0)
                set_err(c, RUN_EIO, "cannot rename '%s' to '%s': %s", tmp, fin, strerror(errno));
            /* rename() of two links to one file does nothing and leaves tmp */
            unlink(tmp);
        }
    if (c->fatal)
        goto fail;
    if (c->s->trajectories && ut_fsync_path(tdir) != 0) {
        set_err(c, RUN_EIO, "cannot sync '%s': %s", tdir, strerror(errno));
        goto fail;
    }
    ut_out *staged[3] = {&o_mf, &o_js, &o_sum};
    const char *fins[3] = {mf, js, sum};
    for (int k = shard ? 0 : 1; k < 3; k++)
        if (ut_out_commit(staged[k]) != 0) {
            set_err(c, RUN_EIO, "cannot write '%s': %s", fins[k], strerror(errno));
            goto fail;
        }
    if (ut_fsync_path(c->r->outdir) != 0) {
        set_err(c, RUN_EIO, "cannot sync '%s': %s", c->r->outdir, strerror(errno));
        return -1;
    }
    remove_stale_trajs(c);
    return 0;
fail:
    ut_out_abort(&o_sum);
    ut_out_abort(&o_js);
    ut_out_abort(&o_mf);
    remove_tmps(c);
    return -1;
}

/* ---- the entry point ---------------------------------------------------- */

static int parse_faults(run_ctx *c)
{
    const char *env = getenv("SACCADE_TEST_FAULT");
    if (ut_faults_parse(env, &c->faults, &c->nfaults) == 0)
        return 0;
    if (errno == ENOMEM)
        set_err(c, RUN_ENOMEM, "out of memory");
    else
        set_err(c, RUN_EARG,
                "SACCADE_TEST_FAULT: expected JOBID:KIND[,JOBID:KIND...] with KIND 1-4, got '%s'", env);
    return -1;
}

/* ---- resume and seeding -------------------------------------------------- */

/* Is the file at path size bytes with key_hash() sum? */
static int file_matches(const char *path, uint64_t size, uint64_t sum)
{
    struct stat st;
    uint64_t h;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode) && (uint64_t)st.st_size == size &&
           shard_file_hash(path, &h) == 0 && h == sum;
}

/* Verify the trajectories a record relies on; a foreign record's come from
 * DIR/trajectories/<id>-<model>.csv (any job with the key) and are put into
 * this run's cache.  Returns 1 when every one is there and intact. */
static int record_trajs_ok(run_ctx *c, const run_record *rec, const char *dir, int foreign,
                           const key_ix *first, const key_ix *end)
{
    if (!c->s->trajectories)
        return 1;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(c->s->models & SIM_MASK(m)) || rec->res[m].status != SIM_OK)
            continue;
        char own[4300], src[4600];
        cache_path(own, sizeof own, c->r->outdir, rec->key, m, 0);
        if (!foreign) {
            if (!file_matches(own, rec->tsize[m], rec->tsum[m]))
                return 0;
            continue;
        }
        int found = 0;
        for (const key_ix *x = first; x < end && !found; x++) {
            snprintf(src, sizeof src, "%s/trajectories/%s-%s.csv", dir, c->s->jobs[x->job].id,
                     sim_model_names[m]);
            found = file_matches(src, rec->tsize[m], rec->tsum[m]);
        }
        if (!found)
            return 0;
        char tmp[4300];
        cache_path(tmp, sizeof tmp, c->r->outdir, rec->key, m, c->self);
        int e = link_or_copy(src, tmp);
        if (e || rename(tmp, own) != 0) {
            set_err(c, RUN_EIO, "cannot write '%s': %s", own, strerror(e ? e : errno));
            unlink(tmp);
            return 0;
        }
    }
    return 1;
}

/* Did the run that wrote the record write the trajectories of its ok
 * models?  (A file is never empty: it has a header line.) */
static int record_has_trajs(const run_record *rec)
{
    for (int m = 0; m < SIM_NMODELS; m++)
        if ((rec->models & SIM_MASK(m)) && rec->res[m].status == SIM_OK && rec->tsize[m] == 0)
            return 0;
    return 1;
}

/* Does the record hold a runner status (crashed, timeout, exited)?  Such a
 * record is a failed row for merge but no result for --resume. */
static int record_runner_failed(const run_record *rec)
{
    for (int m = 0; m < SIM_NMODELS; m++)
        if ((rec->models & SIM_MASK(m)) && rec->res[m].status >= RUN_STATUS_CRASHED &&
            rec->res[m].status <= RUN_STATUS_EXITED)
            return 1;
    return 0;
}

/* Take the verified records of DIR/.results (see runner.h, "Resume"). */
static int load_records(run_ctx *c, const char *dir, int foreign)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/.results", dir);
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT && !foreign)
            return 0; /* nothing to resume from: a fresh start */
        set_err(c, foreign ? RUN_EMISSING : RUN_EIO, "cannot read '%s': %s", path, strerror(errno));
        return -1;
    }
    const study *s = c->s;
    run_results *r = c->r;
    run_record rec;
    for (;;) {
        size_t got = 0;
        while (got < sizeof rec) {
            ssize_t k = read(fd, (char *)&rec + got, sizeof rec - got);
            if (k < 0 && errno == EINTR)
                continue;
            if (k <= 0)
                break;
            got += (size_t)k;
        }
        if (got == 0)
            break;
        if (got < sizeof rec) {
            r->nrejected++; /* a record cut short by a kill mid-write */
            break;
        }
        if (rec.magic != RUN_REC_MAGIC || rec.size != sizeof rec || rec.check != rec_check(&rec) ||
            strncmp(rec.engine, key_engine_id(), sizeof rec.engine) != 0) {
            r->nrejected++; /* damaged, or another build's */
            continue;
        }
        /* the jobs of this run with the key */
        size_t a = 0, b = s->njobs; /* the first of the key's range */
        while (a < b) {
            size_t mid = a + (b - a) / 2;
            if (c->kix[mid].key < rec.key)
                a = mid + 1;
            else
                b = mid;
        }
        size_t e = a;
        int wanted = 0, open_job = 0;
        while (e < s->njobs && c->kix[e].key == rec.key) {
            size_t j = c->kix[e].job;
            if (shard_owns(&c->o->shard, j)) {
                wanted = 1;
                open_job |= !r->jobs[j].done;
            }
            e++;
        }
        if (!wanted || rec.models != s->models) {
            r->nstale++;
            continue;
        }
        if (!open_job)
            continue; /* a duplicate of a record already taken */
        if (!foreign && record_runner_failed(&rec))
            continue; /* a crash, a timeout, an exit: --resume runs it again */
        if (s->trajectories && !record_has_trajs(&rec)) {
            r->nstale++; /* of a run without trajectories: intact, not what is needed */
            continue;
        }
        if (!record_trajs_ok(c, &rec, dir, foreign, c->kix + a, c->kix + e)) {
            if (c->fatal)
                break;
            r->nrejected++;
            continue;
        }
        for (size_t x = a; x < e; x++) {
            size_t j = c->kix[x].job;
            run_job *jb = &r->jobs[j];
            if (!shard_owns(&c->o->shard, j) || jb->done)
                continue;
            int ok = 1;
            for (int m = 0; m < SIM_NMODELS; m++)
                if (s->models & SIM_MASK(m)) {
                    jb->res[m] = rec.res[m];
                    ok &= rec.res[m].status == SIM_OK;
                }
            jb->done = 1;
            r->ndone++;
            r->nreused++;
            if (ok)
                r->nok++;
            else
                r->nfailed++;
        }
        if (c->nacc == c->capacc) {
            size_t cap = c->capacc ? 2 * c->capacc : 64;
            run_record *p = realloc(c->acc, cap * sizeof *p);
            if (!p) {
                set_err(c, RUN_ENOMEM, "out of memory reading '%s'", path);
                break;
            }
            c->acc = p;
            c->capacc = cap;
        }
        c->acc[c->nacc++] = rec;
    }
    close(fd);
    return c->fatal ? -1 : 0;
}

static int fill_records(FILE *f, void *ctx)
{
    const run_ctx *c = ctx;
    return c->nacc && fwrite(c->acc, sizeof *c->acc, c->nacc, f) != c->nacc ? -1 : 0;
}

/* Start this run's .results with the accepted records (a new file renamed
 * over the old one: a failure here leaves the old cache), then keep it open
 * for appending. */
static int open_records(run_ctx *c)
{
    char fin[4200];
    snprintf(fin, sizeof fin, "%s/.results", c->r->outdir);
    if (ut_write_file(fin, fill_records, c) != 0) {
        set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(errno));
        return -1;
    }
    /* the rename itself survives a crash of the machine only once the
     * directory is synced */
    if (ut_fsync_path(c->r->outdir) != 0) {
        set_err(c, RUN_EIO, "cannot sync '%s': %s", c->r->outdir, strerror(errno));
        return -1;
    }
    /* we hold the lock: the file renamed into place is the one appended to */
    int fd = open(fin, O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0) {
        set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(errno));
        return -1;
    }
    c->rec_fd = fd;
    c->last_sync = ut_now_mono();
    return 0;
}

/* Keys, the caches, the jobs left to compute. */
static int prepare_jobs(run_ctx *c)
{
    const study *s = c->s;
    run_results *r = c->r;
    if (!(c->keys = calloc(s->njobs, sizeof *c->keys)) ||
        !(c->kix = calloc(s->njobs, sizeof *c->kix)) ||
        !(c->todo = calloc(s->njobs, sizeof *c->todo))) {
        set_err(c, RUN_ENOMEM, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < s->njobs; i++) {
        c->keys[i] = key_job(&s->jobs[i].cfg);
        c->kix[i] = (key_ix){c->keys[i], i};
        r->nwant += shard_owns(&c->o->shard, i);
    }
    qsort(c->kix, s->njobs, sizeof *c->kix, key_ix_cmp);
    /* a killed runner's leftovers go first, before anything is trusted */
    remove_tmps(c);
    if (c->o->nseed > 0) {
        for (int k = 0; k < c->o->nseed; k++)
            if (load_records(c, c->o->seed_dirs[k], 1) != 0)
                return -1;
    } else if (c->o->resume && load_records(c, r->outdir, 0) != 0) {
        return -1;
    }
    if (c->nacc && !(c->reused_key = calloc(c->nacc, sizeof *c->reused_key))) {
        set_err(c, RUN_ENOMEM, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < c->nacc; i++)
        c->reused_key[i] = c->acc[i].key;
    c->nreused_key = c->nacc;
    if (c->nreused_key) /* qsort(NULL, 0, ...) is undefined */
        qsort(c->reused_key, c->nreused_key, sizeof *c->reused_key, ut_cmp_u64);
    sweep_dir(c, "/.cache", 1); /* a fresh run: the whole old cache */
    if (open_records(c) != 0)
        return -1;
    for (size_t i = 0; i < s->njobs; i++)
        if (shard_owns(&c->o->shard, i) && !r->jobs[i].done)
            c->todo[c->ntodo++] = i;
    if (c->o->nseed > 0 && c->ntodo > 0) {
        char ids[256] = "";
        size_t len = 0;
        for (size_t k = 0; k < c->ntodo && k < 8; k++)
            len += (size_t)snprintf(ids + len, sizeof ids - len, "%s%s", k ? ", " : "",
                                    s->jobs[c->todo[k]].id);
        set_err(c, RUN_EMISSING, "%zu job%s without a valid result in the shards (%s%s)",
                c->ntodo, c->ntodo == 1 ? "" : "s", ids, c->ntodo > 8 ? ", ..." : "");
        return -1;
    }
    return 0;
}

int run_study(const study *s, const run_options *o, run_results **out, char *err, size_t errlen)
{
    run_ctx ctx = {0};
    run_ctx *c = &ctx;
    struct sigaction sa, old_int, old_term, old_pipe, old_xfsz;
    int handlers = 0;
    run_results *r = NULL;
    if (err && errlen)
        err[0] = '\0';
    *out = NULL;
    c->s = s;
    c->o = o;
    c->err = err;
    c->errlen = errlen;
    c->self = (long)getpid();
    c->t0 = ut_now_mono();
    c->rec_fd = -1;
    c->lock_fd = -1;

    if (!(r = calloc(1, sizeof *r)) || !(r->jobs = calloc(s->njobs, sizeof *r->jobs))) {
        free(r);
        r = NULL;
        set_err(c, RUN_ENOMEM, "out of memory");
        goto done;
    }
    *out = r;
    c->r = r;
    r->study = s;
    r->njobs = s->njobs;
    if (o->jobs < 1 || !(o->job_timeout > 0) || !o->out_dir) {
        set_err(c, RUN_EARG, "bad run options (jobs %d, timeout %g)", o->jobs, o->job_timeout);
        goto done;
    }
    int ol = o->shard.count
                 ? snprintf(r->outdir, sizeof r->outdir, "%s/%s/shards/%d-of-%d", o->out_dir,
                            s->name, o->shard.index, o->shard.count)
                 : snprintf(r->outdir, sizeof r->outdir, "%s/%s", o->out_dir, s->name);
    if (o->shard.count && (o->shard.index < 1 || o->shard.index > o->shard.count)) {
        set_err(c, RUN_EARG, "bad shard %d of %d", o->shard.index, o->shard.count);
        goto done;
    }
    if (ol < 0 || ol >= (int)sizeof r->outdir) {
        set_err(c, RUN_EARG, "output directory name too long");
        goto done;
    }
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(r->started, sizeof r->started, "%Y-%m-%dT%H:%M:%SZ", &tm);
    if (parse_faults(c) != 0)
        goto done;
    c->keep = o->keep_trajectories;
    c->want_traj = s->trajectories || c->keep;
    c->bar = o->progress == RUN_PROGRESS_BAR ||
             (o->progress == RUN_PROGRESS_AUTO && isatty(STDERR_FILENO));

    /* Handlers first, before any fork: a signal could come at any time and
     * must find the workers known and the flag in place. */
    got_signal = 0;
    if (pipe(sig_pipe) != 0) {
        set_err(c, RUN_EFORK, "pipe: %s", strerror(errno));
        goto done;
    }
    for (int i = 0; i < 2; i++)
        fcntl(sig_pipe[i], F_SETFL, fcntl(sig_pipe[i], F_GETFL) | O_NONBLOCK);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: poll() returns EINTR */
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    sa.sa_handler = SIG_IGN; /* a dead worker's pipe gives EPIPE, not death */
    sigaction(SIGPIPE, &sa, &old_pipe);
    /* past a file size limit write() fails with EFBIG, reported, instead of
     * SIGXFSZ killing the runner with its outputs half written */
    sigaction(SIGXFSZ, &sa, &old_xfsz);
    handlers = 1;
    if (make_dirs(c) != 0)
        goto done;
    /* the lock before anything is read or swept: another runner's temporary
     * files and records are not ours to touch */
    if (!o->locked) {
        char lerr[4600];
        int code;
        if ((c->lock_fd = run_lock(r->outdir, &code, lerr, sizeof lerr)) < 0) {
            set_err(c, code, "%s", lerr);
            goto done;
        }
    }
    if (prepare_jobs(c) != 0)
        goto done;

    /* the pool: never more workers than jobs to compute */
    c->nw = o->jobs < (long)c->ntodo ? o->jobs : (int)c->ntodo;
    r->workers = c->nw;
    if (!(c->w = calloc((size_t)c->nw + 1, sizeof *c->w)) ||
        !(c->requeue = calloc((size_t)c->nw * RUN_DEPTH + 1, sizeof *c->requeue))) {
        set_err(c, RUN_ENOMEM, "out of memory");
        goto done;
    }
    for (int i = 0; i < c->nw; i++)
        c->w[i].job_fd = c->w[i].res_fd = -1;

    struct pollfd *pfd = calloc((size_t)c->nw + 1, sizeof *pfd);
    int *pw = calloc((size_t)c->nw + 1, sizeof *pw);
    if (!pfd || !pw) {
        free(pfd);
        free(pw);
        set_err(c, RUN_ENOMEM, "out of memory");
        goto done;
    }
    int pending = 0;
    while (r->ndone < r->nwant && !got_signal && !c->fatal) {
        /* keep the pool full while jobs remain */
        for (int i = 0; i < c->nw && jobs_left(c) > 0; i++)
            if (!c->w[i].pid && spawn(c, i) != 0 && !live_workers(c)) {
                set_err(c, RUN_EFORK, "cannot start a worker: %s", strerror(errno));
                break;
            }
        if (c->fatal)
            break;
        for (int i = 0; i < c->nw; i++) {
            worker *w = &c->w[i];
            if (!w->pid || w->job_fd < 0)
                continue;
            /* a second job in flight only while there are plenty left, so
             * that none waits behind a slow one at the end */
            int depth = jobs_left(c) > (size_t)c->nw ? RUN_DEPTH : 1;
            while (w->nq < depth && jobs_left(c) > 0 && w->job_fd >= 0)
                send_job(c, w);
            if (w->nq == 0 && jobs_left(c) == 0)
                close_fd(&w->job_fd); /* nothing left: let it exit */
        }
        int np = 0;
        pfd[np] = (struct pollfd){sig_pipe[0], POLLIN, 0};
        pw[np++] = -1;
        double now = ut_now_mono(), wait = 0.1; /* progress redraws */
        for (int i = 0; i < c->nw; i++) {
            worker *w = &c->w[i];
            if (w->pid && w->res_fd >= 0) {
                pfd[np] = (struct pollfd){w->res_fd, POLLIN, 0};
                pw[np++] = i;
            }
            if (w->pid && w->nq > 0)
                wait = fmin(wait, w->started + o->job_timeout - now);
        }
        if (pending)
            wait = fmin(wait, 0.002);
        int ms = wait <= 0 ? 0 : (int)ceil(wait * 1000);
        int n = poll(pfd, (nfds_t)np, ms);
        if (n < 0 && errno != EINTR) {
            set_err(c, RUN_EFORK, "poll: %s", strerror(errno));
            break;
        }
        if (n > 0) {
            for (int k = 0; k < np; k++) {
                if (!pfd[k].revents)
                    continue;
                if (pw[k] < 0) {
                    char b[64];
                    while (read(sig_pipe[0], b, sizeof b) > 0)
                        ;
                } else {
                    drain(c, &c->w[pw[k]]);
                }
            }
        }
        check_timeouts(c, ut_now_mono());
        pending = reap(c);
        progress(c, 0);
    }
    free(pfd);
    free(pw);

    if (got_signal || c->fatal) {
        stop_workers(c, 1);
        if (c->bar && c->last_draw > 0 && !o->quiet)
            fputc('\n', stderr); /* end the bar's line before the message */
        remove_tmps(c);
        if (got_signal && !c->fatal) {
            r->signal = got_signal;
            set_err(c, RUN_EINTERRUPTED,
                    "interrupted (signal %d, %s): %zu of %zu jobs done, outputs not written "
                    "(the finished jobs are kept for --resume)",
                    (int)got_signal, strsignal(got_signal), r->ndone, r->nwant);
        }
        goto done;
    }
    stop_workers(c, 0);
    remove_tmps(c); /* what killed workers (timeouts, crashes) left in the cache */
    if (c->rec_fd >= 0 && fdatasync(c->rec_fd) != 0)
        set_err(c, RUN_EIO, "cannot write '%s/.results': %s", r->outdir, strerror(errno));
    if (c->fatal)
        goto done;
    progress(c, 1);
    r->wall_seconds = ut_now_mono() - c->t0;

    /* Hold SIGINT/SIGTERM over the renames so that a run is either all
     * there or not at all; a signal meanwhile counts after them. */
    sigset_t block, old_mask;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    sigprocmask(SIG_BLOCK, &block, &old_mask);
    int crc = commit(c);
    sigprocmask(SIG_SETMASK, &old_mask, NULL);
    if (crc != 0)
        goto done;
    if (o->figures) {
        char figdir[4200], ferr[512] = "";
        snprintf(figdir, sizeof figdir, "%s/figures", r->outdir);
        if (o->figures(s, r, figdir, o->figures_data, ferr, sizeof ferr) < 0)
            set_err(c, RUN_EIO, "figures: %s", ferr[0] ? ferr : "failed");
    }
    if (got_signal && !c->fatal) {
        r->signal = got_signal;
        set_err(c, RUN_EINTERRUPTED,
                "interrupted (signal %d, %s) after the outputs were written", (int)got_signal,
                strsignal(got_signal));
    }

done:
    if (c->rec_fd >= 0) {
        fdatasync(c->rec_fd); /* what was recorded survives a crash of the machine too */
        close_fd(&c->rec_fd);
    }
    close_fd(&c->lock_fd); /* last: the outputs and the cache are complete */
    if (handlers) {
        sigaction(SIGINT, &old_int, NULL);
        sigaction(SIGTERM, &old_term, NULL);
        sigaction(SIGPIPE, &old_pipe, NULL);
        sigaction(SIGXFSZ, &old_xfsz, NULL);
    }
    close_fd(&sig_pipe[0]);
    close_fd(&sig_pipe[1]);
    if (c->w)
        for (int i = 0; i < c->nw; i++)
            free(c->w[i].buf);
    free(c->w);
    free(c->requeue);
    free(c->faults);
    free(c->keys);
    free(c->kix);
    free(c->todo);
    free(c->acc);
    free(c->reused_key);
    if (r && !r->wall_seconds)
        r->wall_seconds = ut_now_mono() - c->t0;
    if (c->fatal)
        return c->fatal;
    return r->nfailed ? RUN_FAILED : RUN_OK;
}
