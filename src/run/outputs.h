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
 *
 * The two-phase commit (outputs_commit).  Phase 1 prepares every file under
 * a temporary name in its final directory and syncs it: summary.csv,
 * study.json and the manifest through ut_out, each trajectory linked from
 * the cache under cache_tmp_path(); a final name that is a directory is
 * found here.  A failure in phase 1 removes the temporaries and leaves
 * every old output as it was.  Phase 2 renames: the trajectories, the
 * manifest, study.json, and summary.csv last (when it is there, so is the
 * rest of this run), then syncs the directories.  After summary.csv, the
 * files of trajectories/ this run did not produce (a failed job's, a job no
 * longer in the study) are removed.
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

/* Create OUTDIR and its figures/, .cache/ and (with trajectories)
 * trajectories/.  0, or -1 (RUN_EIO naming the directory). */
int outputs_make_dirs(run_ctx *c);

/* The commit described above.  0, or -1 with the error set. */
int outputs_commit(run_ctx *c);

/* Remove the files whose name holds ".tmp." in OUTDIR, trajectories/ and
 * .cache/: a killed runner's or worker's leftovers, or this run's own. */
void outputs_sweep_tmps(run_ctx *c);

/* Remove the cache files whose key no accepted record has (c->reused_key;
 * all of them on a fresh run). */
void outputs_sweep_cache(run_ctx *c);

#endif
