/* run_impl.h - private to src/run: the state of one run_study() call, shared
 * by runner.c (setup, dispatch loop, finish), pool.c (the workers), cache.c
 * (the results cache) and outputs.c (the files written), as cvode_impl.h
 * holds CVodeMem for the files of CVODE.  Nothing outside src/run includes
 * it; the MPI farm uses the public runner.h and cache.h. */
#ifndef RUN_RUN_IMPL_H
#define RUN_RUN_IMPL_H

#include <stddef.h>
#include <stdint.h>

#include "run/cache.h"
#include "run/outputs.h"
#include "run/pool.h"
#include "run/runner.h"
#include "util/util.h"

/* A job key and the job: sorted by key, the records find their jobs. */
typedef struct run_key_ix {
    uint64_t key;
    size_t job;
} run_key_ix;

struct run_ctx {
    const study *s;
    const run_options *o;
    run_results *r;
    run_pool *pool;        /* pool.c's */
    int keep;              /* workers send trajectories back (o->keep_trajectories) */
    int want_traj;         /* workers compute full trajectories */
    const run_tasks *tasks; /* o->tasks: jobs of the caller's kind, else NULL */
    int traj;              /* sim jobs writing trajectories (s->trajectories) */
    long self;             /* the parent's pid */
    ut_fault *faults;      /* SACCADE_TEST_FAULT (test-only) */
    size_t nfaults;
    uint64_t *keys;        /* njobs job keys */
    run_key_ix *kix;       /* njobs, sorted by key */
    size_t *todo;          /* the jobs to compute, in job order */
    size_t ntodo;
    int rec_fd;            /* OUT/<name>/.results, appended; -1 when not open */
    int lock_fd;           /* OUT/<name>/.lock, held for the run; -1 when not ours */
    int out_fd;            /* OUT/<name>/ (outputs_make_dirs); -1 when not open */
    long commit_steps;     /* renames of the commit so far (SACCADE_TEST_COMMIT) */
    double last_sync;      /* of rec_fd */
    cache_record *acc;     /* the records accepted from the caches */
    size_t nacc, capacc;
    uint64_t *reused_key;  /* their keys, sorted (the cache sweep keeps these) */
    size_t nreused_key;
    double t0;             /* ut_now_mono() at the start */
    int fatal;             /* a RUN_E* code once something went wrong beyond a job */
    char *err;
    size_t errlen;
    int bar, plain_q;      /* progress */
    double last_draw;
};

/* Record the first error of the run: c->fatal = code, the message in
 * c->err.  Later calls keep the first cause. */
void run_set_err(run_ctx *c, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* The number of models the study runs. */
int run_nmodels(const study *s);

/* Job i's id: the study job's, or the task's (o->tasks). */
const char *run_job_id(const run_ctx *c, size_t i);

/* write() all n bytes, retrying after EINTR and short writes; 0, or -1 with
 * errno set. */
int run_write_all(int fd, const void *p, size_t n);

#endif
