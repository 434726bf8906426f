/* farm.c - the MPI task farm (see farm.h for the contract).
 *
 * The wire.  Rank 0 -> rank r: TAG_JOBS, an array of uint32_t job indices
 * (a batch); TAG_STOP, one int: no more jobs (non-zero: ranks were lost,
 * wait for rank 0's MPI_Abort instead of MPI_Finalize).  Rank r -> 0: TAG_RESULTS, an
 * array of farm_wire, the jobs of one batch that finished since the last
 * message, in the order they were handed out.  Every rank is the same
 * executable on the same kind of machine (mpirun of one binary), so raw
 * structs are safe, as they are between the runner's forked workers. */
#include "run/mpi/farm.h"

#include "job/jobkey.h"
#include "job/sim.h"
#include "run/cache.h"
#include "run/gen.h"
#include "run/pool.h"
#include "util/util.h"

#include <mpi.h>

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

enum { TAG_JOBS = 1, TAG_STOP = 2, TAG_RESULTS = 3 };
#define FARM_DEPTH 2 /* batches in flight per rank */

/* One job's answer. */
typedef struct farm_wire {
    uint32_t job;
    int32_t io_errno; /* a trajectory file could not be written */
    sim_result res[SIM_NMODELS];
    uint64_t tsize[SIM_NMODELS];
    uint64_t tsum[SIM_NMODELS];
} farm_wire;

/* Sleep a little between polls: Open MPI's blocking calls spin, and with
 * more ranks than cores (mpirun --oversubscribe) a spinning rank 0 would
 * take a core from the ranks that compute. */
static void nap(long us)
{
    struct timespec ts = {0, us * 1000};
    nanosleep(&ts, NULL);
}

/* ---- ranks 1..N-1 --------------------------------------------------------- */

/* What a rank needs to run jobs. */
typedef struct rank_ctx {
    const study *s;
    const char *outdir;
    int rank;
    const ut_fault *faults; /* SACCADE_TEST_FAULT (test-only, see runner.h) */
    size_t nfaults;
} rank_ctx;

static void rank_job(const rank_ctx *rc, size_t job, trj_traj **traj, farm_wire *w)
{
    const study *s = rc->s;
    sim_config cfg = s->jobs[job].cfg;
    memset(w, 0, sizeof *w);
    w->job = (uint32_t)job;
    int fault = ut_fault_of(rc->faults, rc->nfaults, job);
    if (fault == 1)
        cfg.fault = 1;
    run_test_fault_enact(fault);
    uint64_t key = s->trajectories ? key_job(&cfg) : 0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(s->models & SIM_MASK(m)))
            continue;
        sim_run(&cfg, m, &w->res[m], s->trajectories ? traj[m] : NULL);
        if (s->trajectories && w->res[m].status == SIM_OK && !w->io_errno)
            /* a temporary name made O_EXCL: nodes may share a pid */
            w->io_errno = cache_write_trajectory(rc->outdir, key, m, traj[m],
                                                 &w->tsize[m], &w->tsum[m]);
    }
}

/* Wait for a message from rank 0 without spinning. */
static int wait_msg(MPI_Status *st)
{
    for (;;) {
        int flag = 0;
        if (MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, st) != MPI_SUCCESS)
            return -1;
        if (flag)
            return 0;
        nap(50);
    }
}

