/* fit_schema.c - the fit: section of a study file (study.h, "the fit
 * section"): the recording's file and columns, the saccades' source
 * (labels or detector options), the free and shared settings with bounds.
 *
 * Only the text is checked here (the parser links nothing of src/fit, so
 * the fuzz build of the parser stays what it was): the recording is read
 * when the study runs, before anything is written. */
#include "study/study_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A non-empty text scalar, copied. */
static int fit_text(sp_ctx *c, const ynode *y, char **out)
{
    char what[120];
    if (y->type != Y_SCALAR || sp_is_null(y) || !y->len) {
        sp_describe(y, what, sizeof what);
        return sp_fail(c, STUDY_ESCHEMA, y, "expected a text, got %s", what);
    }
    if (!(*out = sp_strdup(y->text)))
        return sp_fail_nomem(c);
    return 0;
}

/* A number > 0 (and finite). */
static int fit_positive(sp_ctx *c, const ynode *y, double *v)
{
    int rc = sp_want_number(c, y, v);
    if (rc)
        return rc;
    if (!(*v > 0) || !isfinite(*v))
        return sp_fail(c, STUDY_EVALUE, y, "must be a number > 0, got %.60s", y->text);
    return 0;
}

/* The study file's folder + rel (rel as written when absolute or when the
 * study has no folder). */
static char *fit_resolve(const char *study_path, const char *rel)
{
    const char *slash = strrchr(study_path, '/');
    if (rel[0] == '/' || !slash)
        return sp_strdup(rel);
    size_t dl = (size_t)(slash - study_path) + 1, rl = strlen(rel);
    char *p = sp_malloc(dl + rl + 1);
    if (!p)
        return NULL;
    memcpy(p, study_path, dl);
    memcpy(p + dl, rel, rl + 1);
    return p;
}

static int fit_screen(sp_ctx *c, study_fit *f, const ynode *y)
{
    static const char *const keys[] = {"width_px", "width_cm", "height_px", "distance_cm"};
    double *dst[] = {&f->width_px, &f->width_cm, &f->height_px, &f->distance_cm};
    int rc = sp_want_map(c, y, 0, " (width_px, width_cm, height_px, distance_cm)");
    if (rc || (rc = sp_check_keys(c, y, keys, 4)) != 0)
        return rc;
    for (size_t k = 0; k < 4; k++) {
        const ynode *v = sp_map_get(y, keys[k]);
        *dst[k] = NAN;
        if (v && (rc = fit_positive(c, v, dst[k])) != 0)
            return rc;
        if (!v && k != 2)
            return sp_fail(c, STUDY_ESCHEMA, y, "screen needs '%s'", keys[k]);
    }
    return 0;
}

