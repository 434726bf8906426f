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
#include "util/util.h"

#include <mpi.h>

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifndef SAC_VERSION
#define SAC_VERSION "unknown"
#endif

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

/* OUTDIR/.cache/<key>-<model>.csv through a temporary name that holds
 * ".tmp." (the runner sweeps leftovers) and the rank and pid (two nodes may
 * share a pid).  Returns 0 or an errno. */
static int rank_traj(const char *outdir, int rank, uint64_t key, int m, const trj_traj *t,
                     uint64_t *size, uint64_t *sum)
{
    char tmp[4400], fin[4400], hex[17];
    key_hex(key, hex);
    int a = snprintf(tmp, sizeof tmp, "%s/.cache/%s-%s.csv.tmp.r%d-%ld", outdir, hex,
                     sim_model_names[m], rank, (long)getpid());
    int b = snprintf(fin, sizeof fin, "%s/.cache/%s-%s.csv", outdir, hex, sim_model_names[m]);
    if (a < 0 || a >= (int)sizeof tmp || b < 0 || b >= (int)sizeof fin)
        return ENAMETOOLONG;
    return run_write_trajectory_file(tmp, fin, sim_model_names[m], t, size, sum);
}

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
            w->io_errno = rank_traj(rc->outdir, rc->rank, key, m, traj[m], &w->tsize[m], &w->tsum[m]);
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
    int nranks;
    rank_state *rk;
    size_t *todo; /* the jobs to hand out; requeued ones are pushed back on top */
    size_t ntodo, next;
    size_t *requeue;
    size_t nrequeue;
    int rec_fd;
    double last_sync;
    uint64_t *keys;
    const ut_fault *faults;
    size_t nfaults;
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

