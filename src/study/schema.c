/* schema.c - the study schema: the tree -> a study, every key, type and
 * range checked.
 *
 * The readers of single nodes (numbers, counts, booleans, texts, mappings
 * with their allowed keys) say what they expected and what they got; the
 * settings go through sim_set() so that the study accepts exactly what the
 * command line does, and are kept with their node so that a later finalize
 * error points at the line that set the value.  The sweep itself is read by
 * sweep.c; the figures' options are copied loosely typed for src/out. */
#include "study/study_impl.h"
#include "util/util.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- scalars --------------------------------------------------------------- */

int sp_is_null(const ynode *y)
{
    if (y->type != Y_SCALAR || y->quoted)
        return 0;
    return y->len == 0 || !strcmp(y->text, "~") || !strcmp(y->text, "null") ||
           !strcmp(y->text, "Null") || !strcmp(y->text, "NULL");
}

/* The one number grammar (util.h): YAML 1.2's decimal numbers. */
static int scan_number(const char *s, double *v)
{
    return ut_parse_number(s, v);
}

int sp_node_number(const ynode *y, double *v)
{
    return y->type == Y_SCALAR && !y->quoted && scan_number(y->text, v);
}

int study_opt_number(const study_opt *o, double *v)
{
    if (!o || o->type != STUDY_OPT_SCALAR || o->quoted || !o->text)
        return -1;
    return scan_number(o->text, v) ? 0 : -1;
}

/* Describe a node that is not what was wanted. */
void sp_describe(const ynode *y, char *buf, size_t len)
{
    double v;
    if (y->type != Y_SCALAR)
        snprintf(buf, len, "%s", sp_kind_name(y->type));
    else if (sp_is_null(y))
        snprintf(buf, len, "nothing");
    else if (y->quoted && scan_number(y->text, &v))
        snprintf(buf, len, "the string '%.60s' (quoted, so not a number)", y->text);
    else
        snprintf(buf, len, "'%.60s'", y->text);
}

int sp_want_number(sp_ctx *c, const ynode *y, double *v)
{
    char what[120];
    if (sp_node_number(y, v))
        return 0;
    sp_describe(y, what, sizeof what);
    return sp_fail(c, STUDY_ESCHEMA, y, "expected a number, got %s", what);
}

/* A positive integer that fits a long. */
int sp_want_count(sp_ctx *c, const ynode *y, long *out)
{
    char what[120];
    double v;
    if (y->type == Y_SCALAR && !y->quoted) {
        const char *p = y->text;
        if (*p == '+' || *p == '-')
            p++;
        int digits = *p != '\0';
        for (const char *q = p; *q; q++)
            digits &= isdigit((unsigned char)*q) != 0;
        if (digits) {
            errno = 0;
            long n = strtol(y->text, NULL, 10);
            if (errno == ERANGE || n < 1)
                return sp_fail(c, STUDY_EVALUE, y, "must be an integer >= 1, got %.60s", y->text);
            *out = n;
            return 0;
        }
        if (scan_number(y->text, &v))
            return sp_fail(c, STUDY_EVALUE, y, "must be an integer >= 1, got %.60s", y->text);
    }
    sp_describe(y, what, sizeof what);
    return sp_fail(c, STUDY_ESCHEMA, y, "expected an integer, got %s", what);
}

static int want_bool(sp_ctx *c, const ynode *y, int *out)
{
    char what[120];
    if (y->type == Y_SCALAR && !y->quoted) {
        const char *t = y->text;
        if (!strcmp(t, "true") || !strcmp(t, "True") || !strcmp(t, "TRUE")) {
            *out = 1;
            return 0;
        }
        if (!strcmp(t, "false") || !strcmp(t, "False") || !strcmp(t, "FALSE")) {
            *out = 0;
            return 0;
        }
    }
    sp_describe(y, what, sizeof what);
    return sp_fail(c, STUDY_ESCHEMA, y, "expected true or false, got %s", what);
}

