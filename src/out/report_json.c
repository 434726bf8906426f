/* report_json.c - study.json read through libfyaml's event parser, scalar
 * by scalar, and what a page needs from it (see report_impl.h). */
#include "out/report_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <libfyaml.h>

/* A path buffer that grows: keys of any length. */
typedef struct jpath {
    char *s;
    size_t len, cap;
} jpath;

static int jpath_put(jpath *p, size_t at, const char *sep, const char *txt, size_t n)
{
    size_t need = at + strlen(sep) + n + 1;
    if (need > p->cap) {
        size_t nc = p->cap ? p->cap : 256;
        while (nc < need)
            nc *= 2;
        char *q = realloc(p->s, nc);
        if (!q)
            return -1;
        p->s = q;
        p->cap = nc;
    }
    p->len = at;
    memcpy(p->s + p->len, sep, strlen(sep));
    p->len += strlen(sep);
    memcpy(p->s + p->len, txt, n);
    p->len += n;
    p->s[p->len] = 0;
    return 0;
}

/* A scalar's text as a C string in buf (valid until its next use); control characters other than tab and the
 * line ends become '?' (they have no place in HTML, and the runner writes
 * them as \u escapes, which the reader before libfyaml showed as '?'). */
static const char *json_text(struct fy_token *tok, jpath *buf)
{
    size_t n;
    const char *t = fy_token_get_text(tok, &n);
    if (!t || jpath_put(buf, 0, "", t, n) < 0)
        return NULL;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)t[i];
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r')
            buf->s[i] = '?';
    }
    return buf->s;
}

static void diag_sink(struct fy_diag *diag, void *user, const char *buf, size_t len)
{
    (void)diag, (void)user, (void)buf, (void)len;
}

/* One frame per open mapping or sequence. */
typedef struct jframe {
    int map;     /* 1 mapping, 0 sequence */
    int want_key; /* mapping: the next event is a key */
    long index;  /* sequence: the next element's index */
    size_t base; /* path length of the container itself */
} jframe;

enum { JSON_MAX_DEPTH = 64 };

/* See report_impl.h. */
int rep_json_walk(const char *text, rep_json_fn fn, void *user)
{
    struct fy_diag_cfg dc;
    struct fy_parse_cfg pc;
    struct fy_diag *diag = NULL;
    struct fy_parser *fyp = NULL;
    struct fy_event *ev = NULL;
    jframe st[JSON_MAX_DEPTH];
    int depth = 0, rc = -1;
    jpath p = {0}, txt = {0}; /* the path, and a scalar's text */

    /* the library must never write to stderr: a damaged study.json is said
     * once, on the page */
    fy_diag_cfg_default(&dc);
    dc.fp = NULL;
    dc.output_fn = diag_sink;
    dc.level = FYET_ERROR;
    dc.colorize = false;
    memset(&pc, 0, sizeof pc);
    pc.flags = FYPCF_QUIET | FYPCF_JSON_FORCE;
    if (!(diag = fy_diag_create(&dc)))
        goto done;
    pc.diag = diag;
    if (!(fyp = fy_parser_create(&pc)) || fy_parser_set_string(fyp, text, strlen(text)) != 0 ||
        jpath_put(&p, 0, "", "", 0) < 0)
        goto done;
    while ((ev = fy_parser_parse(fyp))) {
        enum fy_event_type ty = ev->type;
        jframe *top = depth ? &st[depth - 1] : NULL;
        int done_value = 0; /* a whole value ended with this event */
        if (ty == FYET_STREAM_START || ty == FYET_DOCUMENT_START) {
            ;
        } else if (top && top->map && top->want_key) {
            /* a key (always a string in JSON), or the end of the mapping */
            if (ty == FYET_MAPPING_END) {
                depth--;
                done_value = 1;
            } else {
                const char *key =
                    ty == FYET_SCALAR && fy_token_scalar_style(ev->scalar.value) == FYSS_DOUBLE_QUOTED
                        ? json_text(ev->scalar.value, &txt)
                        : NULL;
                if (!key || jpath_put(&p, top->base, top->base ? "." : "", key, strlen(key)) < 0)
                    goto done;
                top->want_key = 0;
            }
        } else if (top && !top->map && ty == FYET_SEQUENCE_END) {
            depth--;
            done_value = 1;
        } else {
            /* a value: name its place, then a scalar or a new container */
            if (depth + 1 > JSON_MAX_DEPTH)
                goto done;
            if (top && !top->map) {
                char ix[32];
                int n = snprintf(ix, sizeof ix, "[%ld]", top->index++);
                if (jpath_put(&p, top->base, "", ix, (size_t)n) < 0)
                    goto done;
            }
            if (ty == FYET_SCALAR) {
                struct fy_token *tok = ev->scalar.value;
                const char *s = json_text(tok, &txt);
                int r = -1;
                if (s && fy_token_scalar_style(tok) == FYSS_DOUBLE_QUOTED) {
                    r = fn(user, p.s, s, NAN, 1);
                } else if (s && fy_token_scalar_style(tok) == FYSS_PLAIN) {
                    /* JSON mode lets only numbers and the three literals through */
                    char *end;
                    double v = strtod(s, &end);
                    if (!strcmp(s, "true") || !strcmp(s, "false"))
                        r = fn(user, p.s, s, NAN, 1);
                    else if (!strcmp(s, "null"))
                        r = fn(user, p.s, "", NAN, 1);
                    else if (end != s && !*end)
                        r = fn(user, p.s, NULL, v, 0);
                }
                if (r < 0)
                    goto done;
                done_value = 1;
            } else if (ty == FYET_MAPPING_START || ty == FYET_SEQUENCE_START) {
                st[depth++] = (jframe){ty == FYET_MAPPING_START, ty == FYET_MAPPING_START, 0,
                                       p.len};
            } else {
                goto done; /* an alias, or the end before any value */
            }
        }
        fy_parser_event_free(fyp, ev);
        ev = NULL;
        if (done_value) {
            if (!depth) { /* the first value is complete */
                rc = 0;
                break;
            }
            top = &st[depth - 1];
            p.s[p.len = top->base] = 0;
            top->want_key = top->map;
        }
    }
done:
    if (ev)
        fy_parser_event_free(fyp, ev);
    if (fyp)
        fy_parser_destroy(fyp);
    if (diag)
        fy_diag_destroy(diag);
    free(p.s);
    free(txt.s);
    return rc;
}

