/* pool.c - the worker pool: fork, feed, poll, reap (see pool.h). */
#include "run/pool.h"

#include "run/run_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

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

static void close_fd(int *fd)
{
    if (*fd >= 0)
        close(*fd);
    *fd = -1;
}

int pool_signals_catch(run_ctx *c, pool_sigsave *save)
{
    struct sigaction sa;
    save->set = 0;
    got_signal = 0;
    if (pipe(sig_pipe) != 0) {
        run_set_err(c, RUN_EFORK, "pipe: %s", strerror(errno));
        return -1;
    }
    for (int i = 0; i < 2; i++)
        fcntl(sig_pipe[i], F_SETFL, fcntl(sig_pipe[i], F_GETFL) | O_NONBLOCK);
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: poll() returns EINTR */
    sigaction(SIGINT, &sa, &save->old_int);
    sigaction(SIGTERM, &sa, &save->old_term);
    sa.sa_handler = SIG_IGN; /* a dead worker's pipe gives EPIPE, not death */
    sigaction(SIGPIPE, &sa, &save->old_pipe);
    /* past a file size limit write() fails with EFBIG, reported, instead of
     * SIGXFSZ killing the runner with its outputs half written */
    sigaction(SIGXFSZ, &sa, &save->old_xfsz);
    save->set = 1;
    return 0;
}

void pool_signals_restore(pool_sigsave *save)
{
    if (save->set) {
        sigaction(SIGINT, &save->old_int, NULL);
        sigaction(SIGTERM, &save->old_term, NULL);
        sigaction(SIGPIPE, &save->old_pipe, NULL);
        sigaction(SIGXFSZ, &save->old_xfsz, NULL);
        save->set = 0;
    }
    close_fd(&sig_pipe[0]);
    close_fd(&sig_pipe[1]);
}

int pool_signal(void)
{
    return got_signal;
}

/* ---- the state -------------------------------------------------------------- */

typedef struct pool_worker {
    pid_t pid;      /* 0: empty slot */
    int job_fd;     /* parent's write end; -1 once closed (retired or dying) */
    int res_fd;     /* parent's read end; -1 after EOF */
    long q[POOL_DEPTH]; /* jobs sent, oldest first: q[0] is the one running */
    int nq;
    double started; /* monotonic time q[0] started (was sent, or its predecessor replied) */
    unsigned char *buf;
    size_t len, cap;
} pool_worker;

struct run_pool {
    pool_worker *w;
    int nw;
    size_t next;      /* the next job of c->todo never handed out */
    size_t *requeue;  /* jobs handed out but never started (their worker died) */
    size_t nrequeue;
    struct pollfd *pfd; /* poll()'s set: the signal pipe, then result pipes */
    int *pw;            /* the worker of each pfd, -1 for the signal pipe */
    int pending;        /* workers at EOF not reaped yet */
};

int pool_new(run_ctx *c, int n)
{
    run_pool *p = calloc(1, sizeof *p);
    if (!p || !(p->w = calloc((size_t)n + 1, sizeof *p->w)) ||
        !(p->requeue = calloc((size_t)n * POOL_DEPTH + 1, sizeof *p->requeue)) ||
        !(p->pfd = calloc((size_t)n + 1, sizeof *p->pfd)) ||
        !(p->pw = calloc((size_t)n + 1, sizeof *p->pw))) {
        pool_free(p);
        run_set_err(c, RUN_ENOMEM, "out of memory");
        return -1;
    }
    p->nw = n;
    for (int i = 0; i < n; i++)
        p->w[i].job_fd = p->w[i].res_fd = -1;
    c->pool = p;
    return 0;
}

void pool_free(run_pool *p)
{
    if (!p)
        return;
    for (int i = 0; p->w && i < p->nw; i++)
        free(p->w[i].buf);
    free(p->w);
    free(p->requeue);
    free(p->pfd);
    free(p->pw);
    free(p);
}

size_t pool_jobs_left(const run_ctx *c)
{
    return c->pool->nrequeue + (c->ntodo - c->pool->next);
}

/* ---- the worker ----------------------------------------------------------- */

