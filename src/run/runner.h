/* runner.h - run every job of a study in a pool of forked workers.
 *
 * run_study() is a setup, a dispatch loop and a finish (runner.c), over
 * four modules of this folder, each with its header:
 *   pool.h     the workers: a fixed pool forked once per slot, jobs handed
 *              out dynamically over pipes, poll(), fault isolation, signals
 *   cache.h    the results cache (.results, .cache/): every finished job
 *              recorded as it completes; resume, seeding, verification
 *   outputs.h  summary.csv, trajectories/, study.json, manifest.txt, the
 *              two-phase commit, the sweeps of leftovers
 *   gen.h      the generations of the output set, the one switch, and the
 *              only ways the run layer deletes a file
 * No threads, no shell.  The jobs are the study's sim runs, or jobs of
 * another kind given by the caller (run_tasks below: a fit study's fits),
 * which go through the same pool, cache, shards, merge and commit.
 *
 * Fault isolation.  A job whose worker dies (a signal, an early exit) or
 * stays past the job timeout (the parent SIGKILLs it) is recorded with a
 * runner status (RUN_STATUS_*) for every model, a job queued behind it goes
 * to another worker, a replacement worker is forked, and the other jobs
 * still run.  Solver failures come back from the worker as the sim_result's
 * own SIM_FAIL* status.
 *
 * Outputs, all under OUT/<name>/ (created by run_study; nothing is created
 * before it is called, so a study that fails to load touches nothing):
 * summary.csv, trajectories/ (when study->trajectories), study.json, and
 * figures/, o->figures drawing into it.  Each name is the engine's link
 * into the current generation of the outputs (gen.h): the new set is
 * written whole into a fresh generation directory, figures included, and
 * one rename of OUT/<name>/.current switches every name at once
 * (outputs.h): an interrupted, killed or failed run leaves the previous
 * outputs (if any) intact and no partial file, and the directory is what
 * a fresh run writes.  A symlink the engine did not make at an output name,
 * a symlinked .cache/, a device or a FIFO there is refused before anything
 * runs (RUN_EIO naming it).  summary.csv and the trajectories depend only
 * on the study, never on -j or the order of completion; timings live in
 * study.json.
 *
 * Lock.  run_study() holds flock() on OUT/<name>/.lock for the whole run
 * (unless o->locked); a second run, merge or MPI farm on the same directory
 * fails with RUN_EBUSY (exit 2) and touches nothing.
 *
 * Signals.  run_study() catches SIGINT and SIGTERM for its duration (SIGPIPE
 * and SIGXFSZ are ignored, so that a full pipe or a file size limit is an
 * error return, not a death) and restores the previous dispositions before
 * it returns: on either it stops handing out jobs, kills the workers, removes
 * its temporary files and returns RUN_EINTERRUPTED with the signal in
 * results->signal.  Both are held over the commit's switch (outputs.h): one
 * that comes then waits for the switch, and run_study() returns the run's
 * own code (0 or 1) with the signal in results->signal, the outputs
 * complete.  The results cache is kept for --resume.  Workers
 * reset the handlers to the defaults and die with the parent
 * (PR_SET_PDEATHSIG), so a runner killed with SIGKILL leaves no orphans.
 *
 * The results cache (cache.h).  Every finished job is recorded in
 * OUT/<name>/.results as it completes, with the trajectory files of its ok
 * runs in OUT/<name>/.cache/, so that a killed runner loses at most the
 * jobs in flight.  Jobs whose worker crashed, timed out or exited are
 * recorded with that runner status: merge takes them as the failed rows
 * they are, and --resume runs them again.  Jobs that SACCADE_TEST_FAULT
 * made reply (kind 1) are not recorded.
 *
 * Resume (o->resume).  The records are read and each one verified: the
 * checksum, the record size and magic, the engine id, the key against
 * the current study's jobs (all jobs with that key take it), and each
 * trajectory file it names (size and checksum).  What passes is reused; what
 * fails is counted (results->nrejected: damaged; ->nstale: a key no job of
 * this study has, such as a job whose parameters changed, or a record of a
 * run without the trajectories this one wants) and recomputed.
 * The outputs are then written exactly as an uninterrupted run writes them.
 * .results is rewritten with the accepted records first (compaction), and
 * cache files no record refers to are removed.  Without o->resume a run
 * starts a new cache.  Either way what a killed runner left (temporary
 * names in OUT/<name>/ and .cache/, generations it never switched to) is
 * removed first, by exact name (gen.h).
 *
 * Shards (o->shard, see shard.h).  Only the jobs of the slice are run, into
 * OUT/<name>/shards/I-of-N/, which then holds the slice's summary.csv rows,
 * trajectories, study.json (the slice's jobs), .results, .cache/ and
 * manifest.txt.
 *
 * Seeding (o->seed_dirs, for merge).  The results are taken from the
 * .results of other run directories (shards of this study), with their
 * trajectories verified in DIR/trajectories/<id>-<model>.csv and linked (or
 * copied) into this run's cache; nothing is computed.  A job that no seed
 * directory has a valid record for is an error (RUN_EMISSING) naming it.
 *
 * Test-only fault switch: the environment variable
 *     SACCADE_TEST_FAULT=JOBID:KIND[,JOBID:KIND...]
 * (JOBID the 1-based job number, "7" or "007") makes that job's worker
 *     KIND 1  run it with sim_config.fault = 1 (a genuine solver failure)
 *     KIND 2  raise SIGSEGV            -> RUN_STATUS_CRASHED
 *     KIND 3  sleep forever            -> RUN_STATUS_TIMEOUT (after the timeout)
 *     KIND 4  _exit(3) without a reply -> RUN_STATUS_EXITED
 * It exists to exercise the fault isolation; it is not a user feature.
 *
 * Return codes by sign: 0 every run ok, 1 some run failed (each is a row),
 * < 0 the study could not be run or its outputs not written (RUN_E*). */
