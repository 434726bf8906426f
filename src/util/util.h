/* util.h - the few helpers every layer above needs: directories, the
 * monotonic clock, qsort comparisons, the test-only fault list, and the one
 * way the engine writes a file into place.
 *
 * Lowest layer of src/: it includes nothing of the project.  Prefix ut_.
 * Functions return 0 on success and -1 with errno set on failure, unless a
 * comment says otherwise.
 *
 * Writing a file (ut_out): every output the engine makes is written to a
 * temporary name in the same directory, flushed, fsynced, and renamed over
 * the final name, so a reader sees the old file or the whole new one, never
 * a part.  The temporary name is always
 *
 *     FINAL.tmp.PID.N        (N counts the temporaries of this process)
 *
 * so every sweep of leftovers (a kill -9 mid-write) recognises it by the
 * one marker ut_is_temp_name() tests.  A path that is not a regular file or
 * a new name (a device such as /dev/null, a FIFO, a symlink to either, or
 * "-" for standard output) is written directly instead: renaming over it
 * would replace the device node or the link with a regular file. */
#ifndef UT_UTIL_H
#define UT_UTIL_H

#include <stddef.h>
#include <stdio.h>

/* mkdir -p: create path and its missing parents (mode 0777 less umask).
 * Fails with ENOTDIR when path or a parent exists and is not a directory,
 * ENAMETOOLONG past 4095 bytes. */
int ut_mkdir_p(const char *path);

/* Seconds on CLOCK_MONOTONIC (for elapsed times only). */
double ut_now_mono(void);

/* qsort comparisons: doubles (NaN last), strings (char * elements, strcmp
 * order), uint64_t. */
int ut_cmp_double(const void *a, const void *b);
int ut_cmp_str(const void *a, const void *b);
int ut_cmp_u64(const void *a, const void *b);

/* The one number grammar of study files and --set values: YAML 1.2's core
 * schema, i.e. an optional sign, decimal digits with an optional fraction
 * and exponent, or .inf / .nan (and their capitalised forms).  No hex, no
 * "inf"/"nan" words, no white space.  A value beyond double's range rounds
 * as strtod rounds it (+-inf, or 0 for 1e-400), for the setting's range
 * check to refuse by name.  Returns 1 with *v set, 0 when s is no number. */
int ut_parse_number(const char *s, double *v);

/* One CSV text field (RFC 4180): as it is, or in double quotes with inner
 * quotes doubled when it holds a comma, quote, CR or LF, or begins or ends
 * with a space (which readers may trim). */
void ut_csv_field(FILE *f, const char *s);

/* ---- test-only faults ------------------------------------------------------
 * SACCADE_TEST_FAULT=JOBID:KIND[,JOBID:KIND...] asks the runner's workers
 * (and the MPI ranks) to misbehave on 1-based job JOBID: KIND 1 a solver
 * failure, 2 a crash (SIGSEGV), 3 a hang, 4 an exit without a reply. */
typedef struct ut_fault {
    long job; /* 0-based */
    int kind; /* 1..4 */
} ut_fault;

/* Parse the variable's value (NULL or "" is no fault: *out NULL, *n 0).
 * On success *out is malloc'ed (caller frees) and 0 is returned; -1 when
 * the value is malformed (EINVAL) or memory runs out (ENOMEM). */
int ut_faults_parse(const char *value, ut_fault **out, size_t *n);

/* The kind listed for 0-based job, 0 for none. */
int ut_fault_of(const ut_fault *f, size_t n, size_t job);

/* ---- writing a file into place --------------------------------------------- */
typedef struct ut_out {
    FILE *f;     /* write here between ut_out_open and ut_out_commit */
    char *final; /* the path asked for (owned) */
    char *tmp;   /* the temporary name (owned), NULL when written directly */
    int direct;  /* 1: not renamed (a device, FIFO, "-") */
} ut_out;

/* Open path for writing as described at the top.  o is the caller's; on
 * success o->f is ready and the caller ends with exactly one of
 * ut_out_commit or ut_out_abort.  On failure (-1, errno set) nothing was
 * created and o needs no further call. */
int ut_out_open(ut_out *o, const char *path);

/* Finish: fflush, fsync (regular files), fclose, rename into place.
 * Returns 0, or -1 with errno set and the temporary removed (the previous
 * file at the final path, if any, is untouched).  o is reset either way. */
int ut_out_commit(ut_out *o);

/* Give up: close and remove the temporary (a direct output stays as far
 * as it was written).  Accepts an o that was never opened or was reset. */
void ut_out_abort(ut_out *o);

/* Write a whole file through ut_out: fill(f, ctx) writes the content and
 * returns 0, or non-zero to abort (its value is returned, errno as fill
 * left it).  Returns 0 or -1/fill's code with nothing half-written left. */
int ut_write_file(const char *path, int (*fill)(FILE *f, void *ctx), void *ctx);

/* The temporary name of final (FINAL.tmp.PID.N, the counter this
 * process's) into buf; -1 (ENAMETOOLONG) when it does not fit.  ut_tmp_open
 * creates it (O_EXCL, mode 0666 less umask) and returns the descriptor, or
 * -1 with errno set.  For writers that rename into place themselves (the
 * results cache defers its renames); the rest use ut_out. */
int ut_tmp_name(char *buf, size_t len, const char *final);
int ut_tmp_open(char *buf, size_t len, const char *final);

/* Does name (a file name, no directory) have the temporary marker ".tmp."? */
int ut_is_temp_name(const char *name);

/* fsync a file or directory by name (a directory: so renames into it
 * survive a crash of the machine). */
int ut_fsync_path(const char *path);

#endif