int sp_want_bool(sp_ctx *c, const ynode *y, int *out)
{
    return want_bool(c, y, out);
}

/* A non-empty text scalar. */
static int want_text(sp_ctx *c, const ynode *y, const char **out)
{
    char what[120];
    if (y->type == Y_SCALAR && !sp_is_null(y) && y->len) {
        *out = y->text;
        return 0;
    }
    sp_describe(y, what, sizeof what);
    return sp_fail(c, STUDY_ESCHEMA, y, "expected a text, got %s", what);
}

/* ---- mappings ------------------------------------------------------------ */

const ynode *sp_map_get(const ynode *map, const char *key)
{
    if (!map || map->type != Y_MAP)
        return NULL;
    for (size_t i = 0; i < map->n; i++)
        if (!strcmp(map->kid[2 * i]->text, key))
            return map->kid[2 * i + 1];
    return NULL;
}

int sp_unknown_key(sp_ctx *c, const ynode *k, const char *const *names, size_t n, const char *what)
{
    char near[200];
    prm_suggest_from(k->text, names, n, near, sizeof near);
    if (*near)
        return sp_fail(c, STUDY_ESCHEMA, k, "unknown %s '%.60s' (did you mean %s?)", what, k->text, near);
    return sp_fail(c, STUDY_ESCHEMA, k, "unknown %s '%.60s'", what, k->text);
}

/* Every key of map must be one of names. */
int sp_check_keys(sp_ctx *c, const ynode *map, const char *const *names, size_t n)
{
    for (size_t i = 0; i < map->n; i++) {
        const ynode *k = map->kid[2 * i];
        size_t j = 0;
        while (j < n && strcmp(k->text, names[j]))
            j++;
        if (j == n)
            return sp_unknown_key(c, k, names, n, "key");
    }
    return 0;
}

/* A mapping, or (when allow_null) nothing: returns 1 for "absent". */
int sp_want_map(sp_ctx *c, const ynode *y, int allow_null, const char *hint)
{
    char what[120];
    if (y->type == Y_MAP)
        return 0;
    if (allow_null && sp_is_null(y))
        return 1;
    sp_describe(y, what, sizeof what);
    return sp_fail(c, STUDY_ESCHEMA, y, "expected a mapping%s, got %s", hint, what);
}

/* ---- settings -------------------------------------------------------------- */

/* The words a path admits besides numbers, or NULL. */
const char *const *sp_path_words(const char *path, size_t *n)
{
    static const char *const pw[] = {"matched"};
    static const char *const init[] = {"thesis", "equilibrium"};
    static const char *const flag[] = {"true", "false"};
    int model;
    const char *key = sim_param_key(path, &model);
    if (key && prm_switch_find(key) >= 0) {
        *n = 2;
        return flag;
    }
    if (!strcmp(path, "input.pulse_width")) {
        *n = 1;
        return pw;
    }
    if (!strcmp(path, "input.initial")) {
        *n = 2;
        return init;
    }
    *n = 0;
    return NULL;
}

/* Set path in cfg from node y: a number, or a word the path admits.  On
 * success *word tells whether a word was used. */
