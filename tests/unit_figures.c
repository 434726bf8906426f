/* unit_figures.c - every figure kind renders a PNG of the right size from
 * small real runs; fig_validate rejects bad kinds and options at FILE:LINE:COL. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "out/figures.h"
#include "out/fig_impl.h"
#include "run/fit_study.h"

#include <sys/stat.h>

/* A fit study (issue 14) drawing every fit-* kind: the complete model on
 * the shipped GazeBase excerpt (tests/data/gazebase/, CC BY 4.0). */
static const char fit_good[] =
    "name: f\ntitle: f\nmodels: [complete]\n"
    "fit:\n  recording: {file: tests/data/gazebase/hss-excerpt.csv, time: n, time_unit: ms, x: x}\n"
    "  labels: {column: lab, saccade: 2}\n"
    "outputs:\n  figures:\n"
    "    - {kind: fit-overlay, name: ov}\n"
    "    - {kind: fit-main-sequence, name: ms, width: 1200}\n"
    "    - {kind: fit-params, name: fp}\n";

#include <webp/demux.h>

/* The LeakSanitizer suppression of OSMesa's own state is in gl_osmesa.c. */

static const char good[] =
    "name: figs\n"
    "title: every kind\n"
    "time: {end: 0.08, dt: 0.0005}\n"
    "sweep:\n"
    "  grid:\n"
    "    input.amplitude: [5, 10]\n"
    "  zip:\n"
    "    input.width_error: [0, 0.002, 0]\n"
    "    input.height_error: [0, 0, 0.1]\n"
    "outputs:\n"
    "  figures:\n"
    "    - {kind: trajectory, name: traj}\n"
    "    - {kind: velocity, name: vel, select: {input.amplitude: 10}}\n"
    "    - {kind: phase, name: phase, model: complete}\n"
    "    - {kind: force, name: force, select: {input.amplitude: 5, input.width_error: 0}}\n"
    "    - {kind: activation, name: act, select: {input.amplitude: 5, input.width_error: 0,"
    " input.height_error: 0}, model: complete}\n"
    "    - {kind: overlay, name: ov, y: Ft1, width: 640, height: 480}\n"
    "    - {kind: four-panel, name: four, select: {input.amplitude: 10, input.width_error: 0,"
    " input.height_error: 0}, model: reduced, t_max: 0.06}\n"
    "    - {kind: metric, name: met, x: input.amplitude, reference: main-sequence,"
    " select: {input.width_error: 0, input.height_error: 0}, y: [peak_velocity, duration]}\n"
    "    - {kind: sensitivity, name: sens, x: input.amplitude,"
    " select: {input.width_error: 0, input.height_error: 0}}\n"
    "    - {kind: curves, name: c1, which: force-length}\n"
    "    - {kind: curves, name: c2, which: force-velocity}\n"
    "    - {kind: curves, name: c4, which: tendon}\n"
    "    - {kind: curves, name: c5, which: passive}\n"
    "    - {kind: glissade, name: gl, select: {input.amplitude: 10}, model: complete}\n"
    /* the eye figures (fig_eye.c): 2.1, 2.2, the runs at 0 and 20 ms, and
     * the animation whose first and last frames those are */
    "    - {kind: eye3d, name: e21, theta: 12, width: 320, height: 240, samples: 0}\n"
    "    - {kind: plant-schematic, name: e22, values: true, width: 800, height: 360}\n"
    "    - {kind: eye3d, name: eyet0, time: 0, select: {input.amplitude: 10, input.width_error: 0,"
    " input.height_error: 0}, width: 640, height: 320, t_max: 0.06, color: force}\n"
    "    - {kind: eye3d, name: eyet2, time: 0.02, select: {input.amplitude: 10, input.width_error: 0,"
    " input.height_error: 0}, width: 640, height: 320, t_max: 0.06, color: force}\n"
    "    - {kind: eye3d-animation, name: anim, select: {input.amplitude: 10, input.width_error: 0,"
    " input.height_error: 0}, width: 640, height: 320, t_max: 0.06, color: force, frames: 3,"
    " duration: 0.03, strip: true}\n";