static int fit_recording_section(sp_ctx *c, study_fit *f, const ynode *y)
{
    static const char *const keys[] = {"file",   "time",     "rate",        "time_unit",
                                       "x",      "y",        "validity",    "valid_value",
                                       "target", "unit",     "screen"};
    int rc = sp_want_map(c, y, 0, " (file, time or rate, x, ...)");
    if (rc || (rc = sp_check_keys(c, y, keys, sizeof keys / sizeof keys[0])) != 0)
        return rc;
    const ynode *v;
    if (!(v = sp_map_get(y, "file")))
        return sp_fail(c, STUDY_ESCHEMA, y, "a recording needs 'file' (the CSV, relative to the study file)");
    if ((rc = fit_text(c, v, &f->file)) != 0)
        return rc;
    if (!(f->path = fit_resolve(c->file, f->file)))
        return sp_fail_nomem(c);
    const ynode *vt = sp_map_get(y, "time"), *vr = sp_map_get(y, "rate");
    if (vt && vr)
        return sp_fail(c, STUDY_ESCHEMA, vr, "give 'time' (a column) or 'rate' (Hz), not both");
    if (!vt && !vr)
        return sp_fail(c, STUDY_ESCHEMA, y, "a recording needs 'time' (a column) or 'rate' (Hz)");
    if (vt && (rc = fit_text(c, vt, &f->time_col)) != 0)
        return rc;
    if (vr && (rc = fit_positive(c, vr, &f->rate)) != 0)
        return rc;
    if ((v = sp_map_get(y, "time_unit"))) {
        if (v->type != Y_SCALAR || (strcmp(v->text, "s") && strcmp(v->text, "ms")))
            return sp_fail(c, STUDY_EVALUE, v, "expected s or ms");
        if (vr)
            return sp_fail(c, STUDY_ESCHEMA, v, "time_unit goes with a time column, not with rate");
        f->time_ms = !strcmp(v->text, "ms");
    }
    if (!(v = sp_map_get(y, "x")))
        return sp_fail(c, STUDY_ESCHEMA, y, "a recording needs 'x' (the horizontal position column)");
    if ((rc = fit_text(c, v, &f->x_col)) != 0)
        return rc;
    if ((v = sp_map_get(y, "y")) && (rc = fit_text(c, v, &f->y_col)) != 0)
        return rc;
    if ((v = sp_map_get(y, "validity")) && (rc = fit_text(c, v, &f->valid_col)) != 0)
        return rc;
    if ((v = sp_map_get(y, "target")) && (rc = fit_text(c, v, &f->target_col)) != 0)
        return rc;
    f->valid_value = 0;
    if ((v = sp_map_get(y, "valid_value"))) {
        if ((rc = sp_want_number(c, v, &f->valid_value)) != 0)
            return rc;
        if (!isfinite(f->valid_value))
            return sp_fail(c, STUDY_EVALUE, v, "must be a finite number");
    }
    const ynode *vu = sp_map_get(y, "unit"), *vs = sp_map_get(y, "screen");
    if (vu) {
        if (vu->type != Y_SCALAR || (strcmp(vu->text, "deg") && strcmp(vu->text, "px")))
            return sp_fail(c, STUDY_EVALUE, vu, "expected deg or px");
        f->unit_px = !strcmp(vu->text, "px");
    }
    if (f->unit_px && !vs)
        return sp_fail(c, STUDY_ESCHEMA, vu, "unit px needs screen: {width_px, width_cm, distance_cm}");
    if (!f->unit_px && vs)
        return sp_fail(c, STUDY_ESCHEMA, vs, "screen goes with unit: px");
    return vs ? fit_screen(c, f, vs) : 0;
}

static int fit_labels(sp_ctx *c, study_fit *f, const ynode *y)
{
    static const char *const keys[] = {"column", "saccade"};
    int rc = sp_want_map(c, y, 0, " {column: COL, saccade: VALUE}");
    if (rc || (rc = sp_check_keys(c, y, keys, 2)) != 0)
        return rc;
    const ynode *col = sp_map_get(y, "column"), *val = sp_map_get(y, "saccade");
    if (!col || !val)
        return sp_fail(c, STUDY_ESCHEMA, y, "labels need '%s'", !col ? "column" : "saccade");
    if ((rc = fit_text(c, col, &f->label_col)) != 0 || (rc = sp_want_number(c, val, &f->label_value)))
        return rc;
    if (!isfinite(f->label_value))
        return sp_fail(c, STUDY_EVALUE, val, "must be a finite number");
    return 0;
}

static int fit_detect_section(sp_ctx *c, study_fit *f, const ynode *y)
{
    static const char *const keys[] = {"threshold",  "min_duration",  "min_amplitude", "merge_gap",
                                       "half_width", "margin_before", "margin_after"};
    double *dst[] = {&f->threshold,  &f->min_duration,  &f->min_amplitude, &f->merge_gap,
                     &f->half_width, &f->margin_before, &f->margin_after};
    int rc = sp_want_map(c, y, 1, " of detector options");
    if (rc)
        return rc > 0 ? 0 : rc;
    if ((rc = sp_check_keys(c, y, keys, 7)) != 0)
        return rc;
    for (size_t k = 0; k < 7; k++) {
        const ynode *v = sp_map_get(y, keys[k]);
        if (v && (rc = fit_positive(c, v, dst[k])) != 0)
            return rc;
    }
    return 0;
}

