/* fit_pool.h - run independent fit tasks in forked worker processes.
 *
 * fit_pool_run() forks nw workers that take task indices from a counter in
 * shared memory (mmap MAP_SHARED | MAP_ANONYMOUS, an atomic fetch-add: the
 * next free task goes to whichever worker is idle) and write each task's
 * result, a fixed number of bytes, into its slot of a shared result array.
 * Each task is computed from the parent's memory as it was at the fork
 * (workers inherit it; nothing is sent), so the results depend only on the
 * task index, never on nw or on which worker ran a task: output built from
 * them is byte-identical at any -j.  nw <= 1 runs the tasks in the calling
 * process (no fork).
 *
 * A worker that dies (a signal, an exit) leaves its task's done[i] 0; the
 * other tasks still complete (the dead worker's later tasks are taken by the
 * others).  Cost: one fork per worker per call (about 0.1-0.3 ms), so a
 * call is worth it for tasks of a few ms and more (one simulation and up).
 *
 * Owner: the caller's res (n * size bytes) and done (n bytes); returns 0,
 * or -1 with errno set when the shared memory or every fork failed. */
#ifndef FIT_FIT_POOL_H
#define FIT_FIT_POOL_H

#include <stddef.h>

/* Compute task i into out (size bytes, zeroed before). */
typedef void (*fit_task_fn)(size_t i, void *out, void *data);

int fit_pool_run(size_t n, size_t size, fit_task_fn fn, void *data, size_t nw, void *res,
                 unsigned char *done);

#endif