static const struct { const char *name; int w, h; } expect[] = {
    {"traj", 1200, 900}, {"vel", 1200, 900}, {"phase", 1200, 900}, {"force", 1800, 750},
    {"act", 1200, 900}, {"ov", 640, 480}, {"four", 1600, 1200}, {"met", 1100, 1200},
    {"sens", 1800, 650}, {"c1", 1200, 900}, {"c2", 1200, 900}, {"c4", 1200, 900},
    {"c5", 1200, 900}, {"gl", 1800, 800},
    {"e21", 320, 240}, {"e22", 800, 360}, {"eyet0", 640, 320}, {"eyet2", 640, 320}};

/* The global sensitivity kinds (issue 13) need their designs. */
static const char good_sobol[] =
    "name: figs\ntitle: sobol figures\ninput: {amplitude: 10}\nsolver: {rtol: 1e-6}\n"
    "sweep:\n  sobol:\n    N: 128\n    params:\n"
    "      params.M: {from: 0.6, to: 0.9}\n      params.Fmax: {from: 75, to: 125, scale: log}\n"
    "analysis: {metrics: [peak_velocity, duration], bootstrap: 50}\n"
    "outputs:\n  figures:\n    - {kind: sobol, name: sobol}\n"
    "    - {kind: sobol-convergence, name: conv, y: duration, model: complete}\n";
static const char good_morris[] =
    "name: figs\ntitle: morris figures\ninput: {amplitude: 10}\nsolver: {rtol: 1e-6}\n"
    "sweep:\n  morris:\n    trajectories: 4\n    params:\n"
    "      params.M: {from: 0.6, to: 0.9}\n      params.Fmax: {from: 75, to: 125, scale: log}\n"
    "outputs:\n  figures:\n    - {kind: morris, name: morris, y: [peak_velocity]}\n";

static int text_study;
static void on_text(void *user, const char *key, const char *value)
{
    (void)user;
    if (!strcmp(key, "Study") && !strcmp(value, "figs"))
        text_study = 1;
}

/* ---- the eye animation (fig_eye.c) ------------------------------------------ */

/* anim.webp of test_render's study: 3 frames of 640 x 320, each shown
 * 10 x 30 ms / 3 = 100 ms (real time / 10), the first (t = 0) and the last
 * (t = 20 ms) equal to the eye3d PNGs at those times, pixel for pixel
 * (lossless WebP, one drawing function); the strip's PNGs equal the frames. */
static void check_eye_animation(const char *dir)
{
    char path[512];
    FILE *f;
    snprintf(path, sizeof path, "%s/anim.webp", dir);
    CHECK((f = fopen(path, "rb")) != NULL, "%s exists", path);
    if (!f)
        return;
    static unsigned char buf[8 << 20];
    size_t len = fread(buf, 1, sizeof buf, f);
    fclose(f);
    WebPAnimDecoderOptions o;
    WebPAnimDecoderOptionsInit(&o);
    o.color_mode = MODE_RGBA;
    WebPData data = {buf, len};
    WebPAnimDecoder *dec = WebPAnimDecoderNew(&data, &o);
    WebPAnimInfo info;
    CHECK(dec && WebPAnimDecoderGetInfo(dec, &info), "%s decodes", path);
    if (!dec)
        return;
    CHECK(info.frame_count == 3 && info.canvas_width == 640 && info.canvas_height == 320,
          "anim: %u frames %ux%u, want 3 of 640x320", info.frame_count, info.canvas_width, info.canvas_height);
    int k = 0, ts_prev = 0;
    uint8_t *px;
    int ts;
    while (WebPAnimDecoderHasMoreFrames(dec) && WebPAnimDecoderGetNext(dec, &px, &ts)) {
        CHECK(ts - ts_prev == 100, "anim: frame %d shown %d ms, want 100", k, ts - ts_prev);
        ts_prev = ts;
        /* the strip's PNG of this frame, and the eye3d PNG at its time */
        const char *same[2] = {NULL, NULL};
        char strip[512], eye[512];
        snprintf(strip, sizeof strip, "%s/anim-frames/%03d.png", dir, k);
        same[0] = strip;
        if (k == 0 || k == 2) {
            snprintf(eye, sizeof eye, "%s/%s.png", dir, k == 0 ? "eyet0" : "eyet2");
            same[1] = eye;
        }
        for (int q = 0; q < 2 && same[q]; q++) {
            rnd_canvas c = {0};
            long nd = -1;
            if (rnd_png_read_file(same[q], &c, NULL, NULL) == 0 && c.w == 640 && c.h == 320) {
                nd = 0;
                for (int y = 0; y < c.h; y++)
                    for (int x = 0; x < c.w; x++)
                        nd += memcmp(rnd_canvas_at(&c, x, y), px + 4 * ((size_t)y * 640 + (size_t)x), 3) != 0;
            }
            CHECK(nd == 0, "anim frame %d vs %s: %ld pixels differ (-1: unreadable or not 640x320)", k, same[q], nd);
            rnd_canvas_release(&c);
        }
        unlink(strip);
        k++;
    }
    CHECK(k == 3, "anim: %d frames decoded", k);
    WebPAnimDecoderDelete(dec);
    unlink(path);
    snprintf(path, sizeof path, "%s/anim-frames", dir);
    CHECK(rmdir(path) == 0, "the strip holds the 3 frames and nothing else");
}

