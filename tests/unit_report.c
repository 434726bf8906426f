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
    /* 0.25 + 0.5 + 1 over both models and both jobs */
    CHECK(has(p, "<th class=\"l\">CPU time of the runs</th><td class=\"l\">1.75 s</td>"),
          "CPU time: the sum of every cpu_seconds");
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
    put("nul/study.json", "{\"title\": null, \"failed\": 2, \"host\": \"a\\u0001b\\u00e9\\u0000c\"}");
    put("nul/summary.csv", summary);
    /* cpu_seconds: null for a job not run, which the sum skips; a sum of 0 is shown */
    put("cpunull/study.json", "{\"jobs\": [{\"models\": {\"complete\": {\"cpu_seconds\": null},"
                              " \"reduced\": {\"cpu_seconds\": 2}}}, {\"models\": {\"complete\":"
                              " {\"cpu_seconds\": null}}}]}");
    put("cpunull/summary.csv", summary);
    put("cpuallnull/study.json", "{\"jobs\": [{\"models\": {\"complete\": {\"cpu_seconds\": null}}}]}");
    put("cpuallnull/summary.csv", summary);
    put("cpuzero/study.json", "{\"jobs\": [{\"models\": {\"complete\": {\"cpu_seconds\": 0}}}]}");
    put("cpuzero/summary.csv", summary);
    int rc = report(err, sizeof err, &warn);
    CHECK(rc == 0, "report: %d %s", rc, err);
    char *p = get("odd/report.html");
    CHECK(has(p, "<title>second</title>"), "the later title wins");
    CHECK(!has(p, "<th class=\"l\">jobs</th>"), "njobs as a string is ignored");
    CHECK(!has(p, "<th class=\"l\">workers</th>"), "workers null is ignored");
    CHECK(!has(p, "wall time"), "wall_seconds as a string is ignored");
    CHECK(!has(p, "<p>5</p>"), "a numeric description is ignored");
    CHECK(has(p, "<th class=\"l\">host</th><td class=\"l\">true</td>"), "true reads as \"true\"");
    CHECK(!has(p, "CPU time"), "no cpu_seconds: no CPU time row");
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
    CHECK(has(p, "<td class=\"l\">a?b\xc3\xa9?c</td>"), "escapes in strings (NUL too)");
    free(p);
    static const char cpu_row[] = "<th class=\"l\">CPU time of the runs</th><td class=\"l\">";
    char want[200];
    p = get("cpunull/report.html");
    snprintf(want, sizeof want, "%s2 s</td>", cpu_row);
    CHECK(has(p, want), "CPU time: nulls skipped, the numbers summed");
    free(p);
    p = get("cpuallnull/report.html");
    CHECK(p && !has(p, "CPU time"), "CPU time: only nulls, no row");
    free(p);
    p = get("cpuzero/report.html");
    snprintf(want, sizeof want, "%s0 s</td>", cpu_row);
    CHECK(has(p, want), "CPU time: a sum of 0 is shown");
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

/* ---- notes: paragraphs, emphasis, placeholders ---------------------------- */

/* A JSON string of the C string s (quotes, backslashes, newlines escaped). */
static char *jstr(const char *s)
{
    char *o = malloc(2 * strlen(s) + 3), *q = o;
    *q++ = '"';
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            *q++ = '\\', *q++ = *s;
        else if (*s == '\n')
            *q++ = '\\', *q++ = 'n';
        else if (*s == '\t')
            *q++ = '\\', *q++ = 't';
        else
            *q++ = *s;
    }
    *q++ = '"';
    *q = 0;
    return o;
}