/* Can key be fitted?  shared: params.* only. */
static int fit_key_ok(sp_ctx *c, const ynode *k, int shared)
{
    if (!sim_path_valid(k->text)) {
        size_t n;
        const char *const *paths = sim_paths(&n);
        return sp_unknown_key(c, k, paths, n, "setting");
    }
    if (shared && strncmp(k->text, "params.", 7))
        return sp_fail(c, STUDY_EVALUE, k, "'%s': only params.* settings can be shared", k->text);
    if (strncmp(k->text, "params.", 7) &&
        (strncmp(k->text, "input.", 6) || !strcmp(k->text, "input.initial") ||
         !strcmp(k->text, "input.start")))
        return sp_fail(c, STUDY_EVALUE, k,
                       "'%s' cannot be fitted (only input.* levels, times and heights, and params.*)",
                       k->text);
    return 0;
}

/* A bound of key: a number the setting accepts (input.pulse_ag up to 5). */
static int fit_bound(sp_ctx *c, const char *key, const ynode *y, double *v)
{
    char msg[256];
    int rc = sp_want_number(c, y, v);
    if (rc)
        return rc;
    if (!isfinite(*v))
        return sp_fail(c, STUDY_EVALUE, y, "a bound must be finite");
    if (!strcmp(key, "input.pulse_ag") && *v > 1 && *v <= 5)
        return 0; /* above 1: the study's permission (fit.h) */
    sim_config tmp = c->s->base;
    if (sim_set_number(&tmp, key, *v, msg, sizeof msg) != SIM_OK)
        return sp_fail(c, STUDY_EVALUE, y, "bound %.60s: %s", y->text, msg);
    return 0;
}

/* free: or shared: into *out (a list of keys only for shared). */
static int fit_params(sp_ctx *c, const ynode *y, int shared, study_fit_param **out, size_t *n)
{
    char what[120];
    int rc;
    if (y->type == Y_SEQ && shared) {
        if (!y->n)
            return sp_fail(c, STUDY_ESCHEMA, y, "empty list: name at least one setting");
        if (!(*out = sp_calloc(y->n, sizeof **out)))
            return sp_fail_nomem(c);
        *n = y->n;
        for (size_t i = 0; i < y->n; i++) {
            const ynode *k = y->kid[i];
            if (k->type != Y_SCALAR || sp_is_null(k)) {
                sp_describe(k, what, sizeof what);
                return sp_fail(c, STUDY_ESCHEMA, k, "expected a setting, got %s", what);
            }
            if ((rc = fit_key_ok(c, k, shared)) != 0)
                return rc;
            (*out)[i] = (study_fit_param){sp_strdup(k->text), NAN, NAN, k->line, k->col};
            if (!(*out)[i].key)
                return sp_fail_nomem(c);
        }
        return 0;
    }
    if ((rc = sp_want_map(c, y, 0, shared ? " or a list of settings" : " {KEY: [LO, HI] | null}")))
        return rc;
    if (!y->n)
        return sp_fail(c, STUDY_ESCHEMA, y, "empty: name at least one setting");
    if (!(*out = sp_calloc(y->n, sizeof **out)))
        return sp_fail_nomem(c);
    *n = y->n;
    for (size_t i = 0; i < y->n; i++) {
        const ynode *k = y->kid[2 * i], *v = y->kid[2 * i + 1];
        study_fit_param *p = &(*out)[i];
        if ((rc = fit_key_ok(c, k, shared)) != 0)
            return rc;
        *p = (study_fit_param){sp_strdup(k->text), NAN, NAN, k->line, k->col};
        if (!p->key)
            return sp_fail_nomem(c);
        if (sp_is_null(v))
            continue;
        if (v->type != Y_SEQ || v->n != 2) {
            sp_describe(v, what, sizeof what);
            return sp_fail(c, STUDY_ESCHEMA, v, "expected bounds [LO, HI] or null, got %s", what);
        }
        if ((rc = fit_bound(c, p->key, v->kid[0], &p->lo)) ||
            (rc = fit_bound(c, p->key, v->kid[1], &p->hi)))
            return rc;
        if (!(p->lo < p->hi))
            return sp_fail(c, STUDY_EVALUE, v, "bounds [%g, %g]: lo must be < hi", p->lo, p->hi);
    }
    return 0;
}

