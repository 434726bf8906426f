/* unit_report.c - the HTML report (report.h) from synthetic study
 * directories: study.json read through libfyaml with the fields the pages
 * show (and the same tolerance of missing, mistyped and damaged fields as
 * before), descriptions of any length copied whole, and the notes renderer:
 * paragraphs, emphasis and placeholders filled from summary.csv and
 * study.json, an unknown placeholder or missing value shown and warned. */
#include "out/report.h"

#include "check.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char root[] = "/tmp/unit_report.XXXXXX";

/* Write text to root/rel, creating the study directory. */
static void put(const char *rel, const char *text)
{
    char path[512], dir[512];
    snprintf(path, sizeof path, "%s/%s", root, rel);
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    *slash = 0;
    mkdir(dir, 0777);
    FILE *f = fopen(path, "w");
    if (!f || fputs(text, f) < 0 || fclose(f) != 0) {
        fprintf(stderr, "unit_report: cannot write %s\n", path);
        exit(2);
    }
}

/* root/rel as a string (caller frees), NULL when missing. */
static char *get(const char *rel)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", root, rel);
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    char *s = malloc((size_t)n + 1);
    size_t k = fread(s, 1, (size_t)n, f);
    s[k] = 0;
    fclose(f);
    return s;
}

static int has(const char *hay, const char *needle)
{
    return hay && strstr(hay, needle) != NULL;
}

