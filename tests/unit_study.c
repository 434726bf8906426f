/* unit_study.c - the study parser: every error with its position and key,
 * the expansion of good files, the job limit, listing, forced allocation
 * failures and the fuzzer's regressions.  Run from the repository root
 * (make test does): the files are read from tests/studies/. */
#include "study/study.h"

#include "check.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define DIR_ "tests/studies/"

/* ---- errors ----------------------------------------------------------------- */

typedef struct bad_case {
    const char *file;
    int rc;
    const char *pos;  /* "LINE:COL" */
    const char *key;  /* NULL: a message without a key */
    const char *text; /* a part of the message */
} bad_case;

static const bad_case bad[] = {
    /* unknown keys, with the nearest names */
    {"bad-unknown-top.yaml", STUDY_ESCHEMA, "3:1", "descripton", "did you mean 'description'"},
    {"bad-unknown-param.yaml", STUDY_ESCHEMA, "5:3", "params.Bmp", "'Bpm'"},
    {"bad-unknown-model-param.yaml", STUDY_ESCHEMA, "4:22", "params.complete.Mm", "did you mean 'M'"},
    {"bad-unknown-path.yaml", STUDY_ESCHEMA, "5:5", "sweep.grid.input.amplitud",
     "did you mean 'input.amplitude'"},
    {"bad-unknown-range-key.yaml", STUDY_ESCHEMA, "5:37", "sweep.zip.params.M.step",
     "did you mean 'steps'"},
    {"bad-unknown-model.yaml", STUDY_ESCHEMA, "3:20", "models[1]", "did you mean 'reduced'"},
    {"bad-unknown-output.yaml", STUDY_ESCHEMA, "4:3", "outputs.trajectory",
     "did you mean 'trajectories'"},
    /* wrong types */
    {"bad-type-quoted-number.yaml", STUDY_ESCHEMA, "3:13", "time.end", "quoted, so not a number"},
    {"bad-type-word.yaml", STUDY_ESCHEMA, "4:6", "params.M", "expected a number, got 'heavy'"},
    {"bad-type-map-for-list.yaml", STUDY_ESCHEMA, "3:9", "models", "got a mapping"},
    {"bad-type-list-for-map.yaml", STUDY_ESCHEMA, "3:7", "time", "expected a mapping"},
    {"bad-type-scalar-sweep.yaml", STUDY_ESCHEMA, "5:22", "sweep.grid.input.amplitude",
     "expected a list of values or a range"},
    {"bad-type-bool.yaml", STUDY_ESCHEMA, "4:17", "outputs.trajectories", "expected true or false"},
    {"bad-not-mapping.yaml", STUDY_ESCHEMA, "1:1", NULL, "must be a mapping"},
    {"bad-range-initial.yaml", STUDY_ESCHEMA, "5:20", "sweep.grid.input.initial", "not a range"},
    /* empty lists and mappings, missing keys */
    {"bad-empty-list.yaml", STUDY_ESCHEMA, "5:22", "sweep.grid.input.amplitude", "empty list"},
    {"bad-empty-models.yaml", STUDY_ESCHEMA, "3:9", "models", "empty list"},
    {"bad-empty-grid.yaml", STUDY_ESCHEMA, "4:9", "sweep.grid", "empty mapping"},
    {"bad-sweep-empty.yaml", STUDY_ESCHEMA, "3:8", "sweep", "needs 'grid', 'zip', 'sobol', or 'morris'"},
    {"bad-empty-file.yaml", STUDY_ESCHEMA, "1:1", NULL, "empty study file"},
    {"bad-missing-name.yaml", STUDY_ESCHEMA, "1:1", "name", "missing"},
    {"bad-missing-title.yaml", STUDY_ESCHEMA, "1:1", "title", "missing"},
    {"bad-range-missing.yaml", STUDY_ESCHEMA, "5:15", "sweep.grid.params.M", "needs 'steps'"},
    {"bad-figure-kind.yaml", STUDY_ESCHEMA, "6:7", "outputs.figures[1]", "needs 'kind'"},
    /* zip lengths */
    {"bad-zip-lengths.yaml", STUDY_ESCHEMA, "6:17", "sweep.zip.params.Bpm",
     "zip lengths differ (5 vs 6"},
    {"bad-zip-list-lengths.yaml", STUDY_ESCHEMA, "6:15", "sweep.zip.params.M",
     "zip lengths differ (2 vs 3"},
    /* duplicates */
    {"bad-duplicate.yaml", STUDY_ESCHEMA, "6:3", "params.M", "duplicate key (first at 4:3)"},
    {"bad-duplicate-sweep.yaml", STUDY_ESCHEMA, "7:5", "sweep.zip.params.M",
     "swept twice (first at 5:5)"},
    {"bad-figure-dup.yaml", STUDY_ESCHEMA, "6:35", "outputs.figures[1].name", "used twice"},
    /* values out of range */
    {"bad-nan.yaml", STUDY_EVALUE, "4:6", "params.M", "must be a finite number, got nan"},
    {"bad-inf.yaml", STUDY_EVALUE, "4:14", "input.amplitude", "must be a finite number, got inf"},
    {"bad-sweep-inf.yaml", STUDY_EVALUE, "5:21", "sweep.grid.params.M[1]", "finite number, got -inf"},
    {"bad-negative-mass.yaml", STUDY_EVALUE, "4:6", "params.M", "must be > 0, got -0.5"},
    {"bad-a0.yaml", STUDY_EVALUE, "5:9", "params.complete.a0", "must be in [0, 1], got 1.5"},
    {"bad-pulse-zero.yaml", STUDY_EVALUE, "3:37", "input.pulse_width", "must be > 0, got 0"},
    {"bad-pulse-long.yaml", STUDY_EVALUE, "4:22", "input.pulse_width", "runs past 'time.end'"},
    {"bad-dt.yaml", STUDY_EVALUE, "5:7", "time.dt", "is larger than 'time.end'"},
    {"bad-dt-sweep.yaml", STUDY_EVALUE, "6:22", "sweep.grid.time.dt[1]",
     "job 2 of 4 (input.amplitude=10, time.dt=0.5): 'time.dt' (0.5 s) is larger"},
    {"bad-amplitude-sweep.yaml", STUDY_EVALUE, "5:37", "sweep.zip.input.amplitude.to",
     "job 4 of 4 (input.amplitude=70)"},
    {"bad-lms-lmc.yaml", STUDY_EVALUE, "4:18", "params.reduced.lms", "need lms < lmc"},
    {"bad-name.yaml", STUDY_EVALUE, "1:7", "name", "not a valid name"},
    {"bad-range-log.yaml", STUDY_EVALUE, "5:24", "sweep.grid.params.Bpm.from", "scale log needs from > 0"},
    {"bad-steps-zero.yaml", STUDY_EVALUE, "5:41", "sweep.grid.params.M.steps", "integer >= 1, got 0"},
    {"bad-steps-fraction.yaml", STUDY_EVALUE, "5:41", "sweep.grid.params.M.steps",
     "integer >= 1, got 2.5"},
    {"bad-scale.yaml", STUDY_EVALUE, "5:51", "sweep.grid.params.M.scale", "'linear' or 'log'"},
    {"bad-initial.yaml", STUDY_EVALUE, "3:18", "input.initial", "'thesis' or 'equilibrium'"},
    {"bad-pulse-word.yaml", STUDY_EVALUE, "3:22", "input.pulse_width", "or 'matched', got 'mached'"},
    {"bad-quoted-width.yaml", STUDY_ESCHEMA, "5:31", "sweep.grid.input.pulse_width[1]", "(quoted, so not a number)"},
    {"bad-figure-title.yaml", STUDY_ESCHEMA, "5:42", "outputs.figures[0].title", "at most 256 bytes, got 300"},
    /* the sensitivity designs and their analysis (issue 13) */
    {"bad-sobol-dim.yaml", STUDY_EVALUE, "7:7", "sweep.sobol.params", "21 parameters: a sobol design takes 1 to 20"},
    {"bad-sobol-n.yaml", STUDY_EVALUE, "5:8", "sweep.sobol.N", "integer >= 1, got 0"},
    {"bad-sobol-range.yaml", STUDY_EVALUE, "8:36", "sweep.sobol.params.params.Bpm.to",
     "needs from < to, got from 0.08, to 0.08"},
    {"bad-sobol-log.yaml", STUDY_EVALUE, "7:33", "sweep.sobol.params.input.width_error.from",
     "scale log needs from > 0 and to > 0"},
    {"bad-sobol-param.yaml", STUDY_ESCHEMA, "8:7", "sweep.sobol.params.params.reduced.Bpn",
     "unknown parameter 'params.reduced.Bpn' (did you mean 'params.reduced.Bpm'"},
    {"bad-sobol-with-grid.yaml", STUDY_ESCHEMA, "7:5", "sweep.sobol", "stands alone under sweep:"},
    {"bad-sobol-jobs.yaml", STUDY_ELIMIT, "6:5", "sweep.sobol", "192 jobs, more than max_jobs (100)"},
    {"bad-morris-levels.yaml", STUDY_EVALUE, "6:13", "sweep.morris.levels", "must be even"},
    {"bad-analysis-metric.yaml", STUDY_ESCHEMA, "9:28", "analysis.metrics[1]", "unknown metric 'peak_speed'"},
    {"bad-analysis-without.yaml", STUDY_ESCHEMA, "7:3", "analysis", "needs a sensitivity design"},
    {"bad-analysis-confidence.yaml", STUDY_EVALUE, "9:15", "analysis.confidence", "must be in (0, 1)"},
    /* the job limit */
    {"bad-max-jobs.yaml", STUDY_ELIMIT, "5:3", "sweep", "expands to 12 jobs, more than max_jobs (10)"},
    /* YAML syntax, as libfyaml reports it, and what we refuse of YAML */
    {"bad-syntax.yaml", STUDY_ESYNTAX, "5:1", NULL, "syntax error: flow sequence without a closing bracket"},
    {"bad-syntax-quote.yaml", STUDY_ESYNTAX, "2:9", NULL, "syntax error: double-quoted scalar"},
    {"bad-alias.yaml", STUDY_ESYNTAX, "4:10", "solver", "aliases"},
    {"bad-tag.yaml", STUDY_ESYNTAX, "3:28", "input.amplitude", "tags"},
    {"bad-two-docs.yaml", STUDY_ESYNTAX, "3:1", NULL, "a second YAML document"},
    /* found by the fuzzer: libfyaml 0.7.12 hangs on "%\xff" */
    {"fuzz-hang-directive-utf8.yaml", STUDY_ESYNTAX, "2:2", NULL, "not valid UTF-8 (byte 0x93)"},
};