static void rank_main(const rank_ctx *rc) __attribute__((noreturn));
static void rank_main(const rank_ctx *rc)
{
    const study *s = rc->s;
    /* workers abort on OOM (allocation policy) */
    uint32_t *batch = malloc(FARM_BATCH_MAX * sizeof *batch);
    farm_wire *out = malloc(FARM_BATCH_MAX * sizeof *out);
    trj_traj *traj[SIM_NMODELS] = {NULL, NULL};
    if (!batch || !out)
        abort();
    for (int m = 0; s->trajectories && m < SIM_NMODELS; m++)
        if (!(traj[m] = trj_new(4096)))
            abort();
    for (;;) {
        MPI_Status st;
        int n = 0;
        if (wait_msg(&st) != 0)
            _exit(70);
        if (st.MPI_TAG == TAG_STOP) {
            int lost = 0;
            MPI_Recv(&lost, 1, MPI_INT, 0, TAG_STOP, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            /* MPI_Finalize would wait for the lost rank: wait instead for
             * rank 0's MPI_Abort at its exit (end_job), which ends us all */
            while (lost)
                pause();
            break;
        }
        if (MPI_Get_count(&st, MPI_UINT32_T, &n) != MPI_SUCCESS || n < 0 || n > FARM_BATCH_MAX ||
            MPI_Recv(batch, n, MPI_UINT32_T, 0, TAG_JOBS, MPI_COMM_WORLD, MPI_STATUS_IGNORE) !=
                MPI_SUCCESS)
            _exit(70);
        int nout = 0;
        double last = ut_now_mono();
        for (int k = 0; k < n; k++) {
            if (batch[k] >= s->njobs)
                _exit(70);
            rank_job(rc, batch[k], traj, &out[nout++]);
            /* answer at the batch's end, and often enough that rank 0's
             * deadline measures one job, not a batch */
            double t = ut_now_mono();
            if (k == n - 1 || t - last >= FARM_FLUSH_SECONDS) {
                if (MPI_Send(out, nout * (int)sizeof *out, MPI_BYTE, 0, TAG_RESULTS,
                             MPI_COMM_WORLD) != MPI_SUCCESS)
                    _exit(70);
                nout = 0;
                last = t;
            }
        }
    }
    MPI_Finalize();
    exit(0);
}

/* ---- rank 0 ------------------------------------------------------------- */

typedef struct rank_state {
    int lost;
    uint32_t *q;   /* jobs handed out and not answered, oldest first */
    int *last_of;  /* q[i] ends a batch */
    int nq, head;  /* ring of FARM_DEPTH * FARM_BATCH_MAX */
    int nbatches;  /* batches in flight */
    double heard;  /* last message (or first batch sent when idle) */
} rank_state;

#define QCAP (FARM_DEPTH * FARM_BATCH_MAX)

typedef struct farm {
    const study *s;
    const run_options *o;
    int rank, nranks;
    char outdir[4200];
    int lock_fd;  /* OUT/<name>/.lock, rank 0's for the farm and the runner after it */
    ut_fault *faults; /* SACCADE_TEST_FAULT (test-only) */
    size_t nfaults;
    rank_state *rk;
    size_t *todo; /* the jobs to hand out; requeued ones are pushed back on top */
    size_t ntodo, next;
    size_t *requeue;
    size_t nrequeue;
    int rec_fd;
    double last_sync;
    uint64_t *keys;
    uint64_t *done; /* --resume: the keys already in .results, sorted */
    size_t ndone;
    farm_wire *wbuf; /* one TAG_RESULTS message */
    size_t nanswered, nrecorded, nlost_jobs, nwant;
    int plain_q;
    double t0;
} farm;

static size_t jobs_left(const farm *f)
{
    return f->nrequeue + (f->ntodo - f->next);
}

static int healthy(const farm *f)
{
    int n = 0;
    for (int r = 1; r < f->nranks; r++)
        n += !f->rk[r].lost;
    return n;
}

static void lose_rank(farm *f, int r, const char *why)
{
    rank_state *k = &f->rk[r];
    k->lost = 1;
    if (k->nq == 0) {
        fprintf(stderr, "saccade: mpi: rank %d lost (%s), no job outstanding\n", r, why);
        return;
    }
    /* the first one was running: the local pool runs it again at the end;
     * the ones queued behind it never started */
    uint32_t running = k->q[k->head];
    for (int i = 1; i < k->nq; i++)
        f->requeue[f->nrequeue++] = k->q[(k->head + i) % QCAP];
    fprintf(stderr,
            "saccade: mpi: rank %d lost (%s) while running job %s; it is run again in the local "
            "pool, %d queued job%s handed to other ranks\n",
            r, why, f->s->jobs[running].id, k->nq - 1, k->nq - 1 == 1 ? "" : "s");
    f->nlost_jobs++;
    k->nq = 0;
    k->nbatches = 0;
}

static void send_batch(farm *f, int r)
{
    rank_state *k = &f->rk[r];
    int nh = healthy(f);
    size_t left = jobs_left(f);
    /* big batches while there are plenty, smaller near the end so that the
     * last jobs spread over every rank */
    size_t want = left / ((size_t)(nh > 0 ? nh : 1) * 4);
    if (want > FARM_BATCH_MAX)
        want = FARM_BATCH_MAX;
    if (want < 1)
        want = 1;
    if (want > (size_t)(QCAP - k->nq))
        want = (size_t)(QCAP - k->nq);
    uint32_t b[FARM_BATCH_MAX];
    int n = 0;
    while ((size_t)n < want && jobs_left(f) > 0)
        b[n++] = (uint32_t)(f->nrequeue ? f->requeue[--f->nrequeue] : f->todo[f->next++]);
    if (n == 0)
        return;
    if (k->nq == 0)
        k->heard = ut_now_mono(); /* the deadline runs from now */
    for (int i = 0; i < n; i++) {
        int at = (k->head + k->nq++) % QCAP;
        k->q[at] = b[i];
        k->last_of[at] = i == n - 1;
    }
    k->nbatches++;
    if (MPI_Send(b, n, MPI_UINT32_T, r, TAG_JOBS, MPI_COMM_WORLD) != MPI_SUCCESS)
        lose_rank(f, r, "a send to it failed");
}

/* Record the answers of a message in .results for the runner to verify
 * and take (cache.h).  A job whose trajectory could not be written, or a
 * test fault's, is left out: the local pool computes it again (and
 * reports the error or gives the fault's row). */
static void append_records(farm *f, const farm_wire *w, int n)
{
    cache_record rec[FARM_BATCH_MAX];
    int nr = 0;
    for (int i = 0; i < n; i++)
        if (!w[i].io_errno && !ut_fault_of(f->faults, f->nfaults, w[i].job))
            cache_record_fill(&rec[nr++], f->keys[w[i].job], f->s->models, w[i].res, w[i].tsize,
                              w[i].tsum);
    if (nr == 0 || f->rec_fd < 0)
        return;
    if (cache_append(f->rec_fd, rec, (size_t)nr, &f->last_sync) != 0) {
        fprintf(stderr, "saccade: mpi: cannot append to .results: %s (the local pool computes "
                        "the rest)\n", strerror(errno));
        close(f->rec_fd);
        f->rec_fd = -1;
        return;
    }
    f->nrecorded += (size_t)nr;
}

/* A TAG_RESULTS message from rank r: check it against what r was given. */
static void take_results(farm *f, int r, const farm_wire *w, int n)
{
    rank_state *k = &f->rk[r];
    for (int i = 0; i < n; i++) {
        if (k->nq == 0 || w[i].job != k->q[k->head]) {
            lose_rank(f, r, "it answered for a job it was not running");
            return;
        }
        if (k->last_of[k->head])
            k->nbatches--;
        k->head = (k->head + 1) % QCAP;
        k->nq--;
    }
    append_records(f, w, n);
    f->nanswered += (size_t)n;
}

static void farm_progress(farm *f)
{
    if (f->o->quiet || !f->nwant)
        return;
    int q = (int)(f->nanswered * 4 / f->nwant);
    if (q > f->plain_q) {
        f->plain_q = q;
        fprintf(stderr, "%s: mpi: %zu/%zu jobs (%d%%), %.1f s\n", f->s->name, f->nanswered,
                f->nwant, (int)(f->nanswered * 100 / f->nwant), ut_now_mono() - f->t0);
    }
}

/* The keys of the valid records already in .results (--resume), sorted;
 * a runner failure (crash, timeout, exit) is not done: the runner runs it
 * again. */
static size_t read_done_keys(int fd, uint64_t **out)
{
    size_t n = 0, cap = 0;
    uint64_t *k = NULL;
    cache_record rec;
    /* the end, or a torn tail (cut off before) */
    while (cache_record_read(fd, &rec) > 0) {
        if (!cache_record_valid(&rec) || cache_record_runner_failed(&rec))
            continue;
        if (n == cap) {
            size_t c2 = cap ? 2 * cap : 256;
            uint64_t *p = realloc(k, c2 * sizeof *p);
            if (!p)
                break; /* then those jobs are simply computed again */
            k = p;
            cap = c2;
        }
        k[n++] = rec.key;
    }
    if (n)
        qsort(k, n, sizeof *k, ut_cmp_u64);
    *out = k;
    return n;
}

/* Rank 0's exit after a lost rank: MPI_Finalize would wait for it for
 * ever, so the job is ended with MPI_Abort, carrying the exit status (mpirun
 * exits with it).  Runs once the caller has written and printed everything. */
static void end_job(int status, void *arg)
{
    (void)arg;
    fflush(NULL);
    MPI_Abort(MPI_COMM_WORLD, status);
}

/* ---- the phases --------------------------------------------------------------- */

/* MPI up and the options checked, on every rank.  Returns 0, or the code
 * for mpi_run_study() to return (every rank sees the same options: all
 * leave, nobody waits; ranks > 0 exit here). */
static int farm_init(farm *f, char *err, size_t errlen)
{
    const run_options *o = f->o;
    int provided = 0;
    if (MPI_Init_thread(NULL, NULL, MPI_THREAD_SINGLE, &provided) != MPI_SUCCESS) {
        snprintf(err, errlen, "MPI_Init failed");
        return RUN_EFORK;
    }
    /* errors come back as codes: a dead peer is ours to report */
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &f->rank);
    MPI_Comm_size(MPI_COMM_WORLD, &f->nranks);
    int ol = snprintf(f->outdir, sizeof f->outdir, "%s/%s", o->out_dir ? o->out_dir : "out",
                      f->s->name);
    if (o->shard.count == 0 && ol >= 0 && ol < (int)sizeof f->outdir && o->jobs >= 1 &&
        o->job_timeout > 0)
        return 0;
    MPI_Finalize();
    if (f->rank != 0)
        exit(0);
    snprintf(err, errlen, "%s", o->shard.count ? "--mpi and --shard together (a shard is "
                                                 "one rank's slice: run it without --mpi)"
                                               : "bad run options");
    return RUN_EARG;
}