/* Bad eye figures at draw time: over the GL limit (8 samples where llvmpipe
 * has 4) the error names the option at its place, and nothing is written. */
static void check_eye_gl_limit(void)
{
    static const char text[] = "name: lim\ntitle: lim\n"
                               "outputs:\n  figures:\n"
                               "    - {kind: eye3d, name: big, samples: 8}\n"
                               "    - {kind: eye3d-animation, name: anim, samples: 8, frames: 2, strip: true}\n";
    char err[1024], dir[] = "/tmp/unit_figures.XXXXXX", path[256];
    study *s = NULL;
    if (study_load_string("lim.yaml", text, sizeof text - 1, 0, &s, err, sizeof err) != 0 ||
        fig_validate(s, err, sizeof err) != 0 || !mkdtemp(dir)) {
        CHECK(0, "lim.yaml: %s", err);
        study_free(s);
        return;
    }
    sim_result res[2];
    trj_traj *tr[2] = {trj_new(256), trj_new(256)};
    fig_run runs[2];
    for (int m = 0; m < 2; m++) {
        sim_run(&s->jobs[0].cfg, m, &res[m], tr[m]);
        runs[m] = (fig_run){&s->jobs[0], m, &res[m], tr[m]};
    }
    int rc = fig_render_study(s, runs, 2, dir, err, sizeof err);
    CHECK(rc == FIG_EOPTION && strstr(err, "lim.yaml:5:") && strstr(err, "samples") && strstr(err, "GL limit"),
          "samples 8: rc %d: %s", rc, err);
    const char *names[] = {"big.png", "anim.webp", "anim-frames/000.png", "anim-frames"};
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        CHECK(access(path, F_OK) != 0, "over the GL limit: %s not written", names[i]);
    }
    rmdir(dir);
    trj_free(tr[0]);
    trj_free(tr[1]);
    study_free(s);
}