#ifndef RUN_RUNNER_H
#define RUN_RUNNER_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "run/shard.h"
#include "job/sim.h"
#include "study/study.h"
#include "plant/traj.h"

enum {
    RUN_OK = 0,
    RUN_FAILED = 1,        /* some runs failed; the outputs are written */
    RUN_ENOMEM = -1,
    RUN_EIO = -2,          /* an output directory or file could not be written */
    RUN_EFORK = -3,        /* no worker could be started (fork or pipe failed) */
    RUN_EINTERRUPTED = -4, /* SIGINT or SIGTERM: nothing written, see ->signal */
    RUN_EARG = -5,         /* bad run_options */
    RUN_EMISSING = -6,     /* seeding: a job has no valid result in the seed directories */
    RUN_EBUSY = -7         /* another run holds OUT/<name>/.lock */
};

/* Runner statuses, stored in sim_result.status next to SIM_OK and SIM_FAIL*
 * for every model of a job whose worker did not report. */
enum {
    RUN_STATUS_CRASHED = 101, /* the worker was killed by a signal */
    RUN_STATUS_TIMEOUT = 102, /* no result within the job timeout; killed */
    RUN_STATUS_EXITED = 103   /* the worker exited without reporting */
};

/* The status column's word for a status: "ok", "solver-failed",
 * "no-equilibrium", "no-matched-width", "crashed", "timeout", "exited"
 * ("unknown" otherwise).  Static string. */
const char *run_status_name(int status);

/* Called after the jobs, during the commit, when the run was not
 * interrupted: write what comes of the results into setdir, the new
 * generation (its figures/ exists and is empty; a sensitivity.csv there is
 * part of the set), before the new outputs are switched into place.
 * Returns 0, or < 0 with a one-line message in err; run_study() then
 * returns RUN_EIO and the previous outputs stay. */
struct run_results;
typedef int (*run_figure_fn)(const study *s, const struct run_results *r, const char *setdir,
                             void *data, char *err, size_t errlen);

