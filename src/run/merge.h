/* merge.h - check that shard directories form one whole study.
 *
 * mrg_collect() reads the manifest of each directory given (a directory
 * without a manifest.txt but with shard subdirectories, such as
 * out/<name>/shards, stands for all of them, in name order) and checks that
 * together they are every shard 1..N of one split of one study file, run by
 * this engine (key_engine_id()):
 *   - same study name, study file hash and engine id (key_engine_id())
 *     in every manifest, the engine also equal to this build's;
 *   - the same N everywhere (shards of two different splits overlap);
 *   - each I once (a duplicate is refused naming both directories);
 *   - every I of 1..N present (the missing ones are named).
 * mrg_check_study() then checks the loaded study against the set: its name
 * and file hash, and each manifest's job list against the study's own slice
 * (indices and job keys).  The results themselves are verified when the
 * runner takes them (runner.h, "Seeding").
 *
 * Every refusal is one line naming the directories or shards at fault.
 * Return codes: 0 ok, < 0 MRG_E*. */
#ifndef MRG_MERGE_H
#define MRG_MERGE_H

#include <stddef.h>
#include <stdint.h>

#include "run/shard.h"
#include "study/study.h"

enum {
    MRG_OK = 0,
    MRG_EIO = -1,       /* a directory or manifest cannot be read */
    MRG_EMISMATCH = -2, /* shards of different studies, files, engines or splits */
    MRG_EMISSING = -3,  /* a shard is missing */
    MRG_EDUP = -4,      /* a shard given twice */
    MRG_ENOMEM = -5
};

/* The shards, sorted by index: m[k] is shard k + 1 of n. */
typedef struct mrg_set {
    size_t n;
    shard_manifest **m;
    const char **dirs; /* m[k]->dir, for run_options.seed_dirs */
} mrg_set;

/* Read and check the manifests of the nargs directories.  *out (the
 * caller's, mrg_set_free()) is set only on success. */
int mrg_collect(const char *const *args, int nargs, mrg_set **out, char *err, size_t errlen);

/* Check the study s against the set: s was parsed from the bytes whose
 * key_hash() is study_hash (shard_read_study()), read from study_path (the
 * manifests' study_file, or another path given by the user), which names
 * the file in the messages.  The file is not read again, so a FIFO works.
 * keys: NULL for the study's own sim jobs, else the njobs keys of the jobs
 * the runner runs instead (runner.h, run_tasks: a fit study's fits). */
int mrg_check_study(const mrg_set *set, const study *s, size_t njobs, const uint64_t *keys,
                    const char *study_path, uint64_t study_hash, char *err, size_t errlen);

/* Accepts NULL. */
void mrg_set_free(mrg_set *set);

#endif