/* The directory ready before the first job (the ranks write into .cache),
 * rank 0 holding its lock; then ranks > 0 serve jobs until told to stop
 * and never return.  A failure here ends the whole job (MPI_Abort). */
static void farm_start(farm *f)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/.cache", f->outdir);
    if (f->rank == 0 && ut_mkdir_p(path) != 0) {
        fprintf(stderr, "saccade: run: cannot create directory '%s': %s\n", path, strerror(errno));
        MPI_Abort(MPI_COMM_WORLD, 2);
    }
    /* a symlinked .cache or a foreign link at an output name is refused
     * before any rank writes (gen.h), as the runner would */
    if (f->rank == 0) {
        char gerr[4600];
        int fd = gen_open_out(f->outdir, gerr, sizeof gerr);
        if (fd < 0 || gen_check(fd, f->outdir, gerr, sizeof gerr) != 0) {
            fprintf(stderr, "saccade: run: %s\n", gerr);
            fflush(stderr);
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
        close(fd);
    }
    /* rank 0 holds the lock for the farm and the runner after it
     * (ro.locked): another runner there would sweep and truncate ours */
    if (f->rank == 0) {
        int code;
        char lerr[4600];
        if ((f->lock_fd = run_lock(f->outdir, &code, lerr, sizeof lerr)) < 0) {
            fprintf(stderr, "saccade: run: %s\n", lerr);
            fflush(stderr);
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
    }
    MPI_Barrier(MPI_COMM_WORLD);
    /* test-only; a malformed value is the runner's to report (it refuses
     * it at the end, on rank 0): here it is no fault */
    if (ut_faults_parse(getenv("SACCADE_TEST_FAULT"), &f->faults, &f->nfaults) != 0)
        f->nfaults = 0;
    if (f->rank != 0) {
        rank_ctx rk = {f->s, f->outdir, f->rank, f->faults, f->nfaults};
        rank_main(&rk);
    }
}

/* Open .results for appending: kept and read with --resume (its torn tail
 * cut off), else a new cache. */
static int open_results(farm *f, char *err, size_t errlen)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/.results", f->outdir);
    f->rec_fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC | (f->o->resume ? 0 : O_TRUNC), 0666);
    if (f->rec_fd < 0)
        goto fail;
    if (f->o->resume) {
        /* a runner killed mid-write leaves a torn last record: cut .results
         * to whole records, or every record appended after it would be
         * misaligned (and rejected) */
        struct stat st;
        if (fstat(f->rec_fd, &st) != 0 ||
            (st.st_size % (off_t)sizeof(cache_record) &&
             ftruncate(f->rec_fd, st.st_size - st.st_size % (off_t)sizeof(cache_record)) != 0))
            goto fail;
        f->ndone = read_done_keys(f->rec_fd, &f->done);
    }
    if (lseek(f->rec_fd, 0, SEEK_END) < 0 || fcntl(f->rec_fd, F_SETFL, O_APPEND) != 0)
        goto fail;
    f->last_sync = ut_now_mono();
    return 0;
