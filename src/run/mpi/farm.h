/* farm.h - an MPI task farm for run_study() (the optional MPI build).
 *
 * Built only with `make MPI=1` (build/mpi/saccade, -DSAC_MPI), entered by
 * `mpirun -np N build/mpi/saccade run STUDY --mpi`.  Every rank loads the
 * study itself (the study file, the output directory and the binary must be
 * visible under the same paths on every node: a shared file system).
 *
 * Rank 0 only dispatches.  It hands job indices out dynamically, in batches
 * (up to FARM_BATCH_MAX per message, fewer near the end so that no rank waits
 * behind a slow one; two batches in flight per rank), to ranks 1..N-1.  Each
 * of those runs its jobs' models in-process (sim_run(), no fork), writes the
 * trajectory files itself into OUT/<name>/.cache/<key>-<model>.csv (under a
 * ".tmp." name, then renamed, as the local workers do) and sends back one
 * fixed-size record per job: the sim_result of each model and the size and
 * key_hash() of each trajectory file.  Ranks send what they finished at the
 * end of each batch and at least every FARM_FLUSH_SECONDS.
 *
 * Outputs.  Rank 0 appends every answered job to OUT/<name>/.results as a
 * cache_record (cache.h), then calls run_study() with resume: the runner
 * verifies every record and trajectory and writes summary.csv,
 * trajectories/, study.json and figures/ itself, so the outputs are those
 * of a local run byte for byte (study.json aside: timings, host, and what
 * the farm did, passed in the run options: "workers" the N-1 ranks,
 * "mpi_ranks" N, "reused" only the jobs done before it).  Any job without a record (its rank lost, a record the
 * runner rejects, a test fault) is computed there by the local fork pool
 * (o->jobs workers on rank 0's node), with the local pool's fault isolation:
 * a job that crashes or hangs becomes the same crashed / timeout row a local
 * run gives.
 *
 * Lost ranks.  Rank 0 waits with MPI_Iprobe and a deadline: a rank with jobs
 * outstanding that sends nothing for o->job_timeout seconds (plus
 * FARM_FLUSH_SECONDS) is reported on stderr as not answering and is given no
 * more work; the job it was running is left to the local pool (above), the
 * jobs queued behind it go to the other ranks.  Errors are returned, not
 * fatal (MPI_ERRORS_RETURN): a failed send marks the rank lost the same way.
 * When a rank was lost rank 0 does not call MPI_Finalize (it would wait for
 * that rank): it exits, and mpirun then ends the remaining ranks and reports
 * the abnormal end.  What is NOT detected: Open MPI (4.x, without ULFM)
 * normally aborts the whole job itself when a rank process dies (a signal,
 * an exit without MPI_Finalize), killing rank 0 before it can react; then no
 * output is written, but every job answered so far is in .results and
 * `run --resume` (local or --mpi) continues from there.  A rank that is slow
 * but alive past the deadline is treated as lost (its late answers are
 * dropped).  A node whose file system loses a trajectory file is caught by
 * the runner's checksum (the job is recomputed locally).
 *
 * --resume: the valid records already in .results are not dispatched again
 * (the runner verifies them at the end, as for a local resume).  --shard is
 * refused with --mpi (RUN_EARG).  With a single rank there is nobody to farm
 * out to: everything runs in the local pool.
 *
 * SACCADE_TEST_FAULT (runner.h) is honoured by the ranks: KIND 1 a solver
 * failure, 2 SIGSEGV, 3 hang, 4 _exit(3); such jobs are never recorded, so
 * the local pool runs them again and gives the rows a local run gives.
 *
 * Contract: the same as run_study() on rank 0 (*out, err, return codes; the
 * caller frees *out).  MPI_Init is called here; ranks > 0 never return (they
 * call MPI_Finalize and exit(0), or exit(70) when MPI fails under them). */
#ifndef SAC_MPI_FARM_H
#define SAC_MPI_FARM_H

#include <stddef.h>

#include "run/runner.h"
#include "study/study.h"

#define FARM_BATCH_MAX 64
#define FARM_FLUSH_SECONDS 0.05

int mpi_run_study(const study *s, const run_options *o, run_results **out, char *err,
                  size_t errlen);

#endif