#define WIRE_MAGIC 0x53414331u /* "SAC1" */

typedef struct pool_wire_head {
    uint32_t magic;
    uint32_t job;
    int32_t io_errno; /* the worker could not write a trajectory file */
    uint32_t nmodels; /* 0 for a task (its result follows the head) */
    uint64_t payload; /* bytes after the head */
    uint64_t tsize[SIM_NMODELS]; /* the trajectory files written, bytes */
    uint64_t tsum[SIM_NMODELS];  /* and their key_hash() */
} pool_wire_head;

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

/* Run one job's models; the trajectory files are written here, in
 * parallel, into the cache.  Returns the errno of a failed file write. */
static int worker_job(const run_ctx *c, size_t job, sim_result *res, trj_traj **traj,
                      pool_wire_head *h)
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
        if (c->traj && res[m].status == SIM_OK && !io)
            io = cache_write_trajectory(c->r->outdir, c->keys[job], m, traj[m], &h->tsize[m],
                                        &h->tsum[m]);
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
    unsigned char *tres = NULL; /* a task's result */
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
        pool_wire_head h;
        memset(&h, 0, sizeof h);
        h.magic = WIRE_MAGIC;
        h.job = idx;
        wlen = 0;
        if (c->tasks) { /* the head, then the task's result */
            wput(&h, sizeof h);
            if (!tres && !(tres = malloc(c->tasks->size + 1)))
                abort(); /* the allocation policy for workers */
            memset(tres, 0, c->tasks->size);
            c->tasks->run(c->tasks->data, job, fault_of(c, job) == 1, tres);
            wput(tres, c->tasks->size);
            ((pool_wire_head *)wbuf)->payload = wlen - sizeof h;
            if (run_write_all(res_fd, wbuf, wlen) != 0)
                _exit(72);
            continue;
        }
        sim_result res[SIM_NMODELS];
        memset(res, 0, sizeof res);
        int io = worker_job(c, job, res, traj, &h);
        h.io_errno = io;
        h.nmodels = (uint32_t)run_nmodels(c->s);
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
        ((pool_wire_head *)wbuf)->payload = wlen - sizeof h;
        if (run_write_all(res_fd, wbuf, wlen) != 0)
            _exit(72); /* the parent is gone */
    }
}

/* ---- the parent: workers ---------------------------------------------- */

static int live_workers(const run_pool *p)
{
    int n = 0;
    for (int i = 0; i < p->nw; i++)
        n += p->w[i].pid != 0;
    return n;
}