/* Jobs of another kind than the study's sim runs (a fit study's fits,
 * run/fit_study.h): with run_options.tasks the runner runs tasks->njobs
 * jobs of the caller's through the same pool, results cache, shards, merge
 * and generation switch.  A job's result is tasks->size bytes of the
 * caller's layout, computed in a worker from the memory it inherited at
 * the fork (nothing is sent but the index), so that it depends only on the
 * job; the parent keeps it in run_results.task_res.
 *
 * Recorded (tasks->record, size at most CACHE_TASK_MAX of cache.h) results
 * go into .results under tasks->keys[i], so that --resume takes a finished
 * job's result instead of computing it again and merge takes a shard's.  A
 * kind with record 0 is never recorded: --resume computes it again, and a
 * shard of it cannot be merged (the caller refuses --shard).
 *
 * Faults (SACCADE_TEST_FAULT) apply by job number as for sim jobs; kind 1
 * is passed to run() as fault = 1.  A job whose worker died gets lost()'s
 * row.  Trajectories are never written for tasks. */
struct run_results;
typedef struct run_tasks {
    size_t njobs;
    size_t size;             /* bytes of one job's result */
    const uint64_t *keys;    /* njobs job keys: what each job computes */
    const char *const *ids;  /* njobs ids for messages and manifests ("007") */
    int record;              /* record the results in the cache (see above) */
    void *data;              /* the callbacks' */
    /* In a worker: compute job i into out (size bytes, zeroed); fault 1:
     * fail genuinely (the test switch's kind 1). */
    void (*run)(void *data, size_t i, int fault, void *out);
    /* In the parent: the result of job i whose worker did not report
     * (status RUN_STATUS_*, msg why) into out (size bytes, zeroed). */
    void (*lost)(void *data, size_t i, int status, const char *msg, void *out);
    /* Is res a success (counted in nok, else nfailed)? */
    int (*ok)(void *data, size_t i, const void *res);
    /* The commit's phase 1: write the tables of r (the jobs with done set,
     * results in r->task_res) into setdir, the new generation, each through
     * ut_out; a shard (r's shard count > 0) writes its slice's.  0, or < 0
     * with a one-line message in err. */
    int (*write)(void *data, const struct run_results *r, const char *setdir, char *err,
                 size_t errlen);
} run_tasks;

typedef struct run_options {
    int jobs;             /* workers, >= 1 (capped at the job count) */
    const char *out_dir;  /* the study goes to out_dir/<name>/ */
    double job_timeout;   /* seconds per job (all its models), > 0 */
    int quiet;            /* no progress on stderr */
    int progress;         /* RUN_PROGRESS_* */
    int keep_trajectories; /* keep every ok run's trajectory in the results
                              (for the figures); costs n rows x 17 doubles each */
    run_figure_fn figures; /* may be NULL: no figures drawn */
    void *figures_data;
    const char *gl_backend; /* the GL backend the figures draw with ("osmesa",
                               "egl"), written into study.json; NULL: not */
    int resume;           /* reuse the verified records of OUT/<name>/.results */
    shard_spec shard;     /* count 0: the whole study; else only that slice */
    const char *const *seed_dirs; /* merge: take every result from these */
    int nseed;
    int locked;           /* the caller holds OUT/<name>/.lock (run_lock()) */
    uint64_t study_hash;  /* with study_hash_set: shard_file_hash() of the bytes */
    int study_hash_set;   /* the study was parsed from (else the file is hashed) */
    /* Set by the MPI farm (mpi/farm.h) for the run that writes its outputs,
     * so that study.json says what the farm did: */
    int mpi_ranks;        /* > 0: the farm's ranks; "workers" is mpi_ranks - 1,
                             and "mpi_ranks" is written */
    size_t mpi_prior;     /* jobs done before the farm (--resume): only these
                             count as "reused" (->nfarmed counts the others) */
    double mpi_t0;        /* ut_now_mono() when the farm began: the wall time's start */
    const run_tasks *tasks; /* NULL: the study's sim jobs; else these (above) */
} run_options;