static void test_render(void)
{
    char err[1024], dir[] = "/tmp/unit_figures.XXXXXX";
    study *s = NULL;
    int rc = study_load_string("good.yaml", good, sizeof good - 1, 0, &s, err, sizeof err);
    CHECK(rc == 0, "load: %s", err);
    if (rc)
        return;
    CHECK(fig_validate(s, err, sizeof err) == 0, "validate: %s", err);
    CHECK(fig_needs_trajectories(s) == 1, "needs trajectories");
    size_t n = 0;
    fig_run *runs = calloc(s->njobs * 2, sizeof *runs);
    sim_result *res = calloc(s->njobs * 2, sizeof *res);
    trj_traj **tr = calloc(s->njobs * 2, sizeof *tr);
    for (size_t j = 0; j < s->njobs; j++)
        for (int m = 0; m < SIM_NMODELS; m++) {
            /* every other run without a trajectory: the module simulates it again */
            tr[n] = n % 2 ? NULL : trj_new(256);
            sim_run(&s->jobs[j].cfg, m, &res[n], tr[n]);
            runs[n] = (fig_run){&s->jobs[j], m, &res[n], tr[n]};
            n++;
        }
    CHECK(mkdtemp(dir) != NULL, "mkdtemp");
    rc = fig_render_study(s, runs, n, dir, err, sizeof err);
    CHECK(rc == 0, "render: %d %s", rc, err);
    check_eye_animation(dir);
    for (size_t i = 0; i < sizeof expect / sizeof expect[0]; i++) {
        char path[256];
        rnd_canvas c = {0};
        snprintf(path, sizeof path, "%s/%s.png", dir, expect[i].name);
        text_study = 0;
        rc = rnd_png_read_file(path, &c, on_text, NULL);
        CHECK(rc == 0, "%s: read back: %d", path, rc);
        CHECK(c.w == expect[i].w && c.h == expect[i].h, "%s: %dx%d, expected %dx%d", path, c.w,
              c.h, expect[i].w, expect[i].h);
        CHECK(text_study, "%s: Study metadata", path);
        rnd_canvas_release(&c);
        unlink(path);
    }
    const char *csvs[] = {"sens.csv", "gl.csv"};
    for (int i = 0; i < 2; i++) {
        char path[256], line[256];
        snprintf(path, sizeof path, "%s/%s", dir, csvs[i]);
        FILE *f = fopen(path, "r");
        int lines = 0;
        CHECK(f != NULL, "%s exists", path);
        while (f && fgets(line, sizeof line, f))
            lines++;
        CHECK(lines >= 3, "%s: %d lines", path, lines);
        if (f)
            fclose(f);
        unlink(path);
    }
    rmdir(dir);
    for (size_t i = 0; i < n; i++)
        trj_free(tr[i]);
    free(tr);
    free(res);
    free(runs);
    study_free(s);
}

/* sobol, sobol-convergence and morris from real runs: the PNGs with their
 * sizes (rows of metrics, columns of models), and a failed run that makes
 * the analysis refuse leaves the figure out without an error. */
static void render_gsa(const char *text, size_t len, const char *const *names, const int *wh,
                       size_t nnames, int fail_job)
{
    char err[1024], dir[] = "/tmp/unit_figures_gsa.XXXXXX";
    study *s = NULL;
    int rc = study_load_string("gsa.yaml", text, len, 0, &s, err, sizeof err);
    CHECK(rc == 0, "load: %s", err);
    if (rc)
        return;
    CHECK(fig_validate(s, err, sizeof err) == 0, "validate: %s", err);
    CHECK(fig_needs_trajectories(s) == 0, "no trajectories needed");
    size_t n = 0;
    fig_run *runs = calloc(s->njobs * 2, sizeof *runs);
    sim_result *res = calloc(s->njobs * 2, sizeof *res);
    for (size_t j = 0; j < s->njobs; j++)
        for (int m = 0; m < SIM_NMODELS; m++) {
            sim_run(&s->jobs[j].cfg, m, &res[n], NULL);
            if ((int)j == fail_job)
                res[n].status = SIM_FAILSOLVER;
            runs[n] = (fig_run){&s->jobs[j], m, &res[n], NULL};
            n++;
        }
    CHECK(mkdtemp(dir) != NULL, "mkdtemp");
    rc = fig_render_study(s, runs, n, dir, err, sizeof err);
    CHECK(rc == 0, "render: %d %s", rc, err);
    for (size_t i = 0; i < nnames; i++) {
        char path[256];
        rnd_canvas c = {0};
        snprintf(path, sizeof path, "%s/%s.png", dir, names[i]);
        rc = rnd_png_read_file(path, &c, NULL, NULL);
        if (fail_job >= 0) {
            CHECK(rc != 0, "%s: not drawn when the analysis refuses", path);
            continue;
        }
        CHECK(rc == 0 && c.w == wh[2 * i] && c.h == wh[2 * i + 1], "%s: %dx%d, expected %dx%d",
              path, c.w, c.h, wh[2 * i], wh[2 * i + 1]);
        rnd_canvas_release(&c);
        unlink(path);
    }
    rmdir(dir);
    free(res);
    free(runs);
    study_free(s);
}

