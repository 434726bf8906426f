/* study.c - the study module's entry points: load a study from a file or
 * from memory, free it, list a directory of studies.
 *
 * A load is: the tree (tree.c), the schema walk (schema.c), the sweep's
 * expansion (sweep.c), all over one sp_ctx; the study is built with checked
 * allocations so that any failure frees it through study_free(). */
#include "study/study_impl.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int load_text(const char *name, const char *text, size_t len, int force, int count_only,
                     study **out, char *err, size_t errlen)
{
    sp_ctx c;
    ynode *root = NULL;
    int rc;

    memset(&c, 0, sizeof c);
    c.file = name ? name : "(study)";
    c.err = err;
    c.errlen = err ? errlen : 0;
    c.force = force;
    c.count_only = count_only;
    c.last_line = c.last_col = 1;
    if (err && errlen)
        err[0] = '\0';
    if (out)
        *out = NULL;
    if (!out || (!text && len))
        return sp_fail_at(&c, STUDY_EIO, 0, 0, NULL, "no study given");
    if (len > (size_t)STUDY_MAX_FILE_BYTES)
        return sp_fail_at(&c, STUDY_ELIMIT, 0, 0, NULL, "larger than %ld bytes", STUDY_MAX_FILE_BYTES);

    c.s = sp_calloc(1, sizeof *c.s);
    if (!c.s) {
        rc = sp_fail_nomem(&c);
        goto done;
    }
    if (!(c.s->path = sp_strdup(c.file))) {
        rc = sp_fail_nomem(&c);
        goto done;
    }
    if ((rc = sp_tree_build(&c, text, len, &root)) != 0)
        goto done;
    rc = sp_parse_root(&c, root);
done:
    sp_arena_free(&c.ar);
    if (c.vat)
        for (size_t k = 0; k < c.naxcap; k++)
            free(c.vat[k]);
    free(c.vat);
    free(c.axkey);
    if (rc) {
        study_free(c.s);
        return rc;
    }
    *out = c.s;
    return 0;
}

int study_load_string(const char *name, const char *text, size_t len, int force, study **out,
                      char *err, size_t errlen)
{
    return load_text(name, text, len, force, 0, out, err, errlen);
}