/* Take the lock of a run directory: flock(LOCK_EX | LOCK_NB) on dir/.lock
 * (created; never removed, so that two runners always meet on one inode),
 * held until the descriptor is closed (at exit at the latest).  run_study()
 * takes it for the whole run unless o->locked; the MPI farm takes it on
 * rank 0 for its run and sets o->locked.  Returns the descriptor (O_CLOEXEC),
 * or -1 with a one-line message in err: RUN_EBUSY's "in use by another run"
 * when another process holds it, else the failing call. */
int run_lock(const char *dir, int *code, char *err, size_t errlen);

enum {
    RUN_PROGRESS_AUTO = 0, /* a bar when stderr is a terminal, else plain lines */
    RUN_PROGRESS_BAR = 1,  /* one line redrawn with \r, at most 10 times a second */
    RUN_PROGRESS_PLAIN = 2 /* a line at 25, 50, 75 and 100 % */
};

/* Fills the defaults: jobs = online cores, out_dir "out", timeout 60 s,
 * progress auto, no trajectories kept, no figures. */
void run_options_defaults(run_options *o);

/* One job's outcome. */
typedef struct run_job {
    int done;                      /* a result (or a failure) was recorded */
    sim_result res[SIM_NMODELS];   /* for the models in study->models; others zeroed */
    trj_traj *traj[SIM_NMODELS];   /* with keep_trajectories, ok runs only; else NULL */
    double wall_seconds;           /* dispatch to result, as seen by the parent */
    int worker_pid;                /* the worker that ran it */
} run_job;

/* Everything run_study() learned, in job order (study->jobs[i] <-> jobs[i]).
 * Owned by the caller: run_results_free() frees it and the trajectories. */
typedef struct run_results {
    const study *study; /* not owned */
    size_t njobs;
    run_job *jobs;
    size_t ndone;       /* jobs with done set */
    size_t nok;         /* jobs whose every model is SIM_OK */
    size_t nfailed;     /* jobs with a failed model */
    int workers;        /* pool size used */
    double wall_seconds;
    char started[32];   /* UTC, ISO 8601: 2024-05-01T12:00:00Z */
    char outdir[4096];  /* out_dir/<name> */
    int signal;         /* SIGINT or SIGTERM when interrupted (RUN_EINTERRUPTED),
                           or held over the final switch (a code >= 0: the
                           outputs complete); else 0 */
    size_t nwant;       /* jobs this run is responsible for (the slice, or all) */
    size_t nreused;     /* resume/seeding: jobs taken from verified records */
    size_t nrejected;   /* records (or their trajectory files) found damaged */
    size_t nstale;      /* valid records of a job this study does not have */
    size_t nfarmed;     /* with o->mpi_ranks: jobs taken from the ranks' records */
    const shard_spec *shard; /* the run's slice (o->shard) */
    unsigned char *task_res; /* with o->tasks: njobs x tasks->size bytes, job i's
                                result at i x size (valid where done) */
} run_results;

/* Run the study.  *out (never NULL on return unless out of memory before
 * anything ran) receives the results, which the caller frees with
 * run_results_free(), also after an error.  err gets a one-line message for
 * the < 0 codes.  Prints progress on stderr unless o->quiet; the closing
 * account is the caller's (cli_run prints it from the results).  Not
 * reentrant: one run per process at a time (signal state). */
int run_study(const study *s, const run_options *o, run_results **out, char *err, size_t errlen);

/* Accepts NULL. */
void run_results_free(run_results *r);

/* The git commit of this build, for study.json: the Makefile bakes it into
 * runner.o alone (SAC_GIT_COMMIT), so that a new commit recompiles one file. */
const char *run_git_commit(void);

/* This machine's host name into buf ("unknown" when it has none), for
 * study.json. */
void run_host_name(char *buf, size_t len);

#endif