int sp_parse_fit(sp_ctx *c, const ynode *y)
{
    static const char *const keys[] = {"recording", "labels", "detect", "free", "shared",
                                       "max_iter"};
    int rc = sp_want_map(c, y, 0, " (recording, labels, free, ...)");
    if (rc || (rc = sp_check_keys(c, y, keys, sizeof keys / sizeof keys[0])) != 0)
        return rc;
    study_fit *f = sp_calloc(1, sizeof *f);
    if (!f)
        return sp_fail_nomem(c);
    c->s->fit = f;
    f->line = y->line;
    f->col = y->col;
    f->threshold = f->min_duration = f->min_amplitude = f->merge_gap = NAN;
    f->half_width = f->margin_before = f->margin_after = NAN;
    f->width_px = f->width_cm = f->height_px = f->distance_cm = NAN;
    const ynode *v;
    if (!(v = sp_map_get(y, "recording")))
        return sp_fail(c, STUDY_ESCHEMA, y, "a fit needs 'recording'");
    if ((rc = fit_recording_section(c, f, v)) != 0)
        return rc;
    if ((v = sp_map_get(y, "labels")) && (rc = fit_labels(c, f, v)) != 0)
        return rc;
    if ((v = sp_map_get(y, "detect")) && (rc = fit_detect_section(c, f, v)) != 0)
        return rc;
    if ((v = sp_map_get(y, "free")) && (rc = fit_params(c, v, 0, &f->free, &f->nfree)) != 0)
        return rc;
    if ((v = sp_map_get(y, "shared")) && (rc = fit_params(c, v, 1, &f->shared, &f->nshared)))
        return rc;
    if ((v = sp_map_get(y, "max_iter"))) {
        if ((rc = sp_want_count(c, v, &f->max_iter)) != 0)
            return rc;
        if (f->max_iter > 100000)
            return sp_fail(c, STUDY_EVALUE, v, "must be at most 100000");
    }
    /* each key once over free and shared */
    for (size_t i = 0; i < f->nfree + f->nshared; i++)
        for (size_t j = 0; j < i; j++) {
            const study_fit_param *a = i < f->nfree ? &f->free[i] : &f->shared[i - f->nfree];
            const study_fit_param *b = j < f->nfree ? &f->free[j] : &f->shared[j - f->nfree];
            if (!strcmp(a->key, b->key))
                return sp_fail_at(c, STUDY_ESCHEMA, a->line, a->col, a->key,
                                  "fitted twice (first at %d:%d)", b->line, b->col);
        }
    if (f->nfree + f->nshared > 16)
        return sp_fail(c, STUDY_ELIMIT, y, "at most 16 fitted settings, got %zu",
                       f->nfree + f->nshared);
    return 0;
}

void sp_fit_free(study_fit *f)
{
    if (!f)
        return;
    free(f->file);
    free(f->path);
    free(f->time_col);
    free(f->x_col);
    free(f->y_col);
    free(f->valid_col);
    free(f->target_col);
    free(f->label_col);
    for (size_t i = 0; f->free && i < f->nfree; i++)
        free(f->free[i].key);
    for (size_t i = 0; f->shared && i < f->nshared; i++)
        free(f->shared[i].key);
    free(f->free);
    free(f->shared);
    free(f);
}