static int spawn(run_ctx *c, int slot)
{
    run_pool *p = c->pool;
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
        for (int i = 0; i < p->nw; i++) {
            close_fd(&p->w[i].job_fd);
            close_fd(&p->w[i].res_fd);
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
    pool_worker *w = &p->w[slot];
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

int pool_fill(run_ctx *c)
{
    run_pool *p = c->pool;
    for (int i = 0; i < p->nw && pool_jobs_left(c) > 0; i++)
        if (!p->w[i].pid && spawn(c, i) != 0 && !live_workers(p)) {
            run_set_err(c, RUN_EFORK, "cannot start a worker: %s", strerror(errno));
            return -1;
        }
    return 0;
}

/* Record a job whose worker did not report: every model gets the status. */
static void record_failure(run_ctx *c, long job, int status, const char *msg)
{
    run_job *j = &c->r->jobs[job];
    if (c->tasks) {
        unsigned char *out = c->r->task_res + (size_t)job * c->tasks->size;
        memset(out, 0, c->tasks->size);
        c->tasks->lost(c->tasks->data, (size_t)job, status, msg, out);
    }
    for (int m = 0; !c->tasks && m < SIM_NMODELS; m++) {
        if (!(c->s->models & SIM_MASK(m)))
            continue;
        const sim_config *cfg = &c->s->jobs[job].cfg;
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
     * job again (a hang or a crash may have been the machine's).  A worker
     * killed mid-write leaves a partial ".tmp." file in the cache: the run's
     * end sweeps it. */
    cache_record_job(c, (size_t)job, j->res, NULL, NULL, 1);
    j->done = 1;
    c->r->ndone++;
    c->r->nfailed++;
}

static void send_job(run_ctx *c, pool_worker *w)
{
    run_pool *p = c->pool;
    size_t job = p->nrequeue ? p->requeue[p->nrequeue - 1] : c->todo[p->next];
    uint32_t idx = (uint32_t)job;
    if (run_write_all(w->job_fd, &idx, sizeof idx) != 0) {
        /* EPIPE: the worker died; it is reaped and replaced later */
        close_fd(&w->job_fd);
        return;
    }
    if (p->nrequeue)
        p->nrequeue--;
    else
        p->next++;
    if (w->nq == 0)
        w->started = ut_now_mono();
    w->q[w->nq++] = (long)job;
    c->r->jobs[job].worker_pid = (int)w->pid;
}

void pool_feed(run_ctx *c)
{
    run_pool *p = c->pool;
    for (int i = 0; i < p->nw; i++) {
        pool_worker *w = &p->w[i];
        if (!w->pid || w->job_fd < 0)
            continue;
        /* a second job in flight only while there are plenty left, so
         * that none waits behind a slow one at the end */
        int depth = pool_jobs_left(c) > (size_t)p->nw ? POOL_DEPTH : 1;
        while (w->nq < depth && pool_jobs_left(c) > 0 && w->job_fd >= 0)
            send_job(c, w);
        if (w->nq == 0 && pool_jobs_left(c) == 0)
            close_fd(&w->job_fd); /* nothing left: let it exit */
    }
}

/* The worker is gone or going: its running job has been dealt with; the
 * jobs queued behind it never started and go to another worker. */
static void requeue_rest(run_pool *p, pool_worker *w)
{
    for (int k = 1; k < w->nq; k++)
        p->requeue[p->nrequeue++] = (size_t)w->q[k];
    w->nq = 0;
}

/* A complete reply in w->buf: store it.  Returns the bytes used, 0 if the
 * reply is not complete yet, -1 if it is malformed. */
static long take_reply(run_ctx *c, pool_worker *w)
{
    pool_wire_head h;
    if (w->len < sizeof h)
        return 0;
    memcpy(&h, w->buf, sizeof h);
    int nm = c->tasks ? 0 : run_nmodels(c->s);
    if (h.magic != WIRE_MAGIC || (long)h.job != w->q[0] || h.nmodels != (uint32_t)nm ||
        (c->tasks ? h.payload != c->tasks->size : h.payload < (uint64_t)nm * sizeof(sim_result)))
        return -1;
    if (w->len - sizeof h < h.payload)
        return 0;
    run_job *j = &c->r->jobs[h.job];
    const unsigned char *p = w->buf + sizeof h;
    int ok = 1;
    if (c->tasks) {
        unsigned char *dst = c->r->task_res + (size_t)h.job * c->tasks->size;
        memcpy(dst, p, c->tasks->size);
        ok = c->tasks->ok(c->tasks->data, h.job, dst);
    }
    for (int m = 0; !c->tasks && m < SIM_NMODELS; m++) {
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
            run_set_err(c, RUN_ENOMEM, "out of memory keeping trajectories");
        } else if (n) {
            memcpy(j->traj[m]->data, p, (size_t)n * TRJ_NCOL * sizeof(double));
            j->traj[m]->n = (size_t)n;
        }
        p += n * TRJ_NCOL * sizeof(double);
    }
    if (h.io_errno)
        run_set_err(c, RUN_EIO, "cannot write the trajectories of job %s under %s/.cache: %s",
                    run_job_id(c, h.job), c->r->outdir, strerror(h.io_errno));
    else if (!fault_of(c, h.job))
        cache_record_job(c, h.job, j->res, h.tsize, h.tsum, 0);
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

static void kill_worker(pool_worker *w)
{
    if (w->pid)
        kill(w->pid, SIGKILL);
    close_fd(&w->job_fd);
}

/* Read what the worker sent; store complete replies. */
static void drain(run_ctx *c, pool_worker *w)
{
    while (w->res_fd >= 0) {
        if (w->cap - w->len < 65536) {
            size_t cap = w->cap ? w->cap * 2 : 1 << 17;
            unsigned char *b = realloc(w->buf, cap);
            if (!b) {
                run_set_err(c, RUN_ENOMEM, "out of memory reading results");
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
            requeue_rest(c->pool, w);
            kill_worker(w);
            record_failure(c, job, RUN_STATUS_CRASHED, "malformed reply from the worker");
            close_fd(&w->res_fd);
        }
    }
}

void pool_wait(run_ctx *c)
{
    run_pool *p = c->pool;
    int np = 0;
    p->pfd[np] = (struct pollfd){sig_pipe[0], POLLIN, 0};
    p->pw[np++] = -1;
    double now = ut_now_mono(), wait = 0.1; /* progress redraws */
    for (int i = 0; i < p->nw; i++) {
        pool_worker *w = &p->w[i];
        if (w->pid && w->res_fd >= 0) {
            p->pfd[np] = (struct pollfd){w->res_fd, POLLIN, 0};
            p->pw[np++] = i;
        }
        if (w->pid && w->nq > 0)
            wait = fmin(wait, w->started + c->o->job_timeout - now);
    }
    if (p->pending)
        wait = fmin(wait, 0.002); /* a worker at EOF is about to be reapable */
    int ms = wait <= 0 ? 0 : (int)ceil(wait * 1000);
    int n = poll(p->pfd, (nfds_t)np, ms);
    if (n < 0 && errno != EINTR) {
        run_set_err(c, RUN_EFORK, "poll: %s", strerror(errno));
        return;
    }
    for (int k = 0; n > 0 && k < np; k++) {
        if (!p->pfd[k].revents)
            continue;
        if (p->pw[k] < 0) {
            char b[64];
            while (read(sig_pipe[0], b, sizeof b) > 0)
                ;
        } else {
            drain(c, &p->w[p->pw[k]]);
        }
    }
}

/* Reap the workers whose result pipe reached EOF; record the job a dead
 * worker was running.  Returns how many dead-looking workers are not
 * reaped yet (the kernel may report EOF before the exit status). */
static int reap(run_ctx *c)
{
    run_pool *p = c->pool;
    int pending = 0;
    for (int i = 0; i < p->nw; i++) {
        pool_worker *w = &p->w[i];
        if (!w->pid || w->res_fd >= 0)
            continue;
        int st;
        pid_t pid = waitpid(w->pid, &st, WNOHANG);
        if (pid == 0) {
            pending++;
            continue;
        }
        if (w->nq > 0) {
            long job = w->q[0];
            char msg[160];
            int status;
            if (pid < 0) {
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
            requeue_rest(p, w);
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

void pool_check(run_ctx *c, double now)
{
    run_pool *p = c->pool;
    for (int i = 0; i < p->nw; i++) {
        pool_worker *w = &p->w[i];
        if (!w->pid || w->nq == 0 || now - w->started <= c->o->job_timeout)
            continue;
        char msg[160];
        snprintf(msg, sizeof msg, "no result after %g s (--job-timeout); worker killed",
                 c->o->job_timeout);
        long job = w->q[0];
        requeue_rest(p, w); /* recorded now: its death is not the job's any more */
        kill_worker(w);
        record_failure(c, job, RUN_STATUS_TIMEOUT, msg);
        c->r->jobs[job].wall_seconds = now - w->started;
    }
    p->pending = reap(c);
}

void pool_stop(run_ctx *c, int force)
{
    run_pool *p = c->pool;
    for (int i = 0; p && i < p->nw; i++) {
        pool_worker *w = &p->w[i];
        if (!w->pid)
            continue;
        if (force)
            kill(w->pid, SIGKILL);
        close_fd(&w->job_fd);
    }
    for (int i = 0; p && i < p->nw; i++) {
        pool_worker *w = &p->w[i];
        if (!w->pid)
            continue;
        int st;
        while (waitpid(w->pid, &st, 0) < 0 && errno == EINTR)
            ;
        close_fd(&w->res_fd);
        w->pid = 0;
    }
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