/* ---- what a page needs (rep_info) --------------------------------------- */

void rep_info_free(rep_info *in)
{
    char **s[] = {&in->title, &in->description, &in->source, &in->version, &in->commit,
                  &in->started, &in->host, &in->notes, &in->model0};
    for (size_t i = 0; i < sizeof s / sizeof s[0]; i++) {
        free(*s[i]);
        *s[i] = NULL;
    }
    for (size_t i = 0; i < in->ninput; i++) {
        free(in->input[i].key);
        free(in->input[i].str);
    }
    free(in->input);
    in->input = NULL;
    in->ninput = 0;
}

/* Keep jobs[0].input.KEY (a scalar directly under input). */
static int add_input(rep_info *in, const char *key, const char *str, double num)
{
    jinput *q = realloc(in->input, (in->ninput + 1) * sizeof *q);
    if (!q)
        return -1;
    in->input = q;
    jinput *e = &q[in->ninput];
    *e = (jinput){strdup(key), str ? strdup(str) : NULL, num};
    if (!e->key || (str && !e->str)) {
        free(e->key);
        free(e->str);
        return -1;
    }
    in->ninput++;
    return 0;
}

static int set_str(char **dst, const char *src, size_t n)
{
    char *s = strndup(src, n);
    if (!s)
        return -1;
    free(*dst);
    *dst = s;
    return 0;
}

static int on_json(void *user, const char *path, const char *str, double num, int is_str)
{
    rep_info *in = user;
    struct { const char *key; char **dst; } strs[] = {
        {"title", &in->title}, {"description", &in->description}, {"source", &in->source},
        {"engine_version", &in->version}, {"git_commit", &in->commit},
        {"started", &in->started}, {"host", &in->host}, {"notes", &in->notes}};
    for (size_t i = 0; i < sizeof strs / sizeof strs[0]; i++)
        if (is_str && !strcmp(path, strs[i].key))
            return set_str(strs[i].dst, str, strlen(str));
    if (!strncmp(path, "jobs[0].input.", 14) && !strpbrk(path + 14, ".[") &&
        add_input(in, path + 14, is_str ? str : NULL, num) < 0)
        return -1;
    if (is_str)
        return 0;
    if (!strcmp(path, "wall_seconds")) in->wall = num;
    else if (!strcmp(path, "njobs")) in->njobs = (long)num;
    else if (!strcmp(path, "ok")) in->ok = (long)num;
    else if (!strcmp(path, "failed")) in->failed = (long)num;
    else if (!strcmp(path, "workers")) in->workers = (long)num;
    const char *tail = strrchr(path, '.');
    if (tail && !strcmp(tail, ".cpu_seconds") && isfinite(num)) {
        in->cpu += num;
        in->have_cpu = 1;
    }
    /* jobs[0].models.MODEL.params.KEY of the first model met */
    if (!strncmp(path, "jobs[0].models.", 15)) {
        const char *m = path + 15, *dot = strchr(m, '.');
        if (dot && !strncmp(dot, ".params.", 8)) {
            size_t ml = (size_t)(dot - m);
            if (!in->model0 && set_str(&in->model0, m, ml) < 0)
                return -1;
            if (strlen(in->model0) == ml && !strncmp(in->model0, m, ml) && isfinite(num)) {
                char e[256];
                if (prm_set(&in->prm, dot + 8, num, e, sizeof e) == 0)
                    in->have_params = 1;
            }
        }
    }
    return 0;
}

/* Fill in from study.json at path: 0, or -1 when the file is missing or not
 * JSON (what was read before the damage is kept, the rest stays unset). */
int rep_read_info(const char *path, rep_info *in)
{
    char *text = rep_slurp(path, NULL);
    memset(in, 0, sizeof *in);
    in->wall = NAN; /* cpu starts at 0 (memset): a sum */
    in->njobs = in->ok = in->failed = in->workers = -1;
    prm_defaults(&in->prm);
    if (!text)
        return -1;
    int rc = rep_json_walk(text, on_json, in);
    free(text);
    if (in->have_params) {
        char e[256];
        if (prm_finalize(&in->prm, e, sizeof e) < 0)
            in->have_params = 0;
    }
    return rc;
}