fail:
    snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno));
    return -1;
}

/* Rank 0's state: the ranks' queues, .results, the jobs to hand out (all
 * but those --resume finds done).  Returns 0, or RUN_ENOMEM / RUN_EIO with
 * err set. */
static int farm_setup(farm *f, char *err, size_t errlen)
{
    const study *s = f->s;
    f->t0 = ut_now_mono();
    if (!(f->rk = calloc((size_t)f->nranks, sizeof *f->rk)) ||
        !(f->todo = calloc(s->njobs, sizeof *f->todo)) ||
        !(f->requeue = calloc(s->njobs, sizeof *f->requeue)) ||
        !(f->keys = calloc(s->njobs, sizeof *f->keys)) ||
        !(f->wbuf = malloc(FARM_BATCH_MAX * sizeof *f->wbuf)))
        goto oom;
    for (int r = 1; r < f->nranks; r++)
        if (!(f->rk[r].q = calloc(QCAP, sizeof *f->rk[r].q)) ||
            !(f->rk[r].last_of = calloc(QCAP, sizeof *f->rk[r].last_of)))
            goto oom;
    if (open_results(f, err, errlen) != 0)
        return RUN_EIO;
    for (size_t i = 0; i < s->njobs; i++) {
        f->keys[i] = key_job(&s->jobs[i].cfg);
        if (!f->done || !bsearch(&f->keys[i], f->done, f->ndone, sizeof *f->done, ut_cmp_u64))
            f->todo[f->ntodo++] = i;
    }
    f->nwant = f->ntodo;
    if (f->nranks < 2)
        fprintf(stderr, "saccade: mpi: one rank only: every job runs in the local pool (-j %d)\n",
                f->o->jobs);
    return 0;
oom:
    snprintf(err, errlen, "out of memory");
    return RUN_ENOMEM;
}