static void check_message(const char *file, const char *err, const char *pos, const char *key,
                          const char *text)
{
    char prefix[256];
    snprintf(prefix, sizeof prefix, "%s:%s: ", file, pos);
    CHECK(!strncmp(err, prefix, strlen(prefix)), "%s: message '%s' should start with '%s'", file,
          err, prefix);
    if (key) {
        char k[600];
        snprintf(k, sizeof k, "%skey '%s': ", prefix, key);
        CHECK(!strncmp(err, k, strlen(k)), "%s: message '%s' should name key '%s'", file, err, key);
    }
    CHECK(strstr(err, text) != NULL, "%s: message '%s' should contain '%s'", file, err, text);
    CHECK(strchr(err, '\n') == NULL, "%s: message has a newline", file);
}

static void test_bad_files(void)
{
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char path[256], err[512];
        study *s = (study *)&s; /* must be reset to NULL */
        snprintf(path, sizeof path, DIR_ "%s", bad[i].file);
        int rc = study_load(path, 0, &s, err, sizeof err);
        CHECK(rc == bad[i].rc, "%s: rc %d (%s), expected %d: %s", bad[i].file, rc,
              study_strerror(rc), bad[i].rc, err);
        CHECK(s == NULL, "%s: no study on error", bad[i].file);
        check_message(path, err, bad[i].pos, bad[i].key, bad[i].text);
    }
}

/* Errors from text in memory. */
typedef struct inline_case {
    const char *text;
    size_t len; /* 0: strlen */
    int rc;
    const char *pos, *key, *msg;
} inline_case;

static const inline_case inl[] = {
    {"name: a\ntitle: \"x\\0y\"\n", 0, STUDY_ESCHEMA, "2:8", "title", "NUL character"},
    {"name: a\ntitle: x\0\n", 17, STUDY_ESYNTAX, "2:9", NULL, "U+0000 is not allowed"},
    {"name: a\ntitle: \"\xc3\x28\"\n", 0, STUDY_ESYNTAX, "2:9", NULL, "not valid UTF-8"},
    {"name: a\ntitle: t\n\"odd\\nkey\": 1\n", 0, STUDY_ESCHEMA, "3:1", "odd?key",
     "unknown key 'odd?key'"},
    {"name: a\ntitle: t\ninput: {amplitude: 1e999}\n", 0, STUDY_EVALUE, "3:20", "input.amplitude",
     "finite number, got inf"},
    {"name: a\ntitle: t\nmax_jobs: 0\n", 0, STUDY_EVALUE, "3:11", "max_jobs", "integer >= 1"},
    {"name: a\ntitle: t\nmax_jobs: 2000000\n", 0, STUDY_EVALUE, "3:11", "max_jobs", "hard limit"},
    {"name: a\ntitle: t\nmax_jobs: ten\n", 0, STUDY_ESCHEMA, "3:11", "max_jobs", "expected an integer"},
    {"name: a\ntitle: t\nsweep: {grid: {params.M: {from: 0.5, to: 1, steps: 20000}}}\n", 0,
     STUDY_ELIMIT, "3:52", "sweep.grid.params.M.steps", "more than max_jobs (10000)"},
    {"name: a\ntitle: t\nsweep: {grid: {params.M: [1, 2], params.Bpm: [0.1, \"0.2\"]}}\n", 0,
     STUDY_ESCHEMA, "3:52", "sweep.grid.params.Bpm[1]", "quoted"},
    {"name: a\ntitle: t\nsweep: {grid: {params.M: [1, [2]]}}\n", 0, STUDY_ESCHEMA, "3:30",
     "sweep.grid.params.M[1]", "expected a number, got a list"},
    {"name: a\ntitle: t\nsweep: {grid: {input.pulse_width: [matched, 0]}}\n", 0, STUDY_EVALUE,
     "3:45", "sweep.grid.input.pulse_width[1]", "must be > 0"},
    {"name: a\ntitle: t\nsweep: {zip: {input.amplitude: [1, 2]}, grid: {input.amplitude: [3]}}\n",
     0, STUDY_ESCHEMA, "3:48", "sweep.grid.input.amplitude", "swept twice (first at 3:15)"},
    {"name: a\ntitle: t\n? [a, b]\n: 1\n", 0, STUDY_ESCHEMA, "3:3", NULL, "a key must be a name"},
    {"name: a\ntitle: t\nmodels: complete\n", 0, STUDY_ESCHEMA, "3:9", "models",
     "expected a list of models (complete, reduced), got 'complete'"},
    {"name: a\ntitle: t\ninput: {height_error: -1.5}\n", 0, STUDY_EVALUE, "3:23", "input.height_error",
     "'input.height_error' -1.5 must be > -1"},
    {"name: a\ntitle: t\ninput: {width_eror: 0.1}\n", 0, STUDY_ESCHEMA, "3:9", "input.width_eror",
     "did you mean 'width_error'"},
    {"name: a\ntitle: [t]\n", 0, STUDY_ESCHEMA, "2:8", "title", "expected a text, got a list"},
    {"name: a\ntitle: \"two\\nlines\"\n", 0, STUDY_EVALUE, "2:8", "title", "one line"},
    {"name: a\ntitle: t\nparams: {complete: [1]}\n", 0, STUDY_ESCHEMA, "3:20", "params.complete",
     "expected a mapping"},
    {"name: a\ntitle: t\nparams: {M: }\n", 0, STUDY_ESCHEMA, NULL, "params.M", "got nothing"},
    {"name: a\ntitle: t\nsweep: {grid: {time.end: [0.3, 0.01]}}\ninput: {pulse_width: 0.02}\n", 0,
     STUDY_EVALUE, "3:32", "sweep.grid.time.end[1]", "job 2 of 2"},
    {"name: a\ntitle: t\noutputs: {figures: []}\n", 0, STUDY_ESCHEMA, "3:20", "outputs.figures",
     "empty list"},
    {"name: a\ntitle: t\noutputs: {figures: [{kind: x, name: ../up}]}\n", 0, STUDY_EVALUE, "3:37",
     "outputs.figures[0].name", "not a valid figure name"},
    {"name: a\ntitle: t\nsweep: {grid: {params.M: {from: .nan, to: 1, steps: 3}}}\n", 0,
     STUDY_EVALUE, "3:33", "sweep.grid.params.M.from", "finite number, got nan"},
    {"name: a\ntitle: t\nsweep: {grid: {params.M: {from: 1, to: .inf, steps: 3}}}\n", 0,
     STUDY_EVALUE, "3:40", "sweep.grid.params.M.to", "finite number, got inf"},
};