static void append_records(farm *f, const farm_wire *w, int n)
{
    run_record rec[FARM_BATCH_MAX];
    int nr = 0;
    for (int i = 0; i < n; i++) {
        if (w[i].io_errno || ut_fault_of(f->faults, f->nfaults, w[i].job))
            continue; /* the local pool computes it again (and reports the error) */
        run_record *r = &rec[nr++];
        memset(r, 0, sizeof *r); /* padding is zero: the checksum covers defined bytes */
        r->magic = RUN_REC_MAGIC;
        r->size = (uint32_t)sizeof *r;
        snprintf(r->engine, sizeof r->engine, "%s", key_engine_id());
        r->key = f->keys[w[i].job];
        r->models = f->s->models;
        for (int m = 0; m < SIM_NMODELS; m++)
            if (f->s->models & SIM_MASK(m)) {
                r->res[m] = w[i].res[m];
                r->tsize[m] = w[i].tsize[m];
                r->tsum[m] = w[i].tsum[m];
            }
        r->check = run_record_checksum(r);
    }
    if (nr == 0 || f->rec_fd < 0)
        return;
    if (run_write_all(f->rec_fd, rec, (size_t)nr * sizeof *rec) != 0) {
        fprintf(stderr, "saccade: mpi: cannot append to .results: %s (the local pool computes "
                        "the rest)\n", strerror(errno));
        close(f->rec_fd);
        f->rec_fd = -1;
        return;
    }
    f->nrecorded += (size_t)nr;
    double t = ut_now_mono();
    if (t - f->last_sync >= 1.0) {
        f->last_sync = t;
        fdatasync(f->rec_fd);
    }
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

/* The keys of the valid records already in .results (--resume), sorted. */
static size_t read_done_keys(int fd, uint64_t **out)
{
    size_t n = 0, cap = 0;
    uint64_t *k = NULL;
    run_record rec;
    for (;;) {
        size_t got = 0;
        while (got < sizeof rec) { /* a read may return less: loop */
            ssize_t nr = read(fd, (char *)&rec + got, sizeof rec - got);
            if (nr < 0 && errno == EINTR)
                continue;
            if (nr <= 0)
                break;
            got += (size_t)nr;
        }
        if (got < sizeof rec)
            break; /* the end (a torn tail was cut off before) */
        if (rec.magic != RUN_REC_MAGIC || rec.size != sizeof rec ||
            rec.check != run_record_checksum(&rec) ||
            strncmp(rec.engine, key_engine_id(), sizeof rec.engine) != 0)
            continue;
        int runner_failed = 0; /* a crash or a timeout: the runner runs it again */
        for (int m = 0; m < SIM_NMODELS; m++)
            runner_failed |= (rec.models & SIM_MASK(m)) &&
                             rec.res[m].status >= RUN_STATUS_CRASHED &&
                             rec.res[m].status <= RUN_STATUS_EXITED;
        if (runner_failed)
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

/* Rewrite study.json's top-level "workers", "reused" and "wall_seconds"
 * lines (the runner wrote what it saw: 0 workers, every job reused from the
 * farm's records, its own short wall time) and add "mpi_ranks". */
static void patch_json(const char *outdir, int workers, size_t reused, double wall)
{
    char path[4300], tmp[4400];
    snprintf(path, sizeof path, "%s/study.json", outdir);
    snprintf(tmp, sizeof tmp, "%s.tmp.mpi.%ld", path, (long)getpid());
    FILE *in = fopen(path, "r"), *o = in ? fopen(tmp, "w") : NULL;
    if (!in || !o) {
        if (in)
            fclose(in);
        return; /* study.json keeps the runner's words */
    }
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    while ((len = getline(&line, &cap, in)) > 0) {
        if (!strncmp(line, "  \"workers\": ", 13))
            fprintf(o, "  \"workers\": %d,\n  \"mpi_ranks\": %d,\n", workers, workers + 1);
        else if (!strncmp(line, "  \"reused\": ", 12))
            fprintf(o, "  \"reused\": %zu,\n", reused);
        else if (!strncmp(line, "  \"wall_seconds\": ", 18))
            fprintf(o, "  \"wall_seconds\": %.6f,\n", wall);
        else
            fwrite(line, 1, (size_t)len, o);
    }
    free(line);
    int bad = ferror(in) != 0 || fflush(o) != 0 || fsync(fileno(o)) != 0; /* durable first */
    fclose(in);
    if (fclose(o) != 0 || bad || rename(tmp, path) != 0)
        unlink(tmp);
}

int mpi_run_study(const study *s, const run_options *o, run_results **out, char *err,
                  size_t errlen)
{
    int rank = 0, nranks = 1, provided = 0, rc;
    farm fm = {0};
    farm *f = &fm;
    uint64_t *done = NULL;
    size_t ndone_keys = 0;
    int lock_fd = -1;
    char outdir[4200], path[4300];
    *out = NULL;
    if (err && errlen)
        err[0] = '\0';
    if (MPI_Init_thread(NULL, NULL, MPI_THREAD_SINGLE, &provided) != MPI_SUCCESS) {
        snprintf(err, errlen, "MPI_Init failed");
        return RUN_EFORK;
    }
    /* errors come back as codes: a dead peer is ours to report */
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &nranks);
    int ol = snprintf(outdir, sizeof outdir, "%s/%s", o->out_dir ? o->out_dir : "out", s->name);
    int bad = o->shard.count != 0 || ol < 0 || ol >= (int)sizeof outdir || o->jobs < 1 ||
              !(o->job_timeout > 0);
    if (bad) {
        /* every rank sees the same options: all leave, nobody waits */
        MPI_Finalize();
        if (rank != 0)
            exit(0);
        snprintf(err, errlen, "%s", o->shard.count ? "--mpi and --shard together (a shard is "
                                                     "one rank's slice: run it without --mpi)"
                                                   : "bad run options");
        return RUN_EARG;
    }
    /* the ranks write into .cache: it must be there before the first job */
    snprintf(path, sizeof path, "%s/.cache", outdir);
    if (rank == 0 && ut_mkdir_p(path) != 0) {
        fprintf(stderr, "saccade: run: cannot create directory '%s': %s\n", path, strerror(errno));
        MPI_Abort(MPI_COMM_WORLD, 2);
    }
    /* rank 0 holds the directory's lock for the farm and the runner after
     * it (ro.locked): another runner there would sweep and truncate ours */
    if (rank == 0) {
        int code;
        char lerr[4600];
        if ((lock_fd = run_lock(outdir, &code, lerr, sizeof lerr)) < 0) {
            fprintf(stderr, "saccade: run: %s\n", lerr);
            fflush(stderr);
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
    }
    MPI_Barrier(MPI_COMM_WORLD);
    /* test-only; a malformed value is the runner's to report (it refuses
     * it at the end, on rank 0): here it is no fault */
    ut_fault *faults = NULL;
    size_t nfaults = 0;
    if (ut_faults_parse(getenv("SACCADE_TEST_FAULT"), &faults, &nfaults) != 0)
        nfaults = 0;
    if (rank != 0) {
        rank_ctx rk = {s, outdir, rank, faults, nfaults};
        rank_main(&rk);
    }
    f->faults = faults;
    f->nfaults = nfaults;

    f->s = s;
    f->o = o;
    f->nranks = nranks;
    f->t0 = ut_now_mono();
    f->rec_fd = -1;
    if (!(f->rk = calloc((size_t)nranks, sizeof *f->rk)) ||
        !(f->todo = calloc(s->njobs, sizeof *f->todo)) ||
        !(f->requeue = calloc(s->njobs, sizeof *f->requeue)) ||
        !(f->keys = calloc(s->njobs, sizeof *f->keys))) {
        snprintf(err, errlen, "out of memory");
        rc = RUN_ENOMEM;
        goto abort_all;
    }
    for (int r = 1; r < nranks; r++)
        if (!(f->rk[r].q = calloc(QCAP, sizeof *f->rk[r].q)) ||
            !(f->rk[r].last_of = calloc(QCAP, sizeof *f->rk[r].last_of))) {
            snprintf(err, errlen, "out of memory");
            rc = RUN_ENOMEM;
            goto abort_all;
        }
    /* .results: kept and read with --resume, else a new cache */
    snprintf(path, sizeof path, "%s/.results", outdir);
    f->rec_fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC | (o->resume ? 0 : O_TRUNC), 0666);
    if (f->rec_fd < 0) {
        snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno));
        rc = RUN_EIO;
        goto abort_all;
    }
    if (o->resume) {
        /* a runner killed mid-write leaves a torn last record: cut .results
         * to whole records, or every record appended after it would be
         * misaligned (and rejected) */
        struct stat st;
        if (fstat(f->rec_fd, &st) != 0 ||
            (st.st_size % (off_t)sizeof(run_record) &&
             ftruncate(f->rec_fd, st.st_size - st.st_size % (off_t)sizeof(run_record)) != 0)) {
            snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno));
            rc = RUN_EIO;
            goto abort_all;
        }
        ndone_keys = read_done_keys(f->rec_fd, &done);
    }
    if (lseek(f->rec_fd, 0, SEEK_END) < 0 || fcntl(f->rec_fd, F_SETFL, O_APPEND) != 0) {
        snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno));
        rc = RUN_EIO;
        goto abort_all;
    }
    f->last_sync = ut_now_mono();
    for (size_t i = 0; i < s->njobs; i++) {
        f->keys[i] = key_job(&s->jobs[i].cfg);
        if (!done || !bsearch(&f->keys[i], done, ndone_keys, sizeof *done, ut_cmp_u64))
            f->todo[f->ntodo++] = i;
    }
    f->nwant = f->ntodo;
    if (nranks < 2)
        fprintf(stderr, "saccade: mpi: one rank only: every job runs in the local pool (-j %d)\n",
                o->jobs);

    /* the farm: keep FARM_DEPTH batches at every healthy rank while jobs
     * are left, take answers as they come, watch the deadlines */
    const double deadline = o->job_timeout + FARM_FLUSH_SECONDS;
    farm_wire *wbuf = malloc(FARM_BATCH_MAX * sizeof *wbuf);
    if (!wbuf) {
        snprintf(err, errlen, "out of memory");
        rc = RUN_ENOMEM;
        goto abort_all;
    }
    for (;;) {
        for (int r = 1; r < nranks; r++)
            while (!f->rk[r].lost && f->rk[r].nbatches < FARM_DEPTH && jobs_left(f) > 0)
                send_batch(f, r);
        int outstanding = 0;
        for (int r = 1; r < nranks; r++)
            outstanding += f->rk[r].nq;
        if (!outstanding)
            break; /* done, or no healthy rank left (the local pool takes the rest) */
        int flag = 0;
        MPI_Status st;
        if (MPI_Iprobe(MPI_ANY_SOURCE, TAG_RESULTS, MPI_COMM_WORLD, &flag, &st) != MPI_SUCCESS) {
            fprintf(stderr, "saccade: mpi: MPI_Iprobe failed; the local pool computes the rest\n");
            for (int r = 1; r < nranks; r++)
                if (!f->rk[r].lost)
                    lose_rank(f, r, "MPI_Iprobe failed");
            break;
        }
        if (flag) {
            int r = st.MPI_SOURCE, nb = 0;
            MPI_Get_count(&st, MPI_BYTE, &nb);
            if (nb < 0 || nb > (int)(FARM_BATCH_MAX * sizeof *wbuf) || nb % (int)sizeof *wbuf ||
                MPI_Recv(wbuf, nb, MPI_BYTE, r, TAG_RESULTS, MPI_COMM_WORLD, MPI_STATUS_IGNORE) !=
                    MPI_SUCCESS) {
                if (!f->rk[r].lost)
                    lose_rank(f, r, "a malformed or failed message");
                continue;
            }
            if (f->rk[r].lost)
                continue; /* too late: its jobs went elsewhere */
            f->rk[r].heard = ut_now_mono();
            take_results(f, r, wbuf, nb / (int)sizeof *wbuf);
            farm_progress(f);
            continue;
        }
        double t = ut_now_mono();
        for (int r = 1; r < nranks; r++)
            if (!f->rk[r].lost && f->rk[r].nq > 0 && t - f->rk[r].heard > deadline) {
                char why[96];
                snprintf(why, sizeof why, "no answer for %g s, --job-timeout", o->job_timeout);
                lose_rank(f, r, why);
            }
        nap(20);
    }
    free(wbuf);
    int nlost = nranks - 1 - healthy(f);
    /* the healthy ranks stop; a lost one may never read it (a small
     * message: the send does not wait for it) */
    for (int r = 1; r < nranks; r++)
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
    if (!o->quiet)
        fprintf(stderr, "saccade: mpi: %zu jobs answered by %d rank%s in %.2f s%s\n", f->nanswered,
                nranks - 1, nranks - 1 == 1 ? "" : "s", farm_wall,
                nlost ? "; ranks were lost (see above)" : "");

    /* The outputs: the runner takes the records (verifying each) and
     * writes everything as a local run does; what has no record it
     * computes in its pool. */
    run_options ro = *o;
    ro.resume = 1;
    ro.locked = 1;
    rc = run_study(s, &ro, out, err, errlen);
    run_results *res = *out;
    if (res && rc >= 0) {
        size_t expect = s->njobs - f->ntodo; /* jobs done before (--resume) */
        size_t from_farm = res->nreused > expect ? res->nreused - expect : 0;
        if (from_farm < f->nrecorded)
            fprintf(stderr,
                    "saccade: mpi: the runner did not accept %zu of the %zu results of the ranks "
                    "(record format of src/mpi/farm.c out of step with src/runner.c?); they were "
                    "computed again locally\n",
                    f->nrecorded - from_farm, f->nrecorded);
        res->workers = nranks - 1;
        res->nreused = res->nreused > from_farm ? res->nreused - from_farm : 0;
        res->wall_seconds = ut_now_mono() - f->t0;
        patch_json(res->outdir, res->workers, res->nreused, res->wall_seconds);
    }
    goto out;

abort_all:
    /* nothing was handed out: end the ranks with us (MPI_Abort does not
     * return, so the message goes out first) */
    fprintf(stderr, "saccade: run: %s\n", err);
    MPI_Abort(MPI_COMM_WORLD, 2);
out:
    if (f->rec_fd >= 0)
        close(f->rec_fd);
    if (lock_fd >= 0)
        close(lock_fd);
    for (int r = 1; f->rk && r < nranks; r++) {
        free(f->rk[r].q);
        free(f->rk[r].last_of);
    }
    free(f->rk);
    free(f->todo);
    free(f->requeue);
    free(f->keys);
    free(done);
    free(faults);
    return rc;
}
