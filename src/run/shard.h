/* shard.h - slices of a study for schedulers, and their manifests.
 *
 * Shard I of N (1 <= I <= N) holds the jobs whose 0-based index i has
 * i mod N == I - 1: job 1, N+1, 2N+1, ... go to shard 1.  Deterministic (it
 * depends only on the job count) and balanced (the shards' sizes differ by at
 * most one job, and a sweep's slow corner is spread over all of them).
 *
 * A shard's directory (OUT/<name>/shards/I-of-N/) holds what a run writes
 * (summary.csv with the slice's rows, trajectories/, study.json, .results)
 * and manifest.txt, a line-oriented text file:
 *     saccade-shard 2
 *     study NAME
 *     study_file PATH                  as given to run (relative to its cwd)
 *     study_abs PATH                   the same made absolute (realpath)
 *     study_hash HEX16                 key_hash() of the study file's bytes
 *     engine VERSION                   key_engine_id(): version+commit.srchash
 *     shard I N
 *     njobs TOTAL                      jobs in the whole study
 *     job INDEX ID KEYHEX              one per job of the slice, in job order
 *     end
 * The paths are escaped so that each stays on its line: a backslash as
 * \\, newline, carriage return and tab as \n \r \t, any other byte below
 * 0x20 and 0x7f as \xHH.  A version 1 manifest (an earlier build's: no
 * study_abs, paths unescaped) is read as it was written.
 * The job results themselves are the .results records next to it (see
 * runner.h); merge checks both.
 *
 * Return codes: 0 ok, < 0 error (SHARD_E*) with a one-line message. */
#ifndef SHARD_SHARD_H
#define SHARD_SHARD_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

enum {
    SHARD_OK = 0,
    SHARD_EARG = -1,    /* a malformed I/N or environment */
    SHARD_EIO = -2,     /* a manifest cannot be read */
    SHARD_EFORMAT = -3, /* a manifest is not one */
    SHARD_ENOMEM = -4
};

typedef struct shard_spec {
    int index; /* 1-based */
    int count; /* 0: not sharded */
} shard_spec;

/* Does shard sp own the 0-based job i?  (Every job when not sharded.) */
int shard_owns(const shard_spec *sp, size_t i);

/* Parse "I/N" (1 <= I <= N <= 100000). */
int shard_parse(const char *text, shard_spec *sp, char *err, size_t errlen);

/* Inside a Slurm job array: SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT,
 * SLURM_ARRAY_TASK_MIN (default 1 when unset) and SLURM_ARRAY_TASK_STEP
 * (default 1) give I = (ID - MIN) / STEP + 1 and N = COUNT, so that
 * --array=1-4 and --array=0-3 both give shards 1..4 of 4.  Returns 1 and
 * fills sp when SLURM_ARRAY_TASK_ID is set, 0 when not (sp untouched), < 0
 * when the variables are inconsistent (an array with gaps, say). */
int shard_from_env(shard_spec *sp, char *err, size_t errlen);

/* The manifest as read back. */
typedef struct shard_manifest {
    char dir[4096];        /* the directory it was read from */
    char study[80];
    char study_file[4096]; /* as given to run */
    char study_abs[4096];  /* absolute; "" in a version 1 manifest */
    uint64_t study_hash;
    char engine[64];
    shard_spec spec;
    size_t njobs_total;
    size_t n;              /* jobs in the slice */
    size_t *job;           /* n 0-based indices */
    uint64_t *key;         /* n keys */
} shard_manifest;

/* Write the manifest (the fields above; job/key the slice's n jobs, ids[i]
 * their ids).  Returns 0, or -1 on a write error (errno set). */
int shard_manifest_write(FILE *f, const shard_manifest *m, const char *const *ids);

/* Read DIR/manifest.txt.  *out is the caller's (shard_manifest_free()). */
int shard_manifest_read(const char *dir, shard_manifest **out, char *err, size_t errlen);

/* Accepts NULL. */
void shard_manifest_free(shard_manifest *m);

/* key_hash() of a file's bytes.  Returns 0, or -1 (errno set). */
int shard_file_hash(const char *path, uint64_t *h);

/* Read a study file into memory in one pass (so that a FIFO or a process
 * substitution, which can be read once, works), at most
 * STUDY_MAX_FILE_BYTES, and hash those bytes (key_hash(), as
 * shard_file_hash() does): the caller parses the same buffer with
 * study_load_string(path, *text, *len, ...), so that the hash in a
 * manifest names exactly the bytes that were parsed.  On success *text is
 * malloc'ed and NUL-terminated (the caller frees it) and 0 is returned; on
 * failure *text is NULL, err gets study_load()'s message for it ("FILE:
 * cannot read: REASON", "FILE: larger than N bytes", "FILE: out of memory")
 * and -1 is returned. */
int shard_read_study(const char *path, char **text, size_t *len, uint64_t *hash, char *err,
                     size_t errlen);

#endif