static void test_render_gsa(void)
{
    static const char *const sn[] = {"sobol", "conv"}, *const mn[] = {"morris"};
    /* sobol: 2 models x 2 metrics, 760 a column, 120 + 40 D a row; conv: 1 x 1 */
    static const int swh[] = {1520, 120 + 40 * 2 * 2, 760, 140 + 460}, mwh[] = {1520, 120 + 520};
    render_gsa(good_sobol, sizeof good_sobol - 1, sn, swh, 2, -1);
    render_gsa(good_morris, sizeof good_morris - 1, mn, mwh, 1, -1);
    render_gsa(good_sobol, sizeof good_sobol - 1, sn, swh, 2, 3);
}

/* A bad figure: the message names the file, line and column. */
static void bad(const char *figure, const char *want_pos, const char *want_text)
{
    char text[1024], err[1024] = "";
    study *s = NULL;
    snprintf(text, sizeof text,
             "name: bad\ntitle: bad\nsweep:\n  grid:\n    input.amplitude: [5, 10]\n"
             "outputs:\n  figures:\n    - %s\n", figure);
    int rc = study_load_string("bad.yaml", text, strlen(text), 0, &s, err, sizeof err);
    CHECK(rc == 0, "load %s: %s", figure, err);
    if (rc)
        return;
    rc = fig_validate(s, err, sizeof err);
    CHECK(rc == FIG_EOPTION, "%s: rc %d", figure, rc);
    CHECK(!strncmp(err, want_pos, strlen(want_pos)), "%s: '%s' does not start with '%s'", figure,
          err, want_pos);
    CHECK(strstr(err, want_text) != NULL, "%s: '%s' lacks '%s'", figure, err, want_text);
    study_free(s);
}

static void test_validate(void)
{
    bad("{kind: four-panle, name: a}", "bad.yaml:8:7:", "did you mean 'four-panel'");
    /* nothing close: the accepted names, never an empty "(did you mean ?)" */
    bad("{kind: zzzzzzzzzzzz, name: a}", "bad.yaml:8:7:", "(kinds: trajectory, velocity,");
    bad("{kind: trajectory, name: a, qqqqqqqqq: 1}", "bad.yaml:8:46:",
        "(options: select, model, width");
    bad("{kind: trajectory, name: a, colour: red}", "bad.yaml:8:43:", "unknown option 'colour'");
    bad("{kind: metric, name: a, y: speed, x: input.amplitude}", "bad.yaml:8:34:",
        "'speed' is not a metric");
    bad("{kind: metric, name: a, y: duration}", "bad.yaml:8:7:", "needs 'x: PATH'");
    bad("{kind: metric, name: a, y: duration, x: params.M}", "bad.yaml:8:47:", "not swept");
    bad("{kind: four-panel, name: a}", "bad.yaml:8:", "one run");
    bad("{kind: velocity, name: a, select: {input.amplitude: 7}}", "bad.yaml:8:41:",
        "selects no job");
    bad("{kind: curves, name: a, which: stiffness}", "bad.yaml:8:38:", "not one of");
    bad("{kind: overlay, name: a, y: speed}", "bad.yaml:8:35:", "not a trajectory column");
    bad("{kind: trajectory, name: a, width: 5}", "bad.yaml:8:42:", "out of range");
    /* the eye figures */
    bad("{kind: eye3d, name: a, theta: 60}", "bad.yaml:8:37:", "60 is out of range [-50, 50]");
    bad("{kind: eye3d, name: a, theta: -50.5}", "bad.yaml:8:37:", "out of range [-50, 50]");
    bad("{kind: eye3d, name: a, thetta: 5}", "bad.yaml:8:38:", "unknown option 'thetta' for kind 'eye3d'");
    bad("{kind: eye3d, name: a, theta: 5, time: 0.01}", "bad.yaml:8:37:", "'theta' and 'time'");
    bad("{kind: eye3d, name: a, color: force}", "bad.yaml:8:37:", "needs a run");
    bad("{kind: eye3d, name: a, time: 5}", "bad.yaml:8:36:", "after the end of the runs");
    bad("{kind: eye3d, name: a, time: 0.01, samples: 3}", "bad.yaml:8:51:", "0, 2, 4 or 8");
    bad("{kind: eye3d, name: a, time: 0.01, run: '9'}", "bad.yaml:8:47:", "not a job id");
    bad("{kind: eye3d-animation, name: a, frames: 0}", "bad.yaml:8:48:", "not an integer in [1, 2000]");
    bad("{kind: eye3d-animation, name: a, frames: 2001}", "bad.yaml:8:48:", "not an integer in [1, 2000]");
    bad("{kind: eye3d-animation, name: a, frames: 2.5}", "bad.yaml:8:48:", "not an integer");
    bad("{kind: eye3d-animation, name: a, fps: 10, slowdown: 2}", "bad.yaml:8:", "'fps' and 'slowdown'");
    bad("{kind: eye3d-animation, name: a, duration: 1}", "bad.yaml:8:50:", "after the end of the runs");
    bad("{kind: eye3d-animation, name: a, model: [complete, reduced], select: {input.amplitude: [5, 10]},"
        " width: 9000}", "bad.yaml:8:", "out of range");
    bad("{kind: eye3d-animation, name: a, strip: yes}", "bad.yaml:8:47:", "not one of true, false");
    bad("{kind: plant-schematic, name: a, values: 1}", "bad.yaml:8:48:", "not one of true, false");
    bad("{kind: plant-schematic, name: a, theta: 1}", "bad.yaml:8:", "unknown option 'theta'");
    check_eye_gl_limit();
}

