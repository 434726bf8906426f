/* pool.h - the worker pool of run_study(): fork, feed, poll, reap.
 *
 * A fixed pool of worker processes (forked once per slot, not per job; no
 * threads, no exec) runs the jobs of run_ctx.todo.  The parent writes job
 * indices to a worker's job pipe, up to POOL_DEPTH in flight per worker
 * while more jobs than workers are left (so that no worker idles while the
 * parent stores its last reply), one at a time near the end (so that none
 * waits behind a slow one).  The parent waits in poll() on the result pipes
 * and on the signal self-pipe.
 *
 * The wire.  Parent -> worker: a uint32_t job index per job (atomic: less
 * than PIPE_BUF); EOF means "no more jobs, exit 0".  Worker -> parent, per
 * job: a pool_wire_head, one sim_result per model of the study in model
 * order, then, with run_ctx.keep, per model a uint64_t row count and the
 * rows (TRJ_NCOL doubles each).  Both ends are one executable (fork without
 * exec), so raw structs are safe.  A reply that does not parse is the job's
 * crash ("malformed reply from the worker").
 *
 * Fault isolation.  A worker that dies (a signal, an early exit) or stays
 * past o->job_timeout on one job (SIGKILLed) costs only that job: it is
 * recorded with RUN_STATUS_CRASHED / _TIMEOUT / _EXITED for every model
 * (and in the results cache, so that merge sees the row), the jobs queued
 * behind it go to another worker, and the slot is forked again.  Workers
 * write the trajectories of their ok runs into the cache themselves
 * (cache_write_trajectory, in parallel), reset SIGINT/SIGTERM/SIGPIPE to
 * the defaults, die with the parent (PR_SET_PDEATHSIG) and abort on out of
 * memory (the allocation policy for workers).
 *
 * Signals.  pool_signals_catch() installs the handlers for SIGINT and
 * SIGTERM (they record the signal and write to the self-pipe, so that a
 * signal between the check and poll() still wakes poll()) and ignores
 * SIGPIPE (a dead worker's pipe is EPIPE, not death) and SIGXFSZ (a file
 * size limit is EFBIG, an error reported, not death).
 *
 * Every function takes the run's state (run_impl.h) and reports what goes
 * wrong beyond a job through run_set_err(). */
#ifndef RUN_POOL_H
#define RUN_POOL_H

#include <signal.h>

typedef struct run_ctx run_ctx;
typedef struct run_pool run_pool;

/* Jobs in flight per worker: the one it runs and one waiting in its pipe. */
#define POOL_DEPTH 2

/* The dispositions pool_signals_catch() replaced. */
typedef struct pool_sigsave {
    struct sigaction old_int, old_term, old_pipe, old_xfsz;
    int set;
} pool_sigsave;

/* Install the handlers (above), before any fork: a signal can come at any
 * time and must find the flag in place.  Returns 0, or -1 (RUN_EFORK set:
 * the self-pipe could not be made). */
int pool_signals_catch(run_ctx *c, pool_sigsave *save);

/* Put back what pool_signals_catch() replaced (nothing if it failed) and
 * close the self-pipe. */
void pool_signals_restore(pool_sigsave *save);

/* SIGINT or SIGTERM once caught, else 0. */
int pool_signal(void);

/* The pool state for up to n workers, none forked yet: c->pool.  Returns 0
 * or -1 (RUN_ENOMEM set).  pool_free() accepts NULL. */
int pool_new(run_ctx *c, int n);
void pool_free(run_pool *p);

/* Jobs not yet handed out (requeued ones included). */
size_t pool_jobs_left(const run_ctx *c);

/* Fork every empty slot while jobs are left.  A failed fork is retried on
 * the next call while another worker lives; returns -1 (RUN_EFORK set)
 * only when no worker at all could be started. */
int pool_fill(run_ctx *c);

/* Hand jobs out (POOL_DEPTH above) and close the job pipe of a worker with
 * nothing left to do, so that it exits. */
void pool_feed(run_ctx *c);

/* Wait for replies, a signal or the nearest job deadline (0.1 s at most,
 * for the progress line) and take every complete reply: its results into
 * c->r, its record into the cache. */
void pool_wait(run_ctx *c);

/* Kill the workers whose running job is past o->job_timeout at now and
 * record the job as a timeout; then reap the workers that are gone,
 * recording the job a dead one was running. */
void pool_check(run_ctx *c, double now);

/* Stop every worker (force: SIGKILL, else EOF on its job pipe) and wait for
 * it; neither can hang. */
void pool_stop(run_ctx *c, int force);

/* Test-only (SACCADE_TEST_FAULT, runner.h): act out fault kind 2 (SIGSEGV,
 * no core file), 3 (hang) or 4 (_exit(3)) in a worker or an MPI rank;
 * other kinds return at once (1 is the job's own, sim_config.fault). */
void run_test_fault_enact(int kind);

#endif