int sp_set_from_node(sp_ctx *c, sim_config *cfg, const char *path, const ynode *y, int *word)
{
    char msg[256], what[120];
    double v;
    size_t nw;
    const char *const *words = sp_path_words(path, &nw);
    *word = 0;
    if (sp_node_number(y, &v)) {
        if (sim_set_number(cfg, path, v, msg, sizeof msg) != SIM_OK)
            return sp_fail(c, STUDY_EVALUE, y, "%s", msg);
        return 0;
    }
    int is_word = 0;
    for (size_t i = 0; words && i < nw; i++)
        is_word |= y->type == Y_SCALAR && y->text && !strcmp(y->text, words[i]);
    /* a quoted scalar passes as text only when it is one of the path's words:
     * a quoted "0.025" stays a string, as everywhere else, and is refused */
    if (words && y->type == Y_SCALAR && !sp_is_null(y) && (is_word || !y->quoted)) {
        if (sim_set(cfg, path, y->text, msg, sizeof msg) != SIM_OK)
            return sp_fail(c, STUDY_EVALUE, y, "%s", msg);
        *word = 1;
        return 0;
    }
    sp_describe(y, what, sizeof what);
    if (!strcmp(path, "input.initial"))
        return sp_fail(c, STUDY_ESCHEMA, y, "expected 'thesis' or 'equilibrium', got %s", what);
    if (words && !strcmp(words[0], "true"))
        return sp_fail(c, STUDY_ESCHEMA, y, "expected true or false, got %s", what);
    if (words)
        return sp_fail(c, STUDY_ESCHEMA, y, "expected a number or 'matched', got %s", what);
    return sp_fail(c, STUDY_ESCHEMA, y, "expected a number, got %s", what);
}

static int set_base(sp_ctx *c, const char *path, const ynode *y)
{
    int word;
    int rc = sp_set_from_node(c, &c->s->base, path, y, &word);
    if (rc)
        return rc;
    if (c->nbase < MAX_BASE) {
        c->base[c->nbase].path = path;
        c->base[c->nbase].at = y;
        c->nbase++;
    }
    return 0;
}

/* A section {KEY: value} whose keys map to "PREFIX.KEY" paths. */
static int parse_section(sp_ctx *c, const ynode *y, const char *prefix, const char *const *keys,
                         size_t nkeys)
{
    char hint[64];
    snprintf(hint, sizeof hint, " of %s settings", prefix);
    int rc = sp_want_map(c, y, 1, hint);
    if (rc)
        return rc > 0 ? 0 : rc;
    if ((rc = sp_check_keys(c, y, keys, nkeys)) != 0)
        return rc;
    for (size_t i = 0; i < y->n; i++) {
        const ynode *k = y->kid[2 * i];
        char path[96];
        snprintf(path, sizeof path, "%s.%s", prefix, k->text);
        /* kept for error attribution: the arena copy outlives this frame */
        const char *p = sp_arena_strndup(&c->ar, path, strlen(path));
        if (!p)
            return sp_fail_nomem(c);
        if ((rc = set_base(c, p, y->kid[2 * i + 1])) != 0)
            return rc;
    }
    return 0;
}

/* A section whose keys are the sim_set() paths "PREFIX.KEY" (time, solver,
 * input): the same settings as a sweep or the command line's --set. */
static int parse_settings(sp_ctx *c, const ynode *y, const char *prefix)
{
    size_t n, nk = 0, pl = strlen(prefix);
    const char *const *paths = sim_paths(&n);
    const char **keys = sp_calloc(n, sizeof *keys);
    if (!keys)
        return sp_fail_nomem(c);
    for (size_t i = 0; i < n; i++)
        if (!strncmp(paths[i], prefix, pl) && paths[i][pl] == '.')
            keys[nk++] = paths[i] + pl + 1;
    int rc = parse_section(c, y, prefix, keys, nk);
    free(keys);
    return rc;
}