static void test_inline_errors(void)
{
    for (size_t i = 0; i < sizeof inl / sizeof inl[0]; i++) {
        char err[512];
        study *s = NULL;
        size_t len = inl[i].len ? inl[i].len : strlen(inl[i].text);
        int rc = study_load_string("inline.yaml", inl[i].text, len, 0, &s, err, sizeof err);
        CHECK(rc == inl[i].rc, "inline %zu: rc %d, expected %d: %s", i, rc, inl[i].rc, err);
        CHECK(s == NULL, "inline %zu: no study on error", i);
        if (inl[i].pos)
            check_message("inline.yaml", err, inl[i].pos, inl[i].key, inl[i].msg);
        else {
            char k[128];
            snprintf(k, sizeof k, "key '%s': ", inl[i].key ? inl[i].key : "");
            CHECK(!strncmp(err, "inline.yaml:", 12) && strstr(err, inl[i].msg) &&
                      (!inl[i].key || strstr(err, k)),
                  "inline %zu: '%s'", i, err);
        }
    }
    /* deep nesting is refused, not recursed into */
    {
        char text[400], err[512];
        study *s = NULL;
        size_t n = 0;
        n += (size_t)snprintf(text, sizeof text, "name: a\ntitle: t\noutputs: {figures: [{kind: k, name: n, o: ");
        for (int i = 0; i < 40; i++)
            text[n++] = '[';
        for (int i = 0; i < 40; i++)
            text[n++] = ']';
        n += (size_t)snprintf(text + n, sizeof text - n, "}]}\n");
        int rc = study_load_string("deep.yaml", text, n, 0, &s, err, sizeof err);
        CHECK(rc == STUDY_ESCHEMA && strstr(err, "nested too deeply"), "deep: %d %s", rc, err);
    }
    /* no file, no err buffer */
    {
        char err[512];
        study *s = (study *)&s;
        int rc = study_load(DIR_ "no-such-file.yaml", 0, &s, err, sizeof err);
        CHECK(rc == STUDY_EIO && s == NULL, "missing file: %d", rc);
        CHECK(!strcmp(err, DIR_ "no-such-file.yaml: cannot read: No such file or directory"),
              "missing file: '%s'", err);
        rc = study_load(DIR_, 0, &s, err, sizeof err);
        CHECK(rc == STUDY_EIO && strstr(err, "cannot read"), "directory: %d %s", rc, err);
        rc = study_load_string("x", "name: [", 7, 0, &s, NULL, 0);
        CHECK(rc == STUDY_ESYNTAX && s == NULL, "NULL err: %d", rc);
    }
}

static study *load_ok(const char *file, int force);

/* ---- notes: text for the report ------------------------------------------------ */

static void test_notes(void)
{
    char err[512];
    study *s = NULL;
    const char *y = "name: a\ntitle: t\nnotes: |\n  The first paragraph,\n  two lines.\n\n"
                    "  The second, with a\ttab.\n";
    int rc = study_load_string("notes.yaml", y, strlen(y), 0, &s, err, sizeof err);
    CHECK(rc == 0 && s && s->notes &&
              !strcmp(s->notes, "The first paragraph,\ntwo lines.\n\nThe second, with a\ttab.\n"),
          "notes kept as written: %d %s '%s'", rc, err, s && s->notes ? s->notes : "(null)");
    study_free(s);
    s = NULL;
    y = "name: a\ntitle: t\nnotes:\n";
    rc = study_load_string("notes.yaml", y, strlen(y), 0, &s, err, sizeof err);
    CHECK(rc == 0 && s && !s->notes, "null notes are absent: %d %s", rc, err);
    study_free(s);
    s = load_ok("good-minimal.yaml", 0);
    CHECK(s && !s->notes, "no notes: NULL");
    study_free(s);

    /* exactly at the cap loads, one byte more is refused at the value */
    size_t cap = (size_t)STUDY_MAX_NOTES_BYTES, head = strlen("name: a\ntitle: t\nnotes: \"");
    char *big = malloc(head + cap + 8);
    if (!big) {
        CHECK(0, "malloc");
        return;
    }
    for (int extra = 0; extra < 2; extra++) {
        size_t n = cap + (size_t)extra;
        memcpy(big, "name: a\ntitle: t\nnotes: \"", head);
        memset(big + head, 'x', n);
        memcpy(big + head + n, "\"\n", 3);
        s = NULL;
        rc = study_load_string("notes.yaml", big, head + n + 2, 0, &s, err, sizeof err);
        if (!extra)
            CHECK(rc == 0 && s && s->notes && strlen(s->notes) == cap, "notes of 64 KiB: %d %s", rc, err);
        else
            CHECK(rc == STUDY_EVALUE && !s &&
                      !strcmp(err, "notes.yaml:3:8: key 'notes': 65537 bytes of notes: at most 65536 (64 KiB) "
                                   "are allowed"),
                  "notes over 64 KiB: %d %s", rc, err);
        study_free(s);
    }
    free(big);

    static const inline_case bad_notes[] = {
        {"name: a\ntitle: t\nnotes: [one, two]\n", 0, STUDY_ESCHEMA, "3:8", "notes",
         "expected a text (paragraphs, a blank line between), got a list"},
        {"name: a\ntitle: t\nnotes: {a: b}\n", 0, STUDY_ESCHEMA, "3:8", "notes", "got a mapping"},
        {"name: a\ntitle: t\nnotes: \"bell\\a\"\n", 0, STUDY_EVALUE, "3:8", "notes",
         "control character U+0007 in the notes"},
        {"name: a\ntitle: t\nnote: x\n", 0, STUDY_ESCHEMA, "3:1", "note", "did you mean 'notes'"},
    };
    for (size_t i = 0; i < sizeof bad_notes / sizeof bad_notes[0]; i++) {
        s = NULL;
        rc = study_load_string("inline.yaml", bad_notes[i].text, strlen(bad_notes[i].text), 0, &s, err,
                               sizeof err);
        CHECK(rc == bad_notes[i].rc && !s, "bad notes %zu: rc %d %s", i, rc, err);
        check_message("inline.yaml", err, bad_notes[i].pos, bad_notes[i].key, bad_notes[i].msg);
    }
}