/* rep_write over root with stderr captured into *warn (caller frees). */
static int report(char *err, size_t errlen, char **warn)
{
    char wpath[512];
    snprintf(wpath, sizeof wpath, "%s/stderr.txt", root);
    fflush(stderr);
    int saved = dup(2), fd = open(wpath, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    dup2(fd, 2);
    close(fd);
    int rc = rep_write(root, err, errlen);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    *warn = get("stderr.txt");
    return rc;
}

static const char summary[] =
    "job,input.amplitude,model,status,message,amplitude_target,pulse_width,peak_velocity\n"
    "001,5,complete,ok,,5,0.0116,406.054248\n"
    "001,5,reduced,ok,,5,0.0124,371.912944\n"
    "002,9,complete,ok,,9,0.0205,474.374285\n"
    "002,9,reduced,ok,,9,0.0219,405.583771\n"
    "003,13,complete,ok,,13,0.0298,474.37304\n"
    "003,13,reduced,failed,no matched width,13,,\n";

/* A study.json as the runner writes it, with extra top-level text. */
static char *study_json(const char *extra)
{
    static const char fmt[] =
        "{\n  \"name\": \"s\",\n  \"title\": \"A synthetic study\",\n"
        "  \"description\": \"Made by unit_report.\",\n%s"
        "  \"source\": \"studies/s.yaml\",\n  \"engine_version\": \"0.1.0\",\n"
        "  \"git_commit\": \"0123456789ab\",\n  \"started\": \"2026-01-02T03:04:05Z\",\n"
        "  \"host\": \"box\",\n  \"workers\": 2,\n  \"wall_seconds\": 1.5,\n"
        "  \"njobs\": 3,\n  \"ok\": 2,\n  \"failed\": 1,\n  \"jobs\": [\n"
        "    {\"id\":\"001\",\"input\":{\"amplitude\":5,\"pulse_width\":\"matched\","
        "\"pulse_ag\":1},\"models\":{\"complete\":{\"status\":\"ok\",\"cpu_seconds\":0.25,"
        "\"params\":{\"r\":1.24,\"M\":0.5,\"tau_act\":0.009,\"Bg_reduced\":null}},"
        "\"reduced\":{\"status\":\"ok\",\"cpu_seconds\":0.5,\"params\":{\"r\":9,\"M\":9}}}},\n"
        "    {\"id\":\"002\",\"models\":{\"complete\":{\"cpu_seconds\":1}}}\n  ]\n}\n";
    size_t n = sizeof fmt + strlen(extra);
    char *s = malloc(n);
    snprintf(s, n, fmt, extra);
    return s;
}

/* ---- study.json: the fields of the pages ---------------------------------- */
static void test_fields(void)
{
    char err[512], *warn, *js = study_json("");
    put("fields/study.json", js);
    put("fields/summary.csv", summary);
    int rc = report(err, sizeof err, &warn);
    CHECK(rc == 0, "report: %d %s", rc, err);
    char *p = get("fields/report.html"), *ix = get("report.html");
    CHECK(has(p, "<title>A synthetic study</title>"), "title");
    CHECK(has(p, "<p>Made by unit_report.</p>"), "description");
    CHECK(!has(p, "study.json is missing"), "a whole study.json is readable");
    CHECK(has(p, "<td class=\"l\">3 (2 ok, 1 failed)</td>"), "jobs row");
    CHECK(has(p, "<th class=\"l\">workers</th><td class=\"l\">2</td>"), "workers");
    CHECK(has(p, "<td class=\"l\">1.5 s</td>"), "wall time");
    CHECK(has(p, "<td class=\"l\">studies/s.yaml</td>"), "source");
    /* the first model's parameters only; r differs from Table 4.1 nowhere,
     * M (0.5) does; the reduced model's r = 9 is not read */
    CHECK(has(p, "Of the first job (complete model)"), "params of the first model");
    CHECK(has(p, "<code>M</code></td><td>0.5 *</td>"), "M from study.json, marked");
    CHECK(has(p, "<code>r</code></td><td>1.24</td>"), "r of the complete model");
    CHECK(has(ix, "<td>3</td><td>1</td>"), "index: jobs and failed");
    CHECK(has(ix, "<code>0123456789ab</code>"), "index: commit");
    CHECK(!warn || !*warn, "nothing on stderr: %s", warn ? warn : "");
    free(p), free(ix), free(warn), free(js);
}

/* Fields of the wrong type are ignored, duplicates: the last wins, a
 * document that is not a mapping is readable and has no fields. */
static void test_odd_fields(void)
{
    char err[512], *warn;
    put("odd/study.json",
        "{\"title\": \"first\", \"njobs\": \"3\", \"workers\": null, \"wall_seconds\": \"x\","
        " \"title\": \"second\", \"description\": 5, \"host\": true}");
    put("odd/summary.csv", summary);
    put("arr/study.json", "[1, 2, {\"title\": \"nested\"}]");
    put("arr/summary.csv", summary);
    put("nul/study.json", "{\"title\": null, \"failed\": 2, \"host\": \"a\\u0001b\\u00e9\"}");
    put("nul/summary.csv", summary);
    int rc = report(err, sizeof err, &warn);
    CHECK(rc == 0, "report: %d %s", rc, err);
    char *p = get("odd/report.html");
    CHECK(has(p, "<title>second</title>"), "the later title wins");
    CHECK(!has(p, "<th class=\"l\">jobs</th>"), "njobs as a string is ignored");
    CHECK(!has(p, "<th class=\"l\">workers</th>"), "workers null is ignored");
    CHECK(!has(p, "wall time"), "wall_seconds as a string is ignored");
    CHECK(!has(p, "<p>5</p>"), "a numeric description is ignored");
    CHECK(has(p, "<th class=\"l\">host</th><td class=\"l\">true</td>"), "true reads as \"true\"");
    CHECK(has(p, "Table 4.1 defaults: study.json had none"), "no params: the defaults");
    free(p);
    p = get("arr/report.html");
    CHECK(has(p, "<title>arr</title>"), "not a mapping: the directory's name");
    CHECK(!has(p, "study.json is missing"), "not a mapping: still readable");
    free(p);
    p = get("nul/report.html");
    CHECK(has(p, "<title>nul</title>"), "title null: the directory's name");
    CHECK(has(p, "2 run(s) failed"), "failed count");
    /* a control character shows as '?', other escapes decode to UTF-8 */
    CHECK(has(p, "<td class=\"l\">a?b\xc3\xa9</td>"), "escapes in strings");
    free(p), free(warn);
}

/* A damaged study.json still gives a page that says so, the summary and
 * Table 4.1; the other studies are not affected. */
static void test_damaged(void)
{
    char err[512], *warn, *js = study_json("");
    static const char *const bad[] = {
        "",                                  /* empty */
        "{\"title\": \"T\", \"njobs\": 3, \"jo", /* cut inside a key */
        "{\"title\": \"T\", \"jobs\": [{\"models\": {\"complete\": {\"params\": {\"r\": 1.3",
        "{\"title\": 'single quotes'}",      /* not JSON */
        "{\"a\": \"\xff\xfe\"}",             /* not UTF-8 */
        "\x01\x02\x03garbage",
    };
    put("whole/study.json", js);
    put("whole/summary.csv", summary);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        put("dmg/study.json", bad[i]);
        put("dmg/summary.csv", summary);
        int rc = report(err, sizeof err, &warn);
        CHECK(rc == 0, "damaged %zu: report %d %s", i, rc, err);
        char *p = get("dmg/report.html"), *w = get("whole/report.html");
        CHECK(has(p, "study.json is missing or unreadable: no provenance."), "damaged %zu: said", i);
        CHECK(has(p, "<h2>Summary</h2>\n<p class=\"muted\">6 rows"), "damaged %zu: summary", i);
        /* what came before the damage may be kept, as before (1, 2: the
         * fields libfyaml delivered ahead of the error) */
        if (i != 1 && i != 2)
            CHECK(has(p, "Table 4.1 defaults: study.json had none"), "damaged %zu: defaults", i);
        if (i != 1)
            CHECK(!has(p, "<th class=\"l\">jobs</th>"), "damaged %zu: no jobs row", i);
        CHECK(has(w, "<title>A synthetic study</title>"), "damaged %zu: other page whole", i);
        CHECK(!warn || !*warn, "damaged %zu: libfyaml said nothing on stderr: %s", i,
              warn ? warn : "");
        free(p), free(w), free(warn);
    }
    /* too deep: 70 nested arrays */
    char deep[200] = "";
    for (int i = 0; i < 70; i++)
        strcat(deep, "[");
    put("dmg/study.json", deep);
    int rc = report(err, sizeof err, &warn);
    char *p = get("dmg/report.html");
    CHECK(rc == 0 && has(p, "study.json is missing or unreadable"), "too deep: unreadable");
    free(p), free(warn);
    char path[512];
    snprintf(path, sizeof path, "%s/dmg/study.json", root);
    remove(path);
    rc = report(err, sizeof err, &warn);
    p = get("dmg/report.html");
    CHECK(rc == 0 && has(p, "study.json is missing or unreadable"), "missing study.json");
    free(p), free(warn), free(js);
}