static int parse_params(sp_ctx *c, const ynode *y)
{
    size_t nt, ns;
    const prm_info *t = prm_table(&nt);
    const char *const *sw = prm_switches(&ns);
    size_t np = nt + ns;
    int rc = sp_want_map(c, y, 1, " of parameters");
    if (rc)
        return rc > 0 ? 0 : rc;
    /* the valid keys: every parameter and switch, then every model's section */
    const char **names = sp_calloc(np + SIM_NMODELS, sizeof *names);
    if (!names)
        return sp_fail_nomem(c);
    for (size_t i = 0; i < np; i++)
        names[i] = i < nt ? t[i].key : sw[i - nt];
    for (int m = 0; m < SIM_NMODELS; m++)
        names[np + (size_t)m] = sim_model_names[m];
    if ((rc = sp_check_keys(c, y, names, np + SIM_NMODELS)) != 0)
        goto done;
    /* both-model keys first, then the per-model sections, whatever the file's
     * order: the more specific setting wins */
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < y->n; i++) {
            const ynode *k = y->kid[2 * i], *v = y->kid[2 * i + 1];
            int model = sim_model_find(k->text);
            if ((model >= 0) != pass)
                continue;
            char path[96];
            snprintf(path, sizeof path, "params.%s", k->text);
            if (model >= 0) {
                rc = parse_section(c, v, path, names, np);
            } else {
                /* kept for error attribution: the arena copy outlives this frame */
                const char *p = sp_arena_strndup(&c->ar, path, strlen(path));
                rc = p ? set_base(c, p, v) : sp_fail_nomem(c);
            }
            if (rc)
                goto done;
        }
    }
done:
    free(names);
    return rc;
}

/* ---- top-level scalars ----------------------------------------------------- */