/* The README's example of the format is a study that loads. */
static void test_readme_example(void)
{
    FILE *f = fopen("README.md", "rb");
    static char text[1 << 20];
    size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
    if (f)
        fclose(f);
    text[n] = '\0';
    char *a = strstr(text, "\n```yaml\n"), *b = a ? strstr(a + 9, "\n```\n") : NULL;
    CHECK(a && b, "README.md has a ```yaml example");
    if (!a || !b)
        return;
    a += 9;
    char err[512];
    study *s = NULL;
    int rc = study_load_string("README.md", a, (size_t)(b - a) + 1, 0, &s, err, sizeof err);
    CHECK(rc == 0 && s && s->njobs == 12 && s->notes && strstr(s->notes, "\n\nThe reduced model"),
          "the README example: %d %s", rc, err);
    study_free(s);
}

/* ---- large mappings: the duplicate check is O(n log n) -------------------------- */

/* A figure option mapping of n keys k<perm(i)> (line 8 + i, column 9),
 * then, when dup < n, key number dup again.  Returns the text (malloc'ed). */
static char *big_mapping(size_t n, int order, size_t dup, size_t *len)
{
    static const char head[] = "name: a\ntitle: t\noutputs:\n  figures:\n    - kind: k\n      name: n\n      o:\n";
    size_t cap = sizeof head + (n + 1) * 32;
    char *t = malloc(cap);
    if (!t)
        return NULL;
    size_t used = sizeof head - 1;
    memcpy(t, head, used);
    for (size_t i = 0; i <= n; i++) {
        size_t j = i < n ? i : dup;
        if (i == n && dup >= n)
            break;
        /* 0: ascending, 1: descending, 2: a permutation (7919 is prime to n) */
        size_t key = order == 0 ? j : order == 1 ? n - 1 - j : (j * 7919) % n;
        used += (size_t)snprintf(t + used, cap - used, "        k%07zu: %zu\n", key, j);
    }
    *len = used;
    return t;
}

static void test_large_mappings(void)
{
    /* a generous watchdog, not a speed test: the quadratic check took
     * minutes for 150,000 keys; this whole test takes about a second */
    alarm(120);
    static const struct {
        size_t n;
        int order;
        size_t dup;
    } cases[] = {
        {150000, 0, 150000}, {150000, 0, 7}, {20000, 1, 19999}, {20000, 2, 0}, {20000, 2, 12345},
        {20000, 2, 20000},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        size_t n = cases[c].n, dup = cases[c].dup, len = 0;
        char *text = big_mapping(n, cases[c].order, dup, &len), err[512];
        study *s = NULL;
        if (!text) {
            CHECK(0, "malloc");
            return;
        }
        int rc = study_load_string("big.yaml", text, len, 0, &s, err, sizeof err);
        if (dup >= n) {
            const study_opt *o = s && s->nfigures == 1 ? study_figure_opt(&s->figures[0], "o") : NULL;
            CHECK(rc == 0 && o && o->type == STUDY_OPT_MAP && o->n == n, "%zu keys load: %d %s", n, rc, err);
        } else {
            char key[32], want[256];
            size_t k = cases[c].order == 0 ? dup : cases[c].order == 1 ? n - 1 - dup : (dup * 7919) % n;
            snprintf(key, sizeof key, "k%07zu", k);
            snprintf(want, sizeof want,
                     "big.yaml:%zu:9: key 'outputs.figures[0].o.%s': duplicate key (first at %zu:9)", 8 + n, key,
                     8 + dup);
            CHECK(rc == STUDY_ESCHEMA && !s && !strcmp(err, want), "case %zu: %d '%s', want '%s'", c, rc, err,
                  want);
        }
        study_free(s);
        free(text);
    }
    /* figure names, the other duplicate check: 60,000 figures, the last a repeat */
    {
        size_t n = 60000, cap = 64 + (n + 1) * 40, used = 0;
        char *text = malloc(cap), err[512];
        study *s = NULL;
        if (!text) {
            CHECK(0, "malloc");
            return;
        }
        used += (size_t)snprintf(text, cap, "name: a\ntitle: t\noutputs:\n  figures:\n");
        for (size_t i = 0; i <= n; i++)
            used += (size_t)snprintf(text + used, cap - used, "    - {kind: k, name: f%zu}\n", i < n ? i : 4321);
        int rc = study_load_string("figs.yaml", text, used, 0, &s, err, sizeof err);
        CHECK(rc == STUDY_ESCHEMA && !strcmp(err, "figs.yaml:60005:23: key 'outputs.figures[60000].name': "
                                                  "figure name 'f4321' used twice (first at 4326:7)"),
              "figure names: %d %s", rc, err);
        study_free(s);
        free(text);
    }
    alarm(0);
}

/* ---- good files -------------------------------------------------------------- */

static study *load_ok(const char *file, int force)
{
    char path[256], err[512];
    study *s = NULL;
    snprintf(path, sizeof path, DIR_ "%s", file);
    int rc = study_load(path, force, &s, err, sizeof err);
    CHECK(rc == 0 && s, "%s: %s", file, err);
    return rc == 0 ? s : NULL;
}