/* Take one TAG_RESULTS message if one is there.  Returns 1 when one was
 * taken (or dropped), 0 when none waits, -1 when MPI_Iprobe failed. */
static int farm_receive(farm *f)
{
    int flag = 0;
    MPI_Status st;
    if (MPI_Iprobe(MPI_ANY_SOURCE, TAG_RESULTS, MPI_COMM_WORLD, &flag, &st) != MPI_SUCCESS)
        return -1;
    if (!flag)
        return 0;
    int r = st.MPI_SOURCE, nb = 0;
    MPI_Get_count(&st, MPI_BYTE, &nb);
    if (nb < 0 || nb > (int)(FARM_BATCH_MAX * sizeof *f->wbuf) || nb % (int)sizeof *f->wbuf ||
        MPI_Recv(f->wbuf, nb, MPI_BYTE, r, TAG_RESULTS, MPI_COMM_WORLD, MPI_STATUS_IGNORE) !=
            MPI_SUCCESS) {
        if (!f->rk[r].lost)
            lose_rank(f, r, "a malformed or failed message");
        return 1;
    }
    if (f->rk[r].lost)
        return 1; /* too late: its jobs went elsewhere */
    f->rk[r].heard = ut_now_mono();
    take_results(f, r, f->wbuf, nb / (int)sizeof *f->wbuf);
    farm_progress(f);
    return 1;
}

/* The farm: FARM_DEPTH batches at every healthy rank while jobs are left,
 * the answers taken as they come, the deadlines watched.  Ends when no job
 * is outstanding: all done, or no healthy rank left (the local pool takes
 * the rest). */