/* The page of study dir with notes text, and what was said on stderr. */
static char *notes_page(const char *dir, const char *text, int params, char **warn)
{
    char err[512], rel[128], *js, *q = jstr(text);
    size_t n = strlen(q) + 32;
    char *extra = malloc(n);
    snprintf(extra, n, "  \"notes\": %s,\n", q);
    js = study_json(extra);
    if (!params) { /* no parameters anywhere: cut the jobs */
        char *jobs = strstr(js, "  \"jobs\"");
        strcpy(jobs, "  \"jobs\": []\n}\n");
    }
    snprintf(rel, sizeof rel, "%s/study.json", dir);
    put(rel, js);
    snprintf(rel, sizeof rel, "%s/summary.csv", dir);
    put(rel, summary);
    int rc = report(err, sizeof err, warn);
    CHECK(rc == 0, "%s: report %d %s", dir, rc, err);
    snprintf(rel, sizeof rel, "%s/report.html", dir);
    free(q), free(extra), free(js);
    return get(rel);
}

/* Each placeholder alone in a paragraph: want is the paragraph's HTML. */
static void one(const char *ph, const char *want, const char *warn_has)
{
    char *warn, para[600];
    char *p = notes_page("one", ph, 1, &warn);
    snprintf(para, sizeof para, "<p class=\"note\">%s</p>\n", want);
    CHECK(has(p, para), "%s: want %s", ph, para);
    if (warn_has)
        CHECK(has(warn, warn_has), "%s: warning with '%s', got '%s'", ph, warn_has,
              warn ? warn : "");
    else
        CHECK(!warn || !*warn, "%s: no warning, got '%s'", ph, warn);
    free(p), free(warn);
}

/* A placeholder alone that must be shown as missing, warned with why. */
static void missing(const char *ph, const char *why)
{
    char want[600];
    snprintf(want, sizeof want, "<span class=\"fail\">[?%.*s]</span>", (int)strlen(ph) - 2, ph + 1);
    one(ph, want, why);
}