static void test_example(void)
{
    study *s = load_ok("good-example.yaml", 0);
    if (!s)
        return;
    CHECK(!strcmp(s->name, "amplitude-sweep"), "name %s", s->name);
    CHECK(!strcmp(s->title, "10 vs 25 deg saccades, complete and reduced model"), "title");
    CHECK(s->description && !strcmp(s->description, "free text"), "description");
    CHECK(!strcmp(s->path, DIR_ "good-example.yaml"), "path %s", s->path);
    CHECK(s->models == (SIM_MASK(SIM_COMPLETE) | SIM_MASK(SIM_REDUCED)), "models %u", s->models);
    CHECK(s->max_jobs == 10000, "max_jobs %ld", s->max_jobs);
    CHECK(s->njobs == 12, "grid 2 x zip 6 = 12 jobs, got %zu", s->njobs);
    CHECK(s->nswept == 3 && s->ngrid == 1, "nswept %zu ngrid %zu", s->nswept, s->ngrid);
    CHECK(!strcmp(s->swept_paths[0], "input.amplitude") && !strcmp(s->swept_paths[1], "params.M") &&
              !strcmp(s->swept_paths[2], "params.Bpm"),
          "swept paths in expansion order");
    CHECK(s->axes[0].kind == STUDY_AXIS_GRID && s->axes[1].kind == STUDY_AXIS_ZIP &&
              s->axes[2].kind == STUDY_AXIS_ZIP,
          "axis kinds");
    CHECK(s->axes[1].line == 17 && s->axes[1].col == 5, "axis position %d:%d", s->axes[1].line,
          s->axes[1].col);
    /* zip fastest: jobs 0..5 at 10 deg, 6..11 at 25 deg */
    CHECK(s->jobs[5].cfg.input.amplitude == 10 && s->jobs[6].cfg.input.amplitude == 25, "grid order");
    CHECK(!strcmp(s->jobs[0].id, "001") && !strcmp(s->jobs[11].id, "012"), "ids %s %s",
          s->jobs[0].id, s->jobs[11].id);
    for (size_t j = 0; j < s->njobs; j++)
        CHECK(s->jobs[j].index == j, "index");
    /* linear range: exact formula, exact endpoints */
    for (size_t i = 0; i < 6; i++) {
        double want = i == 5 ? 1.5 : 0.25 + (double)i * (1.5 - 0.25) / 5.0;
        CHECK(s->jobs[i].cfg.prm[SIM_COMPLETE].M == want && s->jobs[i].cfg.prm[SIM_REDUCED].M == want,
              "M[%zu] = %.17g, want %.17g", i, s->jobs[i].cfg.prm[SIM_COMPLETE].M, want);
        CHECK(s->jobs[i].swept_value[1] == want, "swept_value M[%zu]", i);
    }
    /* log range: exp of linear in log space, exact endpoints */
    CHECK(s->jobs[0].cfg.prm[SIM_COMPLETE].Bpm == 0.01, "log first exact: %.17g",
          s->jobs[0].cfg.prm[SIM_COMPLETE].Bpm);
    CHECK(s->jobs[5].cfg.prm[SIM_COMPLETE].Bpm == 0.10, "log last exact: %.17g",
          s->jobs[5].cfg.prm[SIM_COMPLETE].Bpm);
    for (size_t i = 1; i < 5; i++) {
        double want = exp(log(0.01) + (double)i * (log(0.10) - log(0.01)) / 5.0);
        CHECK(s->jobs[i].cfg.prm[SIM_REDUCED].Bpm == want, "Bpm[%zu] %.17g want %.17g", i,
              s->jobs[i].cfg.prm[SIM_REDUCED].Bpm, want);
    }
    CHECK(!strcmp(s->jobs[1].swept_text[0], "10") && !strcmp(s->jobs[1].swept_text[1], "0.5") &&
              !strcmp(s->jobs[1].swept_text[2], "0.01584893192"),
          "swept_text %s %s %s", s->jobs[1].swept_text[0], s->jobs[1].swept_text[1],
          s->jobs[1].swept_text[2]);
    CHECK(!strcmp(s->jobs[11].swept_text[2], "0.1"), "swept_text last %s", s->jobs[11].swept_text[2]);
    /* per-model base override: only in the reduced model's parameters */
    for (size_t j = 0; j < s->njobs; j++) {
        const sim_config *c = &s->jobs[j].cfg;
        CHECK(c->prm[SIM_REDUCED].Bg_reduced == 0.2 && c->prm[SIM_REDUCED].bg_reduced_set == 1 &&
                  c->prm[SIM_REDUCED].Bg_red_eff == 0.2,
              "Bg_reduced in reduced");
        CHECK(c->prm[SIM_COMPLETE].bg_reduced_set == 0, "Bg_reduced not in complete");
        CHECK(c->t_end == 0.2 && c->dt == 0.0001 && c->rtol == 1e-8 && c->atol == 1e-9, "time/solver");
        CHECK(c->input.pulse_width == 0.022 && !c->input.matched, "pulse");
    }
    /* the sweep of params.M overrides the base's params.complete.M */
    CHECK(s->base.prm[SIM_COMPLETE].M == 0.5 && s->base.prm[SIM_REDUCED].M == 0.748, "base M");
    CHECK(s->trajectories == 1, "trajectories");
    CHECK(s->nfigures == 2, "figures %zu", s->nfigures);
    if (s->nfigures == 2) {
        const study_figure *f = &s->figures[0];
        CHECK(!strcmp(f->kind, "four-panel") && !strcmp(f->name, "fig-6-1") && !f->title, "fig 0");
        CHECK(f->line == 23 && f->col == 7, "fig 0 at %d:%d", f->line, f->col);
        CHECK(f->nopts == 2, "fig 0 options %zu", f->nopts);
        const study_opt *sel = study_figure_opt(f, "select");
        CHECK(sel && sel->type == STUDY_OPT_MAP && sel->n == 1, "select is a mapping");
        if (sel && sel->n == 1) {
            const study_opt *a = study_opt_find(sel->items, sel->n, "input.amplitude");
            double v = 0;
            CHECK(a && a->type == STUDY_OPT_SCALAR && study_opt_number(a, &v) == 0 && v == 10,
                  "select input.amplitude 10");
            CHECK(a && !strcmp(a->path, "outputs.figures[0].select.input.amplitude") &&
                      a->line == 23 && a->col == 67,
                  "select path %s at %d:%d", a ? a->path : "", a ? a->line : 0, a ? a->col : 0);
        }
        const study_opt *m = study_figure_opt(f, "models");
        CHECK(m && m->type == STUDY_OPT_LIST && m->n == 1 && !strcmp(m->items[0].text, "complete") &&
                  m->items[0].key == NULL,
              "models list");
        CHECK(study_figure_opt(f, "kind") == NULL && study_figure_opt(f, "nope") == NULL,
              "kind is not an option");
        CHECK(s->figures[1].title && !strcmp(s->figures[1].title, "Peak velocity against amplitude") &&
                  s->figures[1].nopts == 0,
              "fig 1");
    }
    study_free(s);
}

static void test_grid_zip(void)
{
    study *s = load_ok("good-grid.yaml", 0);
    if (s) {
        static const double amp[6] = {5, 5, 5, 10, 10, 10}, mass[6] = {0.5, 0.75, 1.0, 0.5, 0.75, 1.0};
        CHECK(s->njobs == 6 && s->nswept == 2 && s->ngrid == 2, "grid 2 x 3 = 6: %zu", s->njobs);
        for (size_t j = 0; j < 6 && j < s->njobs; j++)
            CHECK(s->jobs[j].cfg.input.amplitude == amp[j] && s->jobs[j].cfg.prm[0].M == mass[j],
                  "grid job %zu: first key slowest", j);
        CHECK(!strcmp(s->jobs[2].swept_text[1], "1"), "1.0 printed %%.10g: %s", s->jobs[2].swept_text[1]);
        study_free(s);
    }
    s = load_ok("good-zip.yaml", 0);
    if (s) {
        CHECK(s->njobs == 4 && s->ngrid == 0 && s->nswept == 2, "zip 4: %zu", s->njobs);
        CHECK(s->jobs[0].cfg.input.amplitude == 10 && s->jobs[3].cfg.input.amplitude == 25,
              "the sweep overrides the base amplitude");
        CHECK(s->base.input.amplitude == 5, "base amplitude");
        CHECK(s->jobs[3].cfg.prm[1].Bpm == 0.08 && s->jobs[0].cfg.prm[1].Bpm == 0.02, "zip range");
        CHECK(s->jobs[1].cfg.prm[0].Bpm == 0.02 + 1.0 * (0.08 - 0.02) / 3.0, "linear inner");
        study_free(s);
    }
    s = load_ok("good-grid-zip.yaml", 0);
    if (s) {
        /* zip written first, grid second: still grid keys first, zip fastest */
        CHECK(s->njobs == 6 && s->ngrid == 1 && !strcmp(s->swept_paths[0], "input.amplitude"),
              "grid x zip: %zu", s->njobs);
        CHECK(s->jobs[2].cfg.input.amplitude == 10 && s->jobs[3].cfg.input.amplitude == 5 &&
                  s->jobs[3].cfg.prm[0].M == 0.5 && s->jobs[5].cfg.prm[0].Bpm == 0.05,
              "zip innermost");
        CHECK(s->max_jobs == 6, "max_jobs 6 allows exactly 6");
        study_free(s);
    }
    {
        /* two grid keys and a zip of two: digits amplitude, M, then the zip pair */
        const char *y = "name: a\ntitle: t\nsweep:\n  zip: {params.Bpm: [0.02, 0.03], time.end: [0.2, 0.3]}\n"
                        "  grid: {input.amplitude: [5, 10], params.M: [0.5, 0.6, 0.7]}\n";
        char err[512];
        s = NULL;
        int rc = study_load_string("digits.yaml", y, strlen(y), 0, &s, err, sizeof err);
        CHECK(rc == 0 && s && s->njobs == 12 && s->ngrid == 2, "2 x 3 x zip 2: %s", err);
        static const double mass[3] = {0.5, 0.6, 0.7};
        for (size_t j = 0; rc == 0 && j < s->njobs; j++) {
            const sim_config *c = &s->jobs[j].cfg;
            size_t z = j % 2, m = j / 2 % 3, a = j / 6;
            CHECK(c->input.amplitude == (a ? 10 : 5) && c->prm[0].M == mass[m] &&
                      c->prm[1].Bpm == (z ? 0.03 : 0.02) && c->t_end == (z ? 0.3 : 0.2),
                  "job %zu: amplitude %g M %g Bpm %g end %g", j, c->input.amplitude, c->prm[0].M,
                  c->prm[1].Bpm, c->t_end);
        }
        study_free(s);
    }
    s = load_ok("good-ranges.yaml", 0);
    if (s) {
        CHECK(s->njobs == 3 && s->axes[0].n == 1 && s->axes[0].value[0] == 0.5, "steps 1 = from");
        CHECK(s->jobs[0].cfg.prm[0].M == 0.1 && s->jobs[1].cfg.prm[0].M == 0.1 + 1.0 * (0.3 - 0.1) / 2.0 &&
                  s->jobs[2].cfg.prm[0].M == 0.3,
              "linear 0.1..0.3");
        CHECK(s->jobs[0].cfg.prm[0].Bpm == 0.001 && s->jobs[2].cfg.prm[0].Bpm == 0.1, "log endpoints");
        CHECK(s->jobs[1].cfg.prm[0].Bpm == exp(log(0.001) + (log(0.1) - log(0.001)) / 2.0), "log middle");
        CHECK(!strcmp(s->jobs[1].swept_text[2], "0.01"), "log middle text %s", s->jobs[1].swept_text[2]);
        study_free(s);
    }
}