static void farm_dispatch(farm *f)
{
    const double deadline = f->o->job_timeout + FARM_FLUSH_SECONDS;
    for (;;) {
        for (int r = 1; r < f->nranks; r++)
            while (!f->rk[r].lost && f->rk[r].nbatches < FARM_DEPTH && jobs_left(f) > 0)
                send_batch(f, r);
        int outstanding = 0;
        for (int r = 1; r < f->nranks; r++)
            outstanding += f->rk[r].nq;
        if (!outstanding)
            break;
        int got = farm_receive(f);
        if (got < 0) {
            fprintf(stderr, "saccade: mpi: MPI_Iprobe failed; the local pool computes the rest\n");
            for (int r = 1; r < f->nranks; r++)
                if (!f->rk[r].lost)
                    lose_rank(f, r, "MPI_Iprobe failed");
            break;
        }
        if (got)
            continue;
        double t = ut_now_mono();
        for (int r = 1; r < f->nranks; r++)
            if (!f->rk[r].lost && f->rk[r].nq > 0 && t - f->rk[r].heard > deadline) {
                char why[96];
                snprintf(why, sizeof why, "no answer for %g s, --job-timeout", f->o->job_timeout);
                lose_rank(f, r, why);
            }
        nap(20);
    }
}

/* The ranks stopped, MPI ended (or left to end at exit), then the outputs:
 * the runner takes the records (verifying each) and writes everything as
 * a local run does, computing in its pool what has no record; the run
 * options tell it what the farm did, for study.json. */
static int farm_finish(farm *f, run_results **out, char *err, size_t errlen)
{
    const study *s = f->s;
    int nlost = f->nranks - 1 - healthy(f);
    /* the healthy ranks stop; a lost one may never read it (a small
     * message: the send does not wait for it) */
    for (int r = 1; r < f->nranks; r++)
        if (!f->rk[r].lost)
            MPI_Send(&nlost, 1, MPI_INT, r, TAG_STOP, MPI_COMM_WORLD);
    if (f->rec_fd >= 0) {
        fdatasync(f->rec_fd);
        close(f->rec_fd);
        f->rec_fd = -1;
    }
    double farm_wall = ut_now_mono() - f->t0;
    /* MPI_Finalize waits for every rank: not with a lost one (then the job
     * ends with MPI_Abort when this process exits).  Finalized before the
     * runner forks any local worker. */
    if (nlost == 0)
        MPI_Finalize();
    else
        on_exit(end_job, NULL);
    if (!f->o->quiet)
        fprintf(stderr, "saccade: mpi: %zu jobs answered by %d rank%s in %.2f s%s\n", f->nanswered,
                f->nranks - 1, f->nranks - 1 == 1 ? "" : "s", farm_wall,
                nlost ? "; ranks were lost (see above)" : "");
    run_options ro = *f->o;
    ro.resume = 1;
    ro.locked = 1;
    ro.mpi_ranks = f->nranks;
    ro.mpi_prior = s->njobs - f->ntodo; /* the jobs --resume found done */
    ro.mpi_t0 = f->t0;
    int rc = run_study(s, &ro, out, err, errlen);
    if (*out && rc >= 0 && (*out)->nfarmed < f->nrecorded)
        fprintf(stderr,
                "saccade: mpi: the runner did not accept %zu of the %zu results of the ranks "
                "(record format of src/run/mpi/farm.c out of step with src/run/cache.c?); they "
                "were computed again locally\n",
                f->nrecorded - (*out)->nfarmed, f->nrecorded);
    return rc;
}

static void farm_free(farm *f)
{
    if (f->rec_fd >= 0)
        close(f->rec_fd);
    if (f->lock_fd >= 0)
        close(f->lock_fd);
    for (int r = 1; f->rk && r < f->nranks; r++) {
        free(f->rk[r].q);
        free(f->rk[r].last_of);
    }
    free(f->rk);
    free(f->todo);
    free(f->requeue);
    free(f->keys);
    free(f->done);
    free(f->wbuf);
    free(f->faults);
}

int mpi_run_study(const study *s, const run_options *o, run_results **out, char *err,
                  size_t errlen)
{
    farm fm = {0};
    farm *f = &fm;
    *out = NULL;
    if (err && errlen)
        err[0] = '\0';
    f->s = s;
    f->o = o;
    f->rec_fd = f->lock_fd = -1;
    int rc = farm_init(f, err, errlen);
    if (rc != 0)
        return rc;
    farm_start(f); /* ranks > 0 do not return */
    if ((rc = farm_setup(f, err, errlen)) != 0) {
        /* nothing was handed out: end the ranks with us (MPI_Abort does
         * not return, so the message goes out first) */
        fprintf(stderr, "saccade: run: %s\n", err);
        MPI_Abort(MPI_COMM_WORLD, 2);
    }
    farm_dispatch(f);
    rc = farm_finish(f, out, err, errlen);
    farm_free(f);
    return rc;
}