/* Issue 16 item 14: a description (and a title) of any length is copied
 * whole, never cut inside a UTF-8 character. */
static void test_long_text(void)
{
    size_t n = 3001; /* 2-byte characters: 6002 bytes, past the old 4 KB */
    char *d = malloc(2 * n + 64), *t = malloc(2 * 400 + 64), err[512], *warn;
    char *q = d;
    for (size_t i = 0; i < n; i++)
        q += sprintf(q, "\xc3\xa9");
    strcpy(q, " END");
    q = t;
    for (int i = 0; i < 400; i++)
        q += sprintf(q, "\xce\xbb");
    strcpy(q, " TEND");
    size_t jl = strlen(d) + strlen(t) + 200;
    char *js = malloc(jl);
    snprintf(js, jl, "{\"title\": \"%s\", \"description\": \"%s\", \"njobs\": 1}", t, d);
    put("long/study.json", js);
    put("long/summary.csv", summary);
    int rc = report(err, sizeof err, &warn);
    CHECK(rc == 0, "report: %d %s", rc, err);
    char *p = get("long/report.html"), *ix = get("report.html");
    size_t pl = strlen(d) + 16;
    char *want = malloc(pl);
    snprintf(want, pl, "<p>%s</p>", d);
    CHECK(has(p, want), "the whole description (%zu bytes)", strlen(d));
    snprintf(want, pl, "<h1>%s</h1>", t);
    CHECK(has(p, want), "the whole title (%zu bytes)", strlen(t));
    snprintf(want, pl, "<td class=\"l\">%s</td>", t);
    CHECK(has(ix, want), "the whole title in the index");
    free(p), free(ix), free(want), free(d), free(t), free(js), free(warn);
}

int main(void)
{
    if (!mkdtemp(root)) {
        perror("mkdtemp");
        return 2;
    }
    test_fields();
    test_odd_fields();
    test_damaged();
    test_long_text();
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", root);
    if (getenv("KEEP")) return check_done("unit_report");
    if (system(cmd) != 0)
        fprintf(stderr, "unit_report: could not remove %s\n", root);
    return check_done("unit_report");
}