static int parse_name(sp_ctx *c, const ynode *y)
{
    const char *t;
    int rc = want_text(c, y, &t);
    if (rc)
        return rc;
    if (y->len > MAX_NAME)
        return sp_fail(c, STUDY_EVALUE, y, "longer than %d characters", MAX_NAME);
    for (const char *p = t; *p; p++) {
        int ok = (*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || (*p == '-' && p != t);
        if (!ok)
            return sp_fail(c, STUDY_EVALUE, y,
                           "'%.60s' is not a valid name: use a-z, 0-9 and '-' (not first), it names out/NAME/",
                        t);
    }
    c->s->name = sp_strdup(t);
    return c->s->name ? 0 : sp_fail_nomem(c);
}

static int parse_title(sp_ctx *c, const ynode *y)
{
    const char *t;
    int rc = want_text(c, y, &t);
    if (rc)
        return rc;
    if (y->len > MAX_TITLE)
        return sp_fail(c, STUDY_EVALUE, y, "longer than %d bytes", MAX_TITLE);
    for (const char *p = t; *p; p++)
        if ((unsigned char)*p < 0x20 || *p == 0x7f)
            return sp_fail(c, STUDY_EVALUE, y, "must be one line of text (no control characters)");
    c->s->title = sp_strdup(t);
    return c->s->title ? 0 : sp_fail_nomem(c);
}

/* An optional free text: 0 when y is one, 1 when it is null (absent). */
static int optional_text(sp_ctx *c, const ynode *y, const char *hint)
{
    char what[120];
    if (sp_is_null(y))
        return 1;
    if (y->type == Y_SCALAR)
        return 0;
    sp_describe(y, what, sizeof what);
    return sp_fail(c, STUDY_ESCHEMA, y, "expected a text%s, got %s", hint, what);
}

static int parse_description(sp_ctx *c, const ynode *y)
{
    int rc = optional_text(c, y, "");
    if (rc)
        return rc > 0 ? 0 : rc;
    c->s->description = sp_strdup(y->text);
    return c->s->description ? 0 : sp_fail_nomem(c);
}

/* Notes are paragraphs for the report: any text but control characters
 * other than tabs and line breaks, at most STUDY_MAX_NOTES_BYTES. */
static int parse_notes(sp_ctx *c, const ynode *y)
{
    int rc = optional_text(c, y, " (paragraphs, a blank line between)");
    if (rc)
        return rc > 0 ? 0 : rc;
    if (y->len > (size_t)STUDY_MAX_NOTES_BYTES)
        return sp_fail(c, STUDY_EVALUE, y, "%zu bytes of notes: at most %ld (%ld KiB) are allowed",
                       y->len, STUDY_MAX_NOTES_BYTES, STUDY_MAX_NOTES_BYTES >> 10);
    for (size_t i = 0; i < y->len; i++) {
        unsigned char b = (unsigned char)y->text[i];
        if ((b < 0x20 && b != '\n' && b != '\t') || b == 0x7f)
            return sp_fail(c, STUDY_EVALUE, y,
                           "control character U+%04X in the notes (only tabs and line breaks are allowed)",
                           b);
    }
    c->s->notes = sp_strdup(y->text);
    return c->s->notes ? 0 : sp_fail_nomem(c);
}

static int parse_models(sp_ctx *c, const ynode *y)
{
    char what[120], all[160];
    unsigned mask = 0;
    if (y->type != Y_SEQ) {
        size_t used = 0;
        for (int m = 0; m < SIM_NMODELS && used < sizeof all; m++) {
            int n = snprintf(all + used, sizeof all - used, "%s%s", m ? ", " : "", sim_model_names[m]);
            used += n > 0 ? (size_t)n : 0;
        }
        sp_describe(y, what, sizeof what);
        return sp_fail(c, STUDY_ESCHEMA, y, "expected a list of models (%s), got %s", all, what);
    }
    if (!y->n)
        return sp_fail(c, STUDY_ESCHEMA, y, "empty list: name at least one model");
    for (size_t i = 0; i < y->n; i++) {
        const ynode *e = y->kid[i];
        int model = e->type == Y_SCALAR ? sim_model_find(e->text) : -1;
        if (model < 0) {
            if (e->type == Y_SCALAR && !sp_is_null(e))
                return sp_unknown_key(c, e, sim_model_names, SIM_NMODELS, "model");
            sp_describe(e, what, sizeof what);
            return sp_fail(c, STUDY_ESCHEMA, e, "expected a model name, got %s", what);
        }
        if (mask & SIM_MASK(model))
            return sp_fail(c, STUDY_ESCHEMA, e, "model '%s' listed twice", sim_model_names[model]);
        mask |= SIM_MASK(model);
    }
    c->s->models = mask;
    return 0;
}

/* ---- outputs ----------------------------------------------------------------- */

static int copy_opt(sp_ctx *c, const ynode *key, const ynode *y, study_opt *o)
{
    o->line = y->line;
    o->col = y->col;
    o->path = sp_strdup(y->path);
    if (!o->path)
        return sp_fail_nomem(c);
    if (key && !(o->key = sp_strdup(key->text)))
        return sp_fail_nomem(c);
    if (y->type == Y_SCALAR) {
        o->type = STUDY_OPT_SCALAR;
        o->quoted = y->quoted;
        o->text = sp_strdup(y->text);
        return o->text ? 0 : sp_fail_nomem(c);
    }
    o->type = y->type == Y_SEQ ? STUDY_OPT_LIST : STUDY_OPT_MAP;
    if (!y->n)
        return 0;
    o->items = sp_calloc(y->n, sizeof *o->items);
    if (!o->items)
        return sp_fail_nomem(c);
    o->n = y->n;
    for (size_t i = 0; i < y->n; i++) {
        int rc = y->type == Y_SEQ ? copy_opt(c, NULL, y->kid[i], &o->items[i])
                                  : copy_opt(c, y->kid[2 * i], y->kid[2 * i + 1], &o->items[i]);
        if (rc)
            return rc;
    }
    return 0;
}

/* Figure idx from y; names holds the names of the figures before it. */
static int parse_figure(sp_ctx *c, const ynode *y, size_t idx, sp_keyset *names)
{
    study *s = c->s;
    study_figure *f = &s->figures[idx];
    const char *t;
    int rc = sp_want_map(c, y, 0, " describing a figure (kind, name, ...)");
    if (rc)
        return rc;
    f->line = y->line;
    f->col = y->col;
    const ynode *yk = sp_map_get(y, "kind"), *yn = sp_map_get(y, "name"), *yt = sp_map_get(y, "title");
    if (!yk || !yn)
        return sp_fail(c, STUDY_ESCHEMA, y, "a figure needs '%s'", !yk ? "kind" : "name");
    if ((rc = want_text(c, yk, &t)) != 0)
        return rc;
    if (!(f->kind = sp_strdup(t)))
        return sp_fail_nomem(c);
    if ((rc = want_text(c, yn, &t)) != 0)
        return rc;
    if (yn->len > MAX_NAME)
        return sp_fail(c, STUDY_EVALUE, yn, "longer than %d characters", MAX_NAME);
    for (const char *p = t; *p; p++)
        if (!(isalnum((unsigned char)*p) || *p == '-' || *p == '_' || (*p == '.' && p != t)))
            return sp_fail(c, STUDY_EVALUE, yn,
                           "'%.60s' is not a valid figure name: use A-Z, a-z, 0-9, '-', '_' and '.' (not first)",
                        t);
    const void *first = NULL;
    if (sp_keyset_add(c, names, yn->text, yn->len, f, &first))
        return sp_fail_nomem(c);
    if (first) {
        const study_figure *g = first;
        return sp_fail(c, STUDY_ESCHEMA, yn, "figure name '%s' used twice (first at %d:%d)", t,
                       g->line, g->col);
    }
    if (!(f->name = sp_strdup(t)))
        return sp_fail_nomem(c);
    if (yt && !sp_is_null(yt)) {
        if ((rc = want_text(c, yt, &t)) != 0)
            return rc;
        if (strlen(t) > 256) /* as the study's title: a figure title is one line */
            return sp_fail(c, STUDY_ESCHEMA, yt, "a figure title is at most 256 bytes, got %zu",
                           strlen(t));
        if (!(f->title = sp_strdup(t)))
            return sp_fail_nomem(c);
    }
    size_t nopt = y->n - 2 - (yt ? 1 : 0);
    if (!nopt)
        return 0;
    f->opts = sp_calloc(nopt, sizeof *f->opts);
    if (!f->opts)
        return sp_fail_nomem(c);
    f->nopts = nopt;
    size_t j = 0;
    for (size_t i = 0; i < y->n; i++) {
        const ynode *k = y->kid[2 * i];
        if (!strcmp(k->text, "kind") || !strcmp(k->text, "name") || !strcmp(k->text, "title"))
            continue;
        if ((rc = copy_opt(c, k, y->kid[2 * i + 1], &f->opts[j++])) != 0)
            return rc;
    }
    return 0;
}

static int parse_outputs(sp_ctx *c, const ynode *y)
{
    static const char *const keys[] = {"trajectories", "figures"};
    study *s = c->s;
    int rc = sp_want_map(c, y, 1, "");
    if (rc)
        return rc > 0 ? 0 : rc;
    if ((rc = sp_check_keys(c, y, keys, 2)) != 0)
        return rc;
    const ynode *tr = sp_map_get(y, "trajectories"), *fig = sp_map_get(y, "figures");
    if (tr && (rc = want_bool(c, tr, &s->trajectories)) != 0)
        return rc;
    if (!fig)
        return 0;
    if (fig->type != Y_SEQ) {
        char what[120];
        sp_describe(fig, what, sizeof what);
        return sp_fail(c, STUDY_ESCHEMA, fig, "expected a list of figures, got %s", what);
    }
    if (!fig->n)
        return sp_fail(c, STUDY_ESCHEMA, fig, "empty list: give at least one figure or leave out 'figures'");
    s->figures = sp_calloc(fig->n, sizeof *s->figures);
    if (!s->figures)
        return sp_fail_nomem(c);
    s->nfigures = fig->n;
    sp_keyset names = {NULL};
    for (size_t i = 0; i < fig->n; i++)
        if ((rc = parse_figure(c, fig->kid[i], i, &names)) != 0)
            return rc;
    return 0;
}

/* ---- the fit section (fit_schema.c) ------------------------------------------ */

/* fit: after the base settings (its bounds are checked against them); a fit
 * replaces the sweep, so the two together are an error. */
static int parse_fit_section(sp_ctx *c, const ynode *root, const ynode *y)
{
    const ynode *sw = sp_map_get(root, "sweep");
    if (sw)
        return sp_fail(c, STUDY_ESCHEMA, sw, "a fit study has no sweep (the saccades are its jobs)");
    return sp_parse_fit(c, y);
}

/* ---- analysis (issue 13): the sensitivity analysis of a sobol or morris sweep - */

/* metrics: a non-empty list of metric names (sim_metric_table), no repeats. */
static int analysis_metrics(sp_ctx *c, const ynode *y, study_sens *se)
{
    char what[120];
    const char *names[SIM_NMETRICS];
    for (size_t i = 0; i < SIM_NMETRICS; i++)
        names[i] = sim_metric_table[i].name;
    if (y->type != Y_SEQ) {
        sp_describe(y, what, sizeof what);
        return sp_fail(c, STUDY_ESCHEMA, y, "expected a list of metrics, got %s", what);
    }
    if (!y->n)
        return sp_fail(c, STUDY_ESCHEMA, y, "empty list: name at least one metric (or leave out 'metrics' for all)");
    if (y->n > SIM_NMETRICS)
        return sp_fail(c, STUDY_ESCHEMA, y, "%zu metrics: there are only %d", y->n, SIM_NMETRICS);
    se->nmetrics = 0;
    for (size_t i = 0; i < y->n; i++) {
        const ynode *e = y->kid[i];
        int m = e->type == Y_SCALAR ? sim_metric_find(e->text) : -1;
        if (m < 0) {
            if (e->type == Y_SCALAR && !sp_is_null(e))
                return sp_unknown_key(c, e, names, SIM_NMETRICS, "metric");
            sp_describe(e, what, sizeof what);
            return sp_fail(c, STUDY_ESCHEMA, e, "expected a metric name, got %s", what);
        }
        for (size_t j = 0; j < se->nmetrics; j++)
            if (se->metric[j] == m)
                return sp_fail(c, STUDY_ESCHEMA, e, "metric '%s' listed twice", e->text);
        se->metric[se->nmetrics++] = m;
    }
    return 0;
}

int sp_parse_analysis(sp_ctx *c, const ynode *y)
{
    static const char *const keys[] = {"metrics", "bootstrap", "confidence", "drop_failed"};
    study_sens *se = c->s->sens;
    const ynode *v;
    int rc = sp_want_map(c, y, 1, " (metrics, bootstrap, confidence, drop_failed)");
    if (rc)
        return rc > 0 ? 0 : rc;
    if (!se)
        return sp_fail(c, STUDY_ESCHEMA, y,
                       "an analysis needs a sensitivity design: sweep: sobol: or sweep: morris:");
    if ((rc = sp_check_keys(c, y, keys, 4)) != 0)
        return rc;
    if ((v = sp_map_get(y, "metrics")) && (rc = analysis_metrics(c, v, se)) != 0)
        return rc;
    if ((v = sp_map_get(y, "bootstrap"))) {
        long n = 0;
        /* 0 is allowed: no intervals */
        if (!(v->type == Y_SCALAR && !v->quoted && !strcmp(v->text, "0")) &&
            (rc = sp_want_count(c, v, &n)) != 0)
            return rc;
        if (n > 1000000L)
            return sp_fail(c, STUDY_EVALUE, v, "at most 1000000 resamples, got %ld", n);
        se->opts.bootstrap = (size_t)n;
    }
    if ((v = sp_map_get(y, "confidence"))) {
        if ((rc = sp_want_number(c, v, &se->opts.confidence)) != 0)
            return rc;
        if (!(se->opts.confidence > 0 && se->opts.confidence < 1))
            return sp_fail(c, STUDY_EVALUE, v, "must be in (0, 1), e.g. 0.95, got %s", v->text);
    }
    if ((v = sp_map_get(y, "drop_failed")) && (rc = want_bool(c, v, &se->opts.drop_failed)) != 0)
        return rc;
    return 0;
}

/* ---- the whole study ------------------------------------------------------- */

int sp_parse_root(sp_ctx *c, const ynode *root)
{
    static const char *const keys[] = {"name",   "title",    "description", "models",
                                       "time",   "solver",   "params",      "input",
                                       "sweep",  "max_jobs", "outputs",     "notes",
                                       "fit", "analysis"};
    study *s = c->s;
    const ynode *y;
    int rc;

    if (root->type != Y_MAP) {
        char what[120];
        sp_describe(root, what, sizeof what);
        return sp_fail_at(c, STUDY_ESCHEMA, root->line, root->col, NULL,
                          "a study file must be a mapping (name: ..., title: ...), got %s", what);
    }
    if ((rc = sp_check_keys(c, root, keys, sizeof keys / sizeof keys[0])) != 0)
        return rc;
    /* who the study is: name and title first, they name it in every message */
    if (!(y = sp_map_get(root, "name")))
        return sp_fail_at(c, STUDY_ESCHEMA, root->line, root->col, "name", "missing (required)");
    if ((rc = parse_name(c, y)) != 0)
        return rc;
    if (!(y = sp_map_get(root, "title")))
        return sp_fail_at(c, STUDY_ESCHEMA, root->line, root->col, "title", "missing (required)");
    if ((rc = parse_title(c, y)) != 0)
        return rc;
    if ((y = sp_map_get(root, "description")) && (rc = parse_description(c, y)) != 0)
        return rc;
    if ((y = sp_map_get(root, "notes")) && (rc = parse_notes(c, y)) != 0)
        return rc;
    /* what it runs and how much: max_jobs bounds the sweep read below */
    s->models = 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        s->models |= SIM_MASK(m);
    if ((y = sp_map_get(root, "models")) && (rc = parse_models(c, y)) != 0)
        return rc;
    s->max_jobs = STUDY_DEFAULT_MAX_JOBS;
    if ((y = sp_map_get(root, "max_jobs"))) {
        if ((rc = sp_want_count(c, y, &s->max_jobs)) != 0)
            return rc;
        if (s->max_jobs > STUDY_JOBS_HARD_LIMIT)
            return sp_fail(c, STUDY_EVALUE, y, "must be at most %ld (the hard limit)",
                           STUDY_JOBS_HARD_LIMIT);
    }
    /* the base settings, onto the defaults: every job starts from them */
    sim_config_defaults(&s->base);
    s->base.models = s->models;
    if ((y = sp_map_get(root, "time")) && (rc = parse_settings(c, y, "time")) != 0)
        return rc;
    if ((y = sp_map_get(root, "solver")) && (rc = parse_settings(c, y, "solver")) != 0)
        return rc;
    if ((y = sp_map_get(root, "params")) && (rc = parse_params(c, y)) != 0)
        return rc;
    if ((y = sp_map_get(root, "input")) && (rc = parse_settings(c, y, "input")) != 0)
        return rc;
    /* sweep values are checked one by one on a scratch copy of the base */
    c->scratch = s->base;
    if ((y = sp_map_get(root, "sweep"))) {
        c->sweep_node = y;
        if ((rc = sp_parse_sweep(c, y)) != 0)
            return rc;
    } else {
        c->sweep_node = root;
    }
    if ((y = sp_map_get(root, "analysis")) && (rc = sp_parse_analysis(c, y)) != 0)
        return rc;
    if ((y = sp_map_get(root, "outputs")) && (rc = parse_outputs(c, y)) != 0)
        return rc;
    if ((y = sp_map_get(root, "fit")) && (rc = parse_fit_section(c, root, y)) != 0)
        return rc;
    /* last, once everything is known: a job's finalize error may name any setting */
    return sp_expand(c);
}