/* sobol and morris (issue 13): job i is design row i, the scoping of the
 * paths, the analysis's values and defaults, the same design on every load. */
static void test_sens_designs(void)
{
    study *s = load_ok("good-sobol.yaml", 0), *s2 = load_ok("good-sobol.yaml", 0);
    if (s && s2) {
        const study_sens *se = s->sens;
        CHECK(se && se->method == STUDY_AXIS_SOBOL && se->D == 3 && se->sobol.N == 8 &&
                  se->sobol.seed == 5 && se->opts.seed == 5,
              "sobol: D 3, N 8, seed 5");
        CHECK(s->njobs == 8 * (3 + 2) && s->nswept == 3 && s->ngrid == 0, "N (D + 2) = 40 jobs: %zu",
              s->njobs);
        CHECK(se->nmetrics == 2 && se->metric[0] == sim_metric_find("duration") &&
                  se->metric[1] == sim_metric_find("peak_velocity") && se->opts.bootstrap == 0 &&
                  se->opts.drop_failed == 1 && se->opts.confidence == 0.95,
              "analysis: metrics in file order, bootstrap 0, drop_failed, default confidence");
        CHECK(s->warning == NULL, "N 8 is a power of two: no warning");
        const sens_sobol_design *d = se->sobol_design;
        int same = d && d->nrows == s->njobs, again = 1;
        for (size_t i = 0; same && i < s->njobs; i++) {
            const sim_config *c = &s->jobs[i].cfg;
            const double *x = d->x + i * 3;
            /* params.M both models; params.reduced.Bpm only the reduced one */
            same = c->prm[SIM_COMPLETE].M == x[0] && c->prm[SIM_REDUCED].M == x[0] &&
                   c->prm[SIM_REDUCED].Bpm == x[1] && c->prm[SIM_COMPLETE].Bpm == 0.06 &&
                   c->input.width_error == x[2] && s->jobs[i].swept_value[0] == x[0];
            again = again && !memcmp(&c->prm, &s2->jobs[i].cfg.prm, sizeof c->prm) &&
                    c->input.width_error == s2->jobs[i].cfg.input.width_error;
        }
        CHECK(same, "job i takes design row i, with the model scoping of each path");
        CHECK(again, "two loads of the file give the same jobs, bit for bit");
        /* the rows' roles: row 1 of base row 0 is AB_1, A's row with M from B */
        CHECK(d && d->x[1 * 3 + 1] == d->x[0 * 3 + 1] && d->x[1 * 3 + 2] == d->x[0 * 3 + 2] &&
                  d->x[1 * 3 + 0] == d->x[4 * 3 + 0] && d->x[1 * 3 + 0] != d->x[0 * 3 + 0],
              "AB_1 = A with column 1 of B");
        CHECK(d && d->x[0] >= 0.5 && d->x[0] <= 1.0 && d->x[1] >= 0.04 && d->x[1] <= 0.08,
              "values inside their ranges");
    }
    study_free(s);
    study_free(s2);
    s = load_ok("good-morris.yaml", 0);
    if (s) {
        const study_sens *se = s->sens;
        CHECK(se && se->method == STUDY_AXIS_MORRIS && se->morris.r == 4 && se->morris.pool == 8 &&
                  se->morris.levels == 4 && s->njobs == 4 * 3,
              "morris: r (D + 1) = 12 jobs: %zu", s->njobs);
        size_t nrun = 0;
        for (size_t i = 0; i < SIM_NMETRICS; i++)
            nrun += sim_metric_table[i].source == SIM_SRC_RUN;
        CHECK(se && se->nmetrics == nrun && se->opts.bootstrap == 1000 && !se->opts.drop_failed,
              "default analysis: every metric read off the solution, 1000 resamples");
        int same = se && se->morris_design;
        for (size_t i = 0; same && i < s->njobs; i++)
            same = s->jobs[i].cfg.prm[SIM_COMPLETE].M == se->morris_design->x[i * 2] &&
                   s->jobs[i].cfg.prm[SIM_REDUCED].M == 0.748 &&
                   s->jobs[i].cfg.prm[SIM_REDUCED].Bpm == se->morris_design->x[i * 2 + 1];
        CHECK(same, "morris job i = design row i; params.complete.M leaves the reduced model alone");
        study_free(s);
    }
    {
        const char *y = "name: a\ntitle: t\nsweep:\n  sobol:\n    N: 12\n    params: {params.M: {from: 0.5, to: 1}}\n";
        char err[512];
        s = NULL;
        int rc = study_load_string("warn.yaml", y, strlen(y), 0, &s, err, sizeof err);
        CHECK(rc == 0 && s && s->njobs == 36 && s->warning &&
                  strstr(s->warning, "warn.yaml:5:8: key 'sweep.sobol.N': warning: N = 12 is not a power of two"),
              "N 12: loads, with a warning: %s", s && s->warning ? s->warning : err);
        study_free(s);
    }
}