static void test_notes(void)
{
    char *warn, want[700];
    /* the summary's values (see summary[] above) */
    one("{max:peak_velocity:model=complete|0f} deg/s", "474 deg/s", NULL);
    one("{max:peak_velocity:model=reduced}", "406", NULL); /* the failed row is skipped */
    one("{min:peak_velocity}", "372", NULL);
    one("{min:peak_velocity|4g}", "371.9", NULL);
    one("{value:amplitude_target:job=002}", "9", NULL);
    one("{value:amplitude_target:job=2}", "9", NULL); /* numbers compare as numbers */
    one("{value:pulse_width:job=001,model=complete|ms}", "11.6", NULL);
    one("{value:peak_velocity:job!=001,model=complete|0f}", "474", NULL);
    one("{value:message:model=reduced,status=failed}", "no matched width", NULL);
    one("{reach:input.amplitude:peak_velocity:0.99:model=complete}", "9", NULL);
    one("{reach:input.amplitude:peak_velocity:0.5}", "5", NULL);
    /* study.json: the first job's parameters (M set, Bg_reduced derived) and input */
    one("{param:tau_act|ms} ms", "9 ms", NULL);
    one("{param:M}", "0.5", NULL);
    one("{param:Bg_reduced|4g}", "0.1358", NULL);
    one("{input:pulse_ag}", "1", NULL);
    one("{input:pulse_width}", "matched", NULL);
    one("{relation:Fpe(lmp):printed}", "3", NULL);
    one("{relation:Fpe(lmp):derived|2f}", "2.31", NULL);
    one("{relation:Fact(lmp):residual|3g}", "1.33", NULL);
    one("{rest:1:0|1f}", "36.0", NULL);
    one("{rest:0.17:0.17|1f}", "0.0", NULL); /* equal activations rest at primary position */
    /* missing values and mistakes: shown and warned, never dropped */
    one("a {value:peak_velocity:model=complete|0f} b",
        "a <span class=\"fail\">[?value:peak_velocity:model=complete|0f]</span> b",
        "notes: {value:peak_velocity:model=complete|0f}: the rows that match differ ('406', '474')");
    missing("{value:peak_velocity:job=003}", "differ");
    missing("{value:peak_velocity:job=004}", "no row matches");
    missing("{bogus:x}", "unknown kind 'bogus'");
    missing("{}", "unknown kind ''");
    missing("{max:nocol}", "no column 'nocol' in summary.csv");
    missing("{max:peak_velocity:nocol=1}", "no column 'nocol'");
    missing("{max:peak_velocity:model}", "bad filter 'model'");
    missing("{max:peak_velocity|zz}", "bad format 'zz'");
    missing("{max}", "max takes 1 to 2 arguments");
    missing("{max:message}", "no number in column");
    missing("{param:nope}", "no parameter 'nope'");
    missing("{input:nope}", "no jobs[0].input.nope");
    missing("{relation:l:derived}", "more than one relation");
    missing("{relation:Fpe:size}", "not printed, derived or residual");
    missing("{rest:2:0}", "activations must be numbers");
    missing("{reach:input.amplitude:peak_velocity:2}", "FRACTION '2'");
    one("end {max:peak", "end <span class=\"fail\">[?max:peak]</span>", "no closing '}'");
    /* the warning names the study.json */
    snprintf(want, sizeof want, "saccade: report: %s/one/study.json: notes: {bogus:x}: ", root);
    missing("{bogus:x}", want);
    /* Markdown-ish text: paragraphs, emphasis, escapes, HTML escaped */
    one("a *b* c", "a <em>b</em> c", NULL);
    one("2 * 3 = 6", "2 * 3 = 6", NULL);
    one("\\*not\\* \\{literal\\} a\\\\b", "*not* {literal} a\\b", NULL);
    one("<b>&amp;\"'", "&lt;b&gt;&amp;amp;\"'", NULL); /* element text: quotes as written */
    one("{max:peak_velocity:model=complete|0f}<script>", "474&lt;script&gt;", NULL);
    char *p = notes_page("paras", "  line one\nline two  \n\n \t\npara *two*\n\n\n", 1, &warn);
    CHECK(has(p, "<h2>Notes</h2>\n<p class=\"note fail\">1 run(s) failed;"), "failed note first");
    CHECK(has(p, "<p class=\"note\">line one line two</p>\n<p class=\"note\">para <em>two</em></p>\n"
                 "<h2>Summary</h2>"), "two paragraphs, then the summary");
    free(p), free(warn);
    /* parameters the study.json does not have: missing, warned */
    p = notes_page("noparams", "{param:M} {rest:1:0}", 0, &warn);
    CHECK(has(p, "<span class=\"fail\">[?param:M]</span> <span class=\"fail\">[?rest:1:0]</span>"),
          "no params: both missing");
    CHECK(has(warn, "study.json has no parameters"), "no params: warned");
    free(p), free(warn);
    /* empty notes: the section only for the failed runs; without failures none */
    p = notes_page("empty", " \n", 1, &warn);
    CHECK(has(p, "<h2>Notes</h2>\n<p class=\"note fail\">1 run(s) failed;"), "empty: failed note");
    free(p), free(warn);
    char *js = study_json("  \"notes\": \"\",\n");
    char *f = strstr(js, "\"failed\": 1");
    f[10] = '0';
    put("empty/study.json", js);
    char err[512];
    report(err, sizeof err, &warn);
    p = get("empty/report.html");
    CHECK(p && !has(p, "<h2>Notes</h2>"), "empty notes, no failures: no section");
    free(p), free(warn), free(js);
    /* no "notes" key: as empty notes, the section only for the failed runs */
    p = get("fields/report.html");
    CHECK(has(p, "<h2>Notes</h2>\n<p class=\"note fail\">1 run(s) failed; they are the empty rows "
                 "of the summary and the gaps in the metric plots (see study.json for the "
                 "messages).</p>\n<h2>Summary</h2>"),
          "no notes key: the failed runs only");
    free(p);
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
    test_notes();
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", root);
    if (getenv("KEEP")) return check_done("unit_report");
    if (system(cmd) != 0)
        fprintf(stderr, "unit_report: could not remove %s\n", root);
    return check_done("unit_report");
}