/* The figure metric names come from the metric table (sim.h): every column
 * with an axis label is accepted as y of a metric figure and named in the
 * message for a bad one; the others (settings without a label, counts, CPU
 * time) are refused. */
static void test_metric_names(void)
{
    char text[1024], err[1024];
    for (size_t i = 0; i < SIM_NMETRICS; i++) {
        const sim_metric_info *c = &sim_metric_table[i];
        study *s = NULL;
        snprintf(text, sizeof text,
                 "name: m\ntitle: m\nsweep:\n  grid:\n    input.amplitude: [5, 10]\n"
                 "outputs:\n  figures:\n    - {kind: metric, name: a, x: input.amplitude, y: %s}\n",
                 c->name);
        int rc = study_load_string("m.yaml", text, strlen(text), 0, &s, err, sizeof err);
        CHECK(rc == 0, "load %s: %s", c->name, err);
        if (rc)
            continue;
        rc = fig_validate(s, err, sizeof err);
        CHECK((rc == 0) == (c->label != NULL), "y: %s: rc %d (%s)", c->name, rc, rc ? err : "");
        study_free(s);
        /* and the list in the message of a bad name */
        size_t l = strlen(c->name);
        s = NULL;
        snprintf(text, sizeof text,
                 "name: m\ntitle: m\nsweep:\n  grid:\n    input.amplitude: [5, 10]\n"
                 "outputs:\n  figures:\n    - {kind: metric, name: a, x: input.amplitude, y: nope}\n");
        if (study_load_string("m.yaml", text, strlen(text), 0, &s, err, sizeof err) == 0 &&
            fig_validate(s, err, sizeof err) == FIG_EOPTION) {
            const char *list = strstr(err, "(one of ");
            int listed = 0;
            for (const char *p = list; p && (p = strstr(p, c->name)); p++)
                if (p[-1] == ' ' && (p[l] == ',' || p[l] == ')'))
                    listed = 1;
            CHECK(list && listed == (c->label != NULL), "'%s' %s the list: %s", c->name,
                  c->label ? "in" : "not in", err);
        } else
            CHECK(0, "y: nope is refused");
        study_free(s);
    }
}

/* The kind table covers every kind: each row has options, a check and a
 * draw function, names are unique and found by fig_kind_find (the one list
 * fig_validate accepts: any other name is refused), the trajectory flag is
 * what fig_needs_trajectories reports, and test_render's study draws every
 * row. */