static void test_other_good(void)
{
    study *s = load_ok("good-minimal.yaml", 0);
    if (s) {
        sim_config d;
        sim_config_defaults(&d);
        CHECK(s->njobs == 1 && s->nswept == 0 && s->swept_paths == NULL && s->axes == NULL,
              "no sweep: one job");
        CHECK(!strcmp(s->jobs[0].id, "001") && s->jobs[0].swept_text == NULL &&
                  s->jobs[0].swept_value == NULL,
              "job 001 without swept values");
        CHECK(s->jobs[0].cfg.prm[0].M == d.prm[0].M && s->jobs[0].cfg.t_end == d.t_end &&
                  s->jobs[0].cfg.input.amplitude == d.input.amplitude,
              "defaults");
        CHECK(!s->description && !s->trajectories && !s->nfigures && !s->figures, "optional fields");
        study_free(s);
    }
    s = load_ok("good-matched.yaml", 0);
    if (s) {
        const sim_config *c = &s->jobs[0].cfg;
        CHECK(s->models == SIM_MASK(SIM_REDUCED) && c->models == SIM_MASK(SIM_REDUCED), "models");
        CHECK(c->input.matched == 1 && c->input.initial == INP_INITIAL_EQUILIBRIUM, "matched");
        CHECK(c->prm[SIM_COMPLETE].M == 0.5 && c->prm[SIM_REDUCED].M == 0.748,
              "per-model override only in complete");
        CHECK(c->prm[0].Bpm == 0.05 && c->prm[1].Bpm == 0.05, "both-model override");
        CHECK(c->t_end == 0.3 && c->dt == 0.0005 && c->rtol == 1e-7 && c->atol == 1e-8, "time, solver");
        CHECK(c->input.amplitude == 15, "amplitude");
        study_free(s);
    }
    s = load_ok("good-words.yaml", 0);
    if (s) {
        CHECK(s->njobs == 4, "words 2 x 2");
        CHECK(!strcmp(s->jobs[0].swept_text[0], "matched") && isnan(s->jobs[0].swept_value[0]) &&
                  !strcmp(s->jobs[1].swept_text[1], "equilibrium") && isnan(s->jobs[1].swept_value[1]),
              "words as written, NAN values");
        CHECK(s->jobs[0].cfg.input.matched == 1 && s->jobs[2].cfg.input.matched == 0 &&
                  s->jobs[2].cfg.input.pulse_width == 0.03 && s->jobs[2].swept_value[0] == 0.03,
              "matched then a number");
        CHECK(s->jobs[0].cfg.input.initial == INP_INITIAL_THESIS &&
                  s->jobs[3].cfg.input.initial == INP_INITIAL_EQUILIBRIUM,
              "initial");
        study_free(s);
    }
    s = load_ok("good-specific.yaml", 0);
    if (s) {
        for (size_t j = 0; j < s->njobs; j++)
            CHECK(s->jobs[j].cfg.prm[SIM_COMPLETE].Bpm == 0.02, "per-model sweep wins");
        CHECK(s->jobs[0].cfg.prm[SIM_REDUCED].Bpm == 0.05 && s->jobs[1].cfg.prm[SIM_REDUCED].Bpm == 0.06,
              "both-model sweep overrides the base");
        CHECK(s->base.prm[SIM_REDUCED].Bpm == 0.09 && s->base.prm[SIM_COMPLETE].Bpm == 0.07,
              "base: per-model wins over both-model whatever the order");
        study_free(s);
    }
    s = load_ok("good-many.yaml", 0);
    if (s) {
        CHECK(s->njobs == 1000 && !strcmp(s->jobs[0].id, "0001") && !strcmp(s->jobs[999].id, "1000"),
              "ids padded to 4: %s %s", s->jobs[0].id, s->jobs[s->njobs - 1].id);
        CHECK(s->jobs[999].cfg.prm[0].M == 1.0 && s->jobs[0].cfg.prm[0].M == 0.5, "endpoints");
        study_free(s);
    }
    s = load_ok("good-input-errors.yaml", 0);
    if (s) {
        CHECK(s->njobs == 2 && s->base.input.width_error == 0.002 && s->base.input.height_error == -0.1,
              "input.width_error, input.height_error in the base");
        for (size_t j = 0; j < s->njobs; j++)
            CHECK(s->jobs[j].cfg.input.width_error == 0.002 && s->jobs[j].cfg.input.height_error == -0.1,
                  "job %zu keeps the pulse errors", j);
        study_free(s);
    }
    s = load_ok("good-nulls.yaml", 0);
    if (s) {
        CHECK(s->njobs == 1 && !s->description, "null sections");
        study_free(s);
    }
}

static void test_limit(void)
{
    char err[512];
    study *s = NULL;
    int rc = study_load(DIR_ "bad-max-jobs.yaml", 0, &s, err, sizeof err);
    CHECK(rc == STUDY_ELIMIT && !s, "limit without force: %d", rc);
    s = load_ok("bad-max-jobs.yaml", 1);
    if (s) {
        CHECK(s->njobs == 12 && s->max_jobs == 10, "forced: %zu jobs", s->njobs);
        CHECK(!strcmp(s->jobs[11].id, "012"), "forced ids");
        study_free(s);
    }
    /* the hard limit holds even when forced */
    const char *huge = "name: a\ntitle: t\nsweep:\n  grid:\n    params.M: {from: 0.5, to: 1, steps: 1000}\n"
                       "    params.Bpm: {from: 0.01, to: 0.1, steps: 1001}\n";
    rc = study_load_string("huge.yaml", huge, strlen(huge), 1, &s, err, sizeof err);
    CHECK(rc == STUDY_ELIMIT && s == NULL && strstr(err, "huge.yaml:4:3: key 'sweep': ") &&
              strstr(err, "more than the hard limit of 1000000 jobs"),
          "hard limit: %d %s", rc, err);
    const char *big = "name: a\ntitle: t\nsweep:\n  grid:\n    params.M: {from: 0.5, to: 1, steps: 200}\n"
                      "    params.Bpm: {from: 0.01, to: 0.1, steps: 100}\n";
    rc = study_load_string("big.yaml", big, strlen(big), 0, &s, err, sizeof err);
    CHECK(rc == STUDY_ELIMIT && !strcmp(err, "big.yaml:4:3: key 'sweep': expands to 20000 jobs, more "
                                             "than max_jobs (10000); raise max_jobs or force the run"),
          "over max_jobs: %s", err);
    rc = study_load_string("big.yaml", big, strlen(big), 1, &s, err, sizeof err);
    CHECK(rc == 0 && s && s->njobs == 20000 && !strcmp(s->jobs[19999].id, "20000") &&
              !strcmp(s->jobs[0].id, "00001"),
          "forced 20000: %s", err);
    study_free(s);
    CHECK(study_strerror(STUDY_ELIMIT) && strcmp(study_strerror(STUDY_ELIMIT), study_strerror(STUDY_EIO)),
          "strerror");
    CHECK(!strcmp(study_strerror(12345), "unknown error"), "strerror unknown");
    CHECK(!strcmp(study_errorf(err, sizeof err, "f.yaml", 3, 7, "outputs.figures[0].kind",
                               "unknown kind '%s'", "x\ny"),
                  "f.yaml:3:7: key 'outputs.figures[0].kind': unknown kind 'x?y'"),
          "study_errorf: %s", err);
    CHECK(!strcmp(study_errorf(err, sizeof err, "f.yaml", 0, 0, NULL, "gone"), "f.yaml: gone"),
          "study_errorf without position: %s", err);
    {
        study_opt o = {.type = STUDY_OPT_SCALAR, .text = (char *)"2.5", .quoted = 0};
        double v = 0;
        CHECK(study_opt_number(&o, &v) == 0 && v == 2.5, "opt number");
        o.quoted = 1;
        CHECK(study_opt_number(&o, &v) == -1, "quoted opt is not a number");
        o.quoted = 0;
        o.text = (char *)"2.5x";
        CHECK(study_opt_number(&o, &v) == -1 && study_opt_number(NULL, &v) == -1, "opt not a number");
    }
    study_free(NULL);
}

/* ---- study_list ---------------------------------------------------------------- */

static void put(const char *dir, const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static void test_list(void)
{
    char dir[] = "/tmp/unit_study_XXXXXX";
    if (!mkdtemp(dir)) {
        CHECK(0, "mkdtemp");
        return;
    }
    put(dir, "b-good.yaml", "name: bee\ntitle: \"the second\"\n");
    put(dir, "a-good.yaml", "name: ay\ntitle: the first\n");
    put(dir, "c-broken.yaml", "name: see\ntitle: t\nparams: {M: -1}\n");
    put(dir, "d-big.yaml", "name: dee\ntitle: big\nmax_jobs: 2\nsweep: {grid: {params.M: [1, 2, 3]}}\n");
    put(dir, "notes.txt", "not a study\n");
    char *buf = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&buf, &len);
    int rc = out ? study_list(dir, out) : -99;
    if (out)
        fclose(out);
    char want[1024];
    snprintf(want, sizeof want,
             "ay                the first\n"
             "bee               the second\n"
             "c-broken.yaml     error: %s/c-broken.yaml:3:13: key 'params.M': parameter 'M' must be > 0, got -1\n"
             "dee               big  (3 jobs: more than max_jobs 2, needs force)\n",
             dir);
    CHECK(rc == 1, "one broken file: %d", rc);
    CHECK(buf && !strcmp(buf, want), "list output:\n%s\nwanted:\n%s", buf ? buf : "", want);
    free(buf);
    CHECK(study_list("/nonexistent/dir", stdout) == STUDY_EIO, "list of a missing dir");
    const char *names[] = {"a-good.yaml", "b-good.yaml", "c-broken.yaml", "d-big.yaml", "notes.txt"};
    for (size_t i = 0; i < 5; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        unlink(path);
    }
    rmdir(dir);
}

/* ---- read once: FIFOs, exact limits, memory = file ------------------------------ */