int study_read_file(const char *path, char **text, size_t *len, char *err, size_t errlen)
{
    char *buf = NULL;
    size_t n = 0, cap = 0;
    int rc = 0;
    *text = NULL;
    *len = 0;
    if (!path) {
        study_errorf(err, errlen, "(study)", 0, 0, NULL, "no file given");
        return STUDY_EIO;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        study_errorf(err, errlen, path, 0, 0, NULL, "cannot read: %s", strerror(errno));
        return STUDY_EIO;
    }
    /* one pass to the end (a FIFO cannot be read twice), one byte of room
     * beyond the limit to tell a file of exactly the limit from a larger one */
    for (;;) {
        if (n == cap) {
            if (cap > (size_t)STUDY_MAX_FILE_BYTES) {
                study_errorf(err, errlen, path, 0, 0, NULL, "larger than %ld bytes",
                             STUDY_MAX_FILE_BYTES);
                rc = STUDY_ELIMIT;
                goto done;
            }
            size_t ncap = cap ? 2 * cap : 8192;
            if (ncap > (size_t)STUDY_MAX_FILE_BYTES)
                ncap = (size_t)STUDY_MAX_FILE_BYTES + 1;
            char *nb = sp_realloc(buf, ncap + 1);
            if (!nb) {
                study_errorf(err, errlen, path, 0, 0, NULL, "out of memory");
                rc = STUDY_ENOMEM;
                goto done;
            }
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        study_errorf(err, errlen, path, 0, 0, NULL, "cannot read: %s", strerror(errno));
        rc = STUDY_EIO;
        goto done;
    }
    buf[n] = '\0';
done:
    fclose(f);
    if (rc) {
        free(buf);
        return rc;
    }
    *text = buf;
    *len = n;
    return 0;
}

int study_load(const char *path, int force, study **out, char *err, size_t errlen)
{
    char *text;
    size_t len;
    if (out)
        *out = NULL;
    int rc = study_read_file(path, &text, &len, err, errlen);
    if (rc)
        return rc;
    rc = load_text(path, text, len, force, 0, out, err, errlen);
    free(text);
    return rc;
}

static void opt_free(study_opt *o)
{
    free(o->key);
    free(o->path);
    free(o->text);
    for (size_t i = 0; i < o->n; i++)
        opt_free(&o->items[i]);
    free(o->items);
}

void study_free(study *s)
{
    if (!s)
        return;
    free(s->name);
    free(s->title);
    free(s->description);
    free(s->notes);
    free(s->path);
    if (s->axes)
        for (size_t k = 0; k < s->nswept; k++) {
            free(s->axes[k].path);
            free(s->axes[k].value);
            if (s->axes[k].text && s->axes[k].n)
                free(s->axes[k].text[0]); /* the block of all the texts */
            free(s->axes[k].text);
        }
    free(s->axes);
    free(s->swept_paths);
    if (s->jobs) {
        free(s->jobs[0].swept_text);
        free(s->jobs[0].swept_value);
    }
    free(s->jobs);
    if (s->figures)
        for (size_t i = 0; i < s->nfigures; i++) {
            study_figure *f = &s->figures[i];
            free(f->kind);
            free(f->name);
            free(f->title);
            for (size_t j = 0; j < f->nopts; j++)
                opt_free(&f->opts[j]);
            free(f->opts);
        }
    free(s->figures);
    sp_fit_free(s->fit);
    sp_sens_free(s->sens);
    free(s->warning);
    free(s);
}

const char *study_strerror(int code)
{
    switch (code) {
    case STUDY_OK: return "ok";
    case STUDY_EIO: return "cannot read the study file";
    case STUDY_ESYNTAX: return "YAML syntax error";
    case STUDY_ESCHEMA: return "invalid study (key, type or structure)";
    case STUDY_EVALUE: return "value out of range";
    case STUDY_ELIMIT: return "too many jobs or too large";
    case STUDY_ENOMEM: return "out of memory";
    default: return "unknown error";
    }
}

const study_opt *study_opt_find(const study_opt *items, size_t n, const char *key)
{
    for (size_t i = 0; items && key && i < n; i++)
        if (items[i].key && !strcmp(items[i].key, key))
            return &items[i];
    return NULL;
}

const study_opt *study_figure_opt(const study_figure *f, const char *key)
{
    return f ? study_opt_find(f->opts, f->nopts, key) : NULL;
}

/* ---- listing --------------------------------------------------------------- */

static int cmp_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int study_list(const char *dir, FILE *out)
{
    DIR *d = opendir(dir);
    char **names = NULL;
    size_t n = 0, cap = 0;
    int rc = 0, broken = 0;
    struct dirent *e;

    if (!d)
        return STUDY_EIO;
    while ((e = readdir(d))) {
        size_t l = strlen(e->d_name);
        if (l < 6 || e->d_name[0] == '.' || strcmp(e->d_name + l - 5, ".yaml"))
            continue;
        /* a FIFO or device would block or never end: regular files only */
        struct stat st;
        if (fstatat(dirfd(d), e->d_name, &st, 0) != 0 || !S_ISREG(st.st_mode))
            continue;
        if (n == cap) {
            size_t ncap = cap ? 2 * cap : 16;
            char **nn = sp_realloc(names, ncap * sizeof *nn);
            if (!nn) {
                rc = STUDY_ENOMEM;
                goto done;
            }
            names = nn;
            cap = ncap;
        }
        if (!(names[n] = sp_strdup(e->d_name))) {
            rc = STUDY_ENOMEM;
            goto done;
        }
        n++;
    }
    if (n)
        qsort(names, n, sizeof *names, cmp_names);
    for (size_t i = 0; i < n; i++) {
        size_t plen = strlen(dir) + strlen(names[i]) + 2;
        char *path = sp_malloc(plen);
        char err[512];
        study *s = NULL;
        if (!path) {
            rc = STUDY_ENOMEM;
            goto done;
        }
        snprintf(path, plen, "%s/%s", dir, names[i]);
        /* read once: the forced count below parses the same bytes again */
        char *text = NULL;
        size_t len = 0;
        int r = study_read_file(path, &text, &len, err, sizeof err);
        if (r == 0)
            r = load_text(path, text, len, 0, 0, &s, err, sizeof err);
        /* over max_jobs: listable all the same, it runs when forced */
        int forced = 0;
        if (r == STUDY_ELIMIT && text) {
            char err2[512];
            forced = load_text(path, text, len, 1, 1, &s, err2, sizeof err2) == 0;
        }
        if (forced)
            fprintf(out, "%-16s  %s  (%zu jobs: more than max_jobs %ld, needs force)\n", s->name,
                    s->title, s->njobs, s->max_jobs);
        else if (r == 0)
            fprintf(out, "%-16s  %s\n", s->name, s->title); /* a column for the titles */
        else {
            fprintf(out, "%-16s  error: %s\n", names[i], err);
            broken++;
        }
        study_free(s);
        free(text);
        free(path);
    }
    rc = broken;
done:
    closedir(d);
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return rc;
}
