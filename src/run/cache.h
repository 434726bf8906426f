/* cache.h - the results cache of a run directory: OUT/<name>/.results and
 * OUT/<name>/.cache/.
 *
 *   .results                  fixed-size binary records (cache_record), one
 *                             per finished job, appended as jobs complete
 *                             (one write() per job or batch; fdatasync() at
 *                             most once a second, and at the end), so that a
 *                             killed runner loses at most the jobs in flight
 *   .cache/<key>-<model>.csv  the trajectory of an ok run, written by the
 *                             process that ran it under a temporary name and
 *                             renamed (cache_write_trajectory); the files of
 *                             trajectories/ are hard links to these
 *
 * A record holds the job key (jobkey.h), the engine id (key_engine_id()),
 * every model's sim_result, the size and key_hash() of each trajectory file
 * it relies on, and a key_hash() over all of it.  This build's layout only:
 * the size field makes another build's record invalid.  Jobs whose worker
 * crashed, timed out or exited are recorded with that runner status (merge
 * takes them as the failed rows they are; --resume runs them again).
 *
 * A job of another kind (runner.h, run_tasks: a fit) has a record of the
 * same layout with models 0, CACHE_F_TASK in flags and its result's bytes
 * in task[] (at most CACHE_TASK_MAX; the rest zero); a job whose worker
 * did not report has CACHE_F_RUNNER as well.  A task's key never equals a
 * sim job's (its key names its kind), and each kind takes only its own
 * records.
 *
 * Used by the runner (the functions on run_ctx at the end: resume, seeding,
 * recording) and by the MPI farm (mpi/farm.c, which records its ranks'
 * answers here for the runner to verify and take). */
#ifndef RUN_CACHE_H
#define RUN_CACHE_H

#include <stddef.h>
#include <stdint.h>

#include "job/sim.h"
#include "plant/traj.h"

#define CACHE_REC_MAGIC 0x52434153u /* "SACR" */

typedef struct cache_record {
    uint32_t magic;  /* CACHE_REC_MAGIC */
    uint32_t size;   /* sizeof(cache_record): another layout is another format */
    char engine[24]; /* key_engine_id(): "0.1.0+1234abcd.5f3a9c01" at most */
    uint64_t key;    /* the job key (jobkey.h) */
    uint32_t models; /* SIM_MASK bits; 0 for a task */
    uint32_t flags;  /* CACHE_F_* */
    union {
        sim_result res[SIM_NMODELS];
        unsigned char task[SIM_NMODELS * sizeof(sim_result)]; /* CACHE_F_TASK */
    };
    uint64_t tsize[SIM_NMODELS]; /* the trajectory files written, bytes */
    uint64_t tsum[SIM_NMODELS];  /* and their key_hash() */
    uint64_t check;              /* key_hash() of every byte before it */
} cache_record;

#define CACHE_TASK_MAX (SIM_NMODELS * sizeof(sim_result))
enum {
    CACHE_F_TASK = 1,  /* a task's record: task[] holds its result */
    CACHE_F_RUNNER = 2 /* a task whose worker did not report (crashed, timeout, exited) */
};

/* Fill rec for a job of key whose models (SIM_MASK bits) gave res[] and
 * trajectory files of tsize[]/tsum[] (NULL: none written): zeroed first, so
 * that the checksum covers defined bytes, engine and check set. */
void cache_record_fill(cache_record *rec, uint64_t key, unsigned models, const sim_result *res,
                       const uint64_t *tsize, const uint64_t *tsum);

/* Fill rec for a task of key whose result is the size bytes at res
 * (size <= CACHE_TASK_MAX); runner_failed: its worker did not report. */
void cache_record_fill_task(cache_record *rec, uint64_t key, const void *res, size_t size,
                            int runner_failed);

/* Is rec whole and this build's (magic, size, checksum, engine id)? */
int cache_record_valid(const cache_record *rec);

/* Does rec hold a runner status (crashed, timeout, exited) for a model,
 * or CACHE_F_RUNNER: a failed row for merge, no result for --resume? */
int cache_record_runner_failed(const cache_record *rec);

/* Read the next record of fd (a whole one, through short reads and EINTR).
 * Returns 1, 0 at the end, -1 for a record cut short (a kill mid-write) or
 * a read error. */
int cache_record_read(int fd, cache_record *rec);

/* Append n records to fd (O_APPEND) in one write(), then fdatasync() when
 * *last_sync (ut_now_mono()) is CACHE_SYNC_SECONDS old.  0, or -1 with errno
 * set. */
#define CACHE_SYNC_SECONDS 1.0
int cache_append(int fd, const cache_record *rec, size_t n, double *last_sync);

/* OUTDIR/.cache/<16 hex key>-<model>.csv.  0, or -1 when it does not fit. */
int cache_path(char *buf, size_t len, const char *outdir, uint64_t key, int m);

/* Write trajectory t of model m of the job of key to its cache file (a
 * new temporary name, created O_EXCL, then renamed, so that a file under
 * its final name is always complete), hashing it as it goes: *size and
 * *sum get its length and key_hash().  Not fsynced: a record names its
 * size and sum, and a file that does not match is recomputed.  Returns 0
 * or an errno (the temporary removed). */
int cache_write_trajectory(const char *outdir, uint64_t key, int m, const trj_traj *t,
                           uint64_t *size, uint64_t *sum);

/* ---- for the runner (run_impl.h) ------------------------------------------ */
typedef struct run_ctx run_ctx;

/* Set up the jobs of a run: their keys, the records taken from the caches
 * (o->seed_dirs for merge, else OUT/<name>/.results with o->resume), each
 * verified (see runner.h, "Resume" and "Seeding") and counted in c->r, the
 * cache files no accepted record names removed, .results restarted with the
 * accepted records and kept open for appending, and c->todo the jobs left
 * to compute.  Seeding with jobs left is RUN_EMISSING naming them.  0 or -1
 * (the error set). */
int cache_prepare(run_ctx *c);

/* Record a finished job (res[] of the study's models, trajectory files
 * tsize[]/tsum[], NULL for none) in .results.  A failed write is RUN_EIO and
 * closes the file.  With c->tasks: res, tsize and tsum are ignored and the
 * job's task result (c->r->task_res) is recorded, when tasks->record;
 * runner_failed marks a worker that did not report. */
void cache_record_job(run_ctx *c, size_t job, const sim_result *res, const uint64_t *tsize,
                      const uint64_t *tsum, int runner_failed);

/* Put the file from at to: a hard link (the cache keeps its copy for a
 * later resume), or a copy where links do not work (another file system).
 * A stale name at to is replaced.  Returns 0 or an errno. */
int cache_link_or_copy(const char *from, const char *to);

#endif
