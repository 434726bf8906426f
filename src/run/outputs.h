/* outputs.h - the files a run writes into OUT/<name>/ (or a shard's
 * directory) and the sweeps that keep that directory what a fresh run
 * writes.
 *
 *   summary.csv                    job,<swept paths>,model,status,message,
 *                                  sim_csv_metrics_header(0)
 *   trajectories/<id>-<model>.csv  when study->trajectories, ok runs only:
 *                                  links to (or copies of) the cache files
 *   study.json                     the resolved study, timings, host, commit
 *                                  (with o->mpi_ranks, what the farm did)
 *   manifest.txt                   a shard's (shard.h)
 *   figures/                       drawn by o->figures
 *
 * each name the engine's link into the current generation (gen.h).
 *
 * The commit (outputs_commit).  Phase 1 writes the whole new set into a
 * fresh generation directory: summary.csv, study.json and the manifest
 * through ut_out, each trajectory linked from the cache, the figures drawn
 * (o->figures, with SIGINT and SIGTERM live); then syncs it.  A failure or
 * a signal in phase 1 removes the new generation and leaves every old
 * output as it was.  Phase 2, with SIGINT and SIGTERM held: the names'
 * links made where missing (an earlier flat layout adopted), files the
 * engine does not own carried over from the old generation, the one
 * rename of .current (the commit point), then the old generation removed.
 * A kill -9 anywhere leaves the old set or the new one, whole.
 *
 * Every function on run_ctx reports a failure through run_set_err(). */
#ifndef RUN_OUTPUTS_H
#define RUN_OUTPUTS_H

#include <stdio.h>

#include "study/study.h"

struct run_results;
typedef struct run_ctx run_ctx;

/* Write the summary of s/r as summary.csv holds it to f (for tests and
 * tools too).  Returns 0, or -1 on a write error (errno set). */
int run_write_summary(FILE *f, const study *s, const struct run_results *r);

/* study.json's provenance members, each after ",\n  ": "engine_version"
 * (engine), "git_commit", "started" and "host" (this machine's). */
void run_json_provenance(FILE *f, const char *engine, const char *started);

/* Create OUTDIR and its .cache/, open OUTDIR (c->out_fd) and check its
 * entries (gen_check(): a symlinked .cache or a foreign link at an output
 * name is refused).  0, or -1 (RUN_EIO naming the path). */
int outputs_make_dirs(run_ctx *c);

/* The commit described above.  0, or -1 with the error set (a signal in
 * phase 1: -1 without an error; pool_signal() says which). */
int outputs_commit(run_ctx *c);

/* Remove the temporary names (gen_tmp_base()) of OUTDIR and .cache/: a
 * killed runner's or worker's leftovers, or this run's own. */
void outputs_sweep_tmps(run_ctx *c);

/* The same, and every generation but the current one (a run killed in
 * its commit).  Under the lock only. */
void outputs_sweep_stale(run_ctx *c);

/* Remove the cache files whose key no accepted record has (c->reused_key;
 * all of them on a fresh run), by exact name, never through a link. */
void outputs_sweep_cache(run_ctx *c);

#endif
