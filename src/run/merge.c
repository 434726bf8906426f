/* merge.c - shard sets (see merge.h). */
#include "run/merge.h"

#include "job/jobkey.h"

#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef SAC_VERSION
#define SAC_VERSION "unknown"
#endif

void mrg_set_free(mrg_set *set)
{
    if (!set)
        return;
    for (size_t i = 0; i < set->n; i++)
        shard_manifest_free(set->m[i]);
    free(set->m);
    free(set->dirs);
    free(set);
}

static int has_manifest(const char *dir)
{
    char p[4400];
    if (snprintf(p, sizeof p, "%s/manifest.txt", dir) >= (int)sizeof p)
        return 0;
    return access(p, F_OK) == 0;
}

static int name_cmp(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Append dir's manifest to the list. */
static int add_one(const char *dir, shard_manifest ***list, size_t *n, size_t *cap, char *err,
                   size_t errlen)
{
    if (*n == *cap) {
        size_t nc = *cap ? 2 * *cap : 16;
        shard_manifest **p = realloc(*list, nc * sizeof *p);
        if (!p) {
            snprintf(err, errlen, "out of memory");
            return MRG_ENOMEM;
        }
        *list = p;
        *cap = nc;
    }
    int rc = shard_manifest_read(dir, &(*list)[*n], err, errlen);
    if (rc == SHARD_ENOMEM)
        return MRG_ENOMEM;
    if (rc != SHARD_OK)
        return MRG_EIO;
    (*n)++;
    return MRG_OK;
}

/* A directory of shard directories: each subdirectory with a manifest. */
static int add_dir_of_shards(const char *dir, shard_manifest ***list, size_t *n, size_t *cap,
                             char *err, size_t errlen)
{
    DIR *d = opendir(dir);
    if (!d) {
        snprintf(err, errlen, "cannot read '%s': %s", dir, strerror(errno));
        return MRG_EIO;
    }
    char **names = NULL;
    size_t nn = 0, nc = 0;
    int rc = MRG_OK;
    struct dirent *e;
    while ((e = readdir(d))) {
        char p[4200];
        if (e->d_name[0] == '.' || snprintf(p, sizeof p, "%s/%s", dir, e->d_name) >= (int)sizeof p ||
            !has_manifest(p))
            continue;
        if (nn == nc) {
            size_t c2 = nc ? 2 * nc : 16;
            char **q = realloc(names, c2 * sizeof *q);
            if (!q) {
                rc = MRG_ENOMEM;
                goto out;
            }
            names = q;
            nc = c2;
        }
        if (!(names[nn] = strdup(p))) {
            rc = MRG_ENOMEM;
            goto out;
        }
        nn++;
    }
    if (nn == 0) {
        snprintf(err, errlen, "%s: not a shard directory (no manifest.txt) and holds none", dir);
        rc = MRG_EIO;
        goto out;
    }
    qsort(names, nn, sizeof *names, name_cmp);
    for (size_t i = 0; i < nn && rc == MRG_OK; i++)
        rc = add_one(names[i], list, n, cap, err, errlen);
out:
    if (rc == MRG_ENOMEM)
        snprintf(err, errlen, "out of memory");
    for (size_t i = 0; i < nn; i++)
        free(names[i]);
    free(names);
    closedir(d);
    return rc;
}

static int by_index(const void *a, const void *b)
{
    const shard_manifest *x = *(shard_manifest *const *)a, *y = *(shard_manifest *const *)b;
    return (x->spec.index > y->spec.index) - (x->spec.index < y->spec.index);
}

int mrg_collect(const char *const *args, int nargs, mrg_set **out, char *err, size_t errlen)
{
    shard_manifest **list = NULL;
    size_t n = 0, cap = 0;
    int rc = MRG_OK;
    mrg_set *set = NULL;
    *out = NULL;
    for (int i = 0; i < nargs && rc == MRG_OK; i++) {
        struct stat st;
        if (stat(args[i], &st) != 0 || !S_ISDIR(st.st_mode)) {
            snprintf(err, errlen, "'%s' is not a directory", args[i]);
            rc = MRG_EIO;
        } else if (has_manifest(args[i])) {
            rc = add_one(args[i], &list, &n, &cap, err, errlen);
        } else {
            rc = add_dir_of_shards(args[i], &list, &n, &cap, err, errlen);
        }
    }
    if (rc != MRG_OK)
        goto fail;
    if (n == 0) {
        snprintf(err, errlen, "no shard directories given");
        rc = MRG_EMISSING;
        goto fail;
    }
    const shard_manifest *a = list[0];
    for (size_t i = 0; i < n; i++) {
        const shard_manifest *b = list[i];
        rc = MRG_EMISMATCH;
        if (strcmp(b->engine, key_engine_id()) != 0) {
            snprintf(err, errlen, "%s: run by engine version %s, this is %s: run it again", b->dir,
                     b->engine, key_engine_id());
            goto fail;
        }
        if (strcmp(a->study, b->study) != 0) {
            snprintf(err, errlen, "%s and %s: shards of different studies (%s, %s)", a->dir, b->dir,
                     a->study, b->study);
            goto fail;
        }
        if (a->study_hash != b->study_hash) {
            snprintf(err, errlen,
                     "%s and %s: shards of different versions of the study file %s (it changed "
                     "between the runs)",
                     a->dir, b->dir, b->study_file);
            goto fail;
        }
        if (a->spec.count != b->spec.count || a->njobs_total != b->njobs_total) {
            snprintf(err, errlen,
                     "%s (shard %d of %d) and %s (shard %d of %d): shards of different splits "
                     "overlap; merge the shards of one --shard I/N split",
                     a->dir, a->spec.index, a->spec.count, b->dir, b->spec.index, b->spec.count);
            goto fail;
        }
    }
    qsort(list, n, sizeof *list, by_index);
    for (size_t i = 1; i < n; i++)
        if (list[i]->spec.index == list[i - 1]->spec.index) {
            snprintf(err, errlen, "shard %d of %d given twice: %s and %s", list[i]->spec.index,
                     list[i]->spec.count, list[i - 1]->dir, list[i]->dir);
            rc = MRG_EDUP;
            goto fail;
        }
    if ((int)n != a->spec.count) {
        /* name the missing ones: "2, 5 of 6" */
        char miss[512] = "";
        size_t len = 0, k = 0, nmiss = 0;
        for (int idx = 1; idx <= a->spec.count; idx++) {
            if (k < n && list[k]->spec.index == idx) {
                k++;
                continue;
            }
            if (nmiss++ < 20 && len < sizeof miss)
                len += (size_t)snprintf(miss + len, sizeof miss - len, "%s%d", nmiss > 1 ? ", " : "",
                                        idx);
        }
        snprintf(err, errlen, "study %s: missing shard%s %s%s of %d", a->study, nmiss == 1 ? "" : "s",
                 miss, nmiss > 20 ? ", ..." : "", a->spec.count);
        rc = MRG_EMISSING;
        goto fail;
    }
    if (!(set = calloc(1, sizeof *set)) || !(set->dirs = calloc(n, sizeof *set->dirs))) {
        free(set);
        set = NULL;
        snprintf(err, errlen, "out of memory");
        rc = MRG_ENOMEM;
        goto fail;
    }
    set->n = n;
    set->m = list;
    for (size_t i = 0; i < n; i++)
        set->dirs[i] = list[i]->dir;
    *out = set;
    return MRG_OK;
fail:
    for (size_t i = 0; i < n; i++)
        shard_manifest_free(list[i]);
    free(list);
    return rc;
}

int mrg_check_study(const mrg_set *set, const study *s, size_t njobs, const uint64_t *keys,
                    const char *study_path, uint64_t study_hash, char *err, size_t errlen)
{
    if (!keys)
        njobs = s->njobs;
    const shard_manifest *a = set->m[0];
    uint64_t h = study_hash;
    if (strcmp(s->name, a->study) != 0) {
        snprintf(err, errlen, "%s is study %s, the shards are of study %s", study_path, s->name,
                 a->study);
        return MRG_EMISMATCH;
    }
    if (h != a->study_hash) {
        snprintf(err, errlen,
                 "%s has changed since the shards were run (give the file they ran with: "
                 "--study FILE)",
                 study_path);
        return MRG_EMISMATCH;
    }
    for (size_t k = 0; k < set->n; k++) {
        const shard_manifest *m = set->m[k];
        size_t want = 0;
        for (size_t i = 0; i < njobs; i++)
            want += shard_owns(&m->spec, i);
        int bad = m->njobs_total != njobs || m->n != want;
        for (size_t i = 0; !bad && i < m->n; i++)
            bad = m->job[i] >= njobs || !shard_owns(&m->spec, m->job[i]) ||
                  m->key[i] != (keys ? keys[m->job[i]] : key_job(&s->jobs[m->job[i]].cfg));
        if (bad) {
            snprintf(err, errlen, "%s: its job list does not match study %s (%s)", m->dir, s->name,
                     study_path);
            return MRG_EMISMATCH;
        }
    }
    return MRG_OK;
}