/* A child that writes text into the FIFO at path once, then exits. */
static pid_t fifo_writer(const char *path, const char *text)
{
    pid_t pid = fork();
    if (pid == 0) {
        FILE *f = fopen(path, "w"); /* blocks until a reader opens it */
        if (f) {
            fputs(text, f);
            fclose(f);
        }
        _exit(0);
    }
    return pid;
}

static void reap(pid_t pid)
{
    if (pid > 0) {
        kill(pid, SIGKILL); /* gone already, unless nobody opened the FIFO */
        waitpid(pid, NULL, 0);
    }
}

static void test_read_once(void)
{
    char dir[] = "/tmp/unit_study_XXXXXX", path[512], err[512];
    if (!mkdtemp(dir)) {
        CHECK(0, "mkdtemp");
        return;
    }
    /* a watchdog: a second open of a FIFO that was written once blocks for ever */
    alarm(60);
    const char *big = "name: dee\ntitle: big\nmax_jobs: 2\nsweep: {grid: {params.M: [1, 2, 3]}}\n";
    snprintf(path, sizeof path, "%s/d-big.yaml", dir);
    CHECK(mkfifo(path, 0600) == 0, "mkfifo");
    pid_t w = fifo_writer(path, big);
    study *s = NULL;
    int rc = study_load(path, 1, &s, err, sizeof err);
    CHECK(rc == 0 && s && s->njobs == 3, "study_load of a FIFO: %d %s", rc, err);
    study_free(s);
    reap(w);
    /* list skips what is not a regular file: a FIFO without a writer would
     * block it (the alarm above ends a hang) */
    char *buf = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&buf, &len);
    rc = out ? study_list(dir, out) : -99;
    if (out)
        fclose(out);
    CHECK(rc == 0 && buf && !strstr(buf, "dee"), "list skips a FIFO: %d '%s'", rc, buf ? buf : "");
    free(buf);
    unlink(path);
    /* an over-max_jobs study is parsed twice by list (the forced count):
     * from one read of a regular file */
    snprintf(path, sizeof path, "%s/d-big.yaml", dir);
    FILE *bf = fopen(path, "w");
    if (bf) {
        fputs(big, bf);
        fclose(bf);
    }
    buf = NULL;
    out = open_memstream(&buf, &len);
    rc = out ? study_list(dir, out) : -99;
    if (out)
        fclose(out);
    CHECK(rc == 0 && buf && strstr(buf, "dee               big  (3 jobs: more than max_jobs 2, needs force)\n"),
          "list of an over-max_jobs study: %d '%s'", rc, buf ? buf : "");
    free(buf);
    unlink(path);

    /* study_read_file + study_load_string is study_load */
    char *text = NULL;
    rc = study_read_file(DIR_ "good-example.yaml", &text, &len, err, sizeof err);
    CHECK(rc == 0 && text && len > 100 && text[len] == '\0' && strlen(text) == len, "read_file: %d %s", rc, err);
    s = NULL;
    rc = text ? study_load_string(DIR_ "good-example.yaml", text, len, 0, &s, err, sizeof err) : -99;
    CHECK(rc == 0 && s && s->njobs == 12 && !strcmp(s->path, DIR_ "good-example.yaml"), "load_string of it: %d %s",
          rc, err);
    study_free(s);
    free(text);
    text = (char *)&text;
    rc = study_read_file(DIR_ "no-such-file.yaml", &text, &len, err, sizeof err);
    CHECK(rc == STUDY_EIO && !text && !strcmp(err, DIR_ "no-such-file.yaml: cannot read: No such file or directory"),
          "read_file of a missing file: %d %s", rc, err);

    /* a file of exactly STUDY_MAX_FILE_BYTES loads, one byte more does not */
    size_t max = (size_t)STUDY_MAX_FILE_BYTES;
    char *pad = malloc(max + 2);
    snprintf(path, sizeof path, "%s/limit.yaml", dir);
    for (int extra = 0; pad && extra < 2; extra++) {
        const char *head = "name: a\ntitle: t\ndescription: \"";
        size_t hl = strlen(head), n = max + (size_t)extra;
        memcpy(pad, head, hl);
        memset(pad + hl, 'x', n - hl - 2);
        memcpy(pad + n - 2, "\"\n", 2);
        FILE *f = fopen(path, "wb");
        if (f) {
            fwrite(pad, 1, n, f);
            fclose(f);
        }
        s = NULL;
        rc = study_load(path, 0, &s, err, sizeof err);
        if (!extra)
            CHECK(rc == 0 && s && strlen(s->description) == max - hl - 2, "exactly %zu bytes: %d %s", max, rc, err);
        else {
            char want[600];
            snprintf(want, sizeof want, "%s: larger than %ld bytes", path, STUDY_MAX_FILE_BYTES);
            CHECK(rc == STUDY_ELIMIT && !s && !strcmp(err, want), "%zu bytes: %d %s", n, rc, err);
        }
        study_free(s);
    }
    free(pad);
    unlink(path);
    rmdir(dir);
    alarm(0);
}

/* ---- allocation failures --------------------------------------------------------- */

/* Fail each allocation in turn: every run must report STUDY_ENOMEM (never
 * crash, never leak: run under ASan/valgrind to see the latter) until the
 * load gets through. */
static void fail_each_alloc(const char *file, int want_rc)
{
    char path[256], err[512];
    snprintf(path, sizeof path, DIR_ "%s", file);
    long n;
    int bad_rc = 0;
    for (n = 0; n < 100000; n++) {
        study *s = NULL;
        study_test_fail_alloc(n);
        int rc = study_load(path, 0, &s, err, sizeof err);
        long left = study_test_fail_alloc(-1);
        if (left >= 0) { /* the failure was never reached: done */
            CHECK(rc == want_rc, "%s: after %ld allocations rc %d: %s", file, n, rc, err);
            study_free(s);
            break;
        }
        if (rc != STUDY_ENOMEM || s || !strstr(err, "out of memory"))
            bad_rc++;
        study_free(s);
    }
    CHECK(bad_rc == 0, "%s: %d of %ld allocation failures not reported as ENOMEM", file, bad_rc, n);
    CHECK(n > 10, "%s: only %ld allocations?", file, n);
}

/* ---- fuzzer regressions ------------------------------------------------------------ */

/* Every tests/studies/fuzz-*.yaml must load or fail cleanly (the unit
 * tests run under ASan with make SANITIZE=1 test). */
static void test_fuzz_regressions(void)
{
    DIR *d = opendir(DIR_);
    struct dirent *e;
    int seen = 0;
    if (!d) {
        CHECK(0, "opendir " DIR_);
        return;
    }
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, "fuzz-", 5))
            continue;
        char path[512], err[512];
        study *s = NULL;
        snprintf(path, sizeof path, DIR_ "%s", e->d_name);
        int rc = study_load(path, 0, &s, err, sizeof err);
        CHECK((rc == 0 && s) || (rc < 0 && !s && !strncmp(err, path, strlen(path)) && !strchr(err, '\n')),
              "%s: rc %d %s", e->d_name, rc, err);
        study_free(s);
        seen++;
    }
    closedir(d);
    CHECK(seen >= 1, "fuzz regressions found: %d", seen);
}

int main(void)
{
    test_bad_files();
    test_inline_errors();
    test_notes();
    test_large_mappings();
    test_readme_example();
    test_example();
    test_grid_zip();
    test_sens_designs();
    test_other_good();
    test_limit();
    test_list();
    test_read_once();
    fail_each_alloc("good-example.yaml", 0);
    fail_each_alloc("bad-dt-sweep.yaml", STUDY_EVALUE);
    fail_each_alloc("bad-figure-dup.yaml", STUDY_ESCHEMA);
    fail_each_alloc("good-sobol.yaml", 0);
    fail_each_alloc("good-morris.yaml", 0);
    test_fuzz_regressions();
    return check_done("study");
}