static void test_kind_table(void)
{
    char gerr[1024];
    study *all = NULL, *fit = NULL;
    CHECK(study_load_string("good.yaml", good, sizeof good - 1, 0, &all, gerr, sizeof gerr) == 0,
          "load: %s", gerr);
    CHECK(study_load_string("fit.yaml", fit_good, sizeof fit_good - 1, 0, &fit, gerr,
                            sizeof gerr) == 0, "load fit: %s", gerr);
    CHECK(fig_nkinds > 0 && fig_kind_name(fig_nkinds) == NULL, "%zu kinds", fig_nkinds);
    for (size_t k = 0; k < fig_nkinds; k++) {
        const fig_kind *row = &fig_kinds[k];
        CHECK(row->name && row->name[0], "row %zu has a name", k);
        CHECK(row->options && row->check && row->draw, "%s: options, check and draw", row->name);
        CHECK(fig_kind_find(row->name) == row && !strcmp(fig_kind_name(k), row->name),
              "%s found at its row", row->name);
        for (size_t q = 0; q < k; q++)
            CHECK(strcmp(fig_kinds[q].name, row->name), "%s listed twice", row->name);
        /* a study with this kind alone: known, and keeps trajectories iff drawn from them */
        char text[512], err[1024];
        study *s = NULL;
        snprintf(text, sizeof text,
                 "name: k\ntitle: k\nsweep:\n  grid:\n    input.amplitude: [5, 10]\n"
                 "outputs:\n  figures:\n    - {kind: %s, name: a}\n", row->name);
        if (study_load_string("k.yaml", text, strlen(text), 0, &s, err, sizeof err) != 0) {
            CHECK(0, "load %s: %s", row->name, err);
            continue;
        }
        err[0] = 0;
        fig_validate(s, err, sizeof err);
        CHECK(!strstr(err, "unknown figure kind"), "%s is a kind: %s", row->name, err);
        /* the sensitivity kinds refuse a study without their design, by name */
        if (strstr(row->name, "sobol") || !strcmp(row->name, "morris"))
            CHECK(strstr(err, "needs a study with 'sweep: ") != NULL, "%s on a grid: %s", row->name, err);
        CHECK(fig_needs_trajectories(s) == row->needs_trajectories, "%s: needs trajectories %d",
              row->name, row->needs_trajectories);
        study_free(s);
        int drawn = strstr(good_sobol, row->name) || strstr(good_morris, row->name);
        /* the fit kinds draw a fit study's fits: test_fit_render's study */
        const study *by = strncmp(row->name, "fit-", 4) ? all : fit;
        for (size_t i = 0; by && i < by->nfigures; i++)
            drawn |= !strcmp(by->figures[i].kind, row->name);
        CHECK(drawn, "test_render or test_fit_render draws a '%s' figure", row->name);
    }
    study_free(all);
    study_free(fit);
    CHECK(fig_kind_find("trajectories") == NULL && fig_kind_find("") == NULL, "not kinds");
}

/* The fit kinds on real fits: every PNG written; a fit kind in a study
 * without fit: and another kind in a fit study are refused. */
static void test_fit_render(void)
{
    char err[1024], dir[] = "/tmp/unit_fig_fit.XXXXXX";
    study *s = NULL;
    fit_study_run *r = NULL;
    CHECK(mkdtemp(dir) != NULL, "mkdtemp");
    if (study_load_string("fit.yaml", fit_good, sizeof fit_good - 1, 0, &s, err, sizeof err) ||
        fig_validate(s, err, sizeof err) || fit_study_prepare(s, NULL, &r, err, sizeof err)) {
        CHECK(0, "fit study: %s", err);
        study_free(s);
        return;
    }
    CHECK(fit_study_fit(r, 2) == 0, "fits ok");
    CHECK(fig_render_fit(s, r, dir, err, sizeof err) == 0, "fit figures: %s", err);
    const char *names[] = {"ov", "ms", "fp"};
    for (int i = 0; i < 3; i++) {
        char path[256];
        struct stat st;
        snprintf(path, sizeof path, "%s/%s.png", dir, names[i]);
        CHECK(stat(path, &st) == 0 && st.st_size > 10000, "%s written (%ld bytes)", path,
              (long)st.st_size);
        unlink(path);
    }
    rmdir(dir);
    fit_study_free(r);
    study_free(s);
}

int main(void)
{
    test_fit_render();
    test_kind_table();
    test_render_gsa();
    test_metric_names();
    test_validate();
    test_render();
    return check_done("unit_figures");
}
