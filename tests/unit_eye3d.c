/* unit_eye3d.c - figures 2.1 (eye3d.h) and 2.2 (schematic.h) and the
 * animated WebP writer (webp.h), checked on their pixels.
 *
 * Goldens tests/golden/fig-2-1.png and fig-2-2.png (GOLDEN_UPDATE=1
 * rewrites them), compared as unit_render compares its own: mean absolute
 * difference under 1.5 of 255 and under 1 % of pixels off by more than 48.
 * The eye at theta -20, 0, +20: the pupil (found by its colour) moves one
 * way, the bellies' pixel counts change in opposite directions; the depth
 * test hides the far muscle behind the globe; 4x multisampling gives mixed
 * edge pixels; the WebP decodes (libwebp's demux) to the frames, size and
 * timing put in, the first and last equal to the renders.  When the build
 * has both GL backends, every figure is rendered with both and compared.
 * EYE3D_KEEP=dir writes the pictures into dir, to look at. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <webp/demux.h>

#include "check.h"
#include "render/eye3d.h"
#include "render/png.h"
#include "render/schematic.h"
#include "render/webp.h"

#define GOLDEN_DIR_DEFAULT "tests/golden"
#define T_NAN ((double)NAN)

static rnd_gl *gl;
static rnd_eye3d *eye;
static rnd_schem *sch;

/* ---- helpers ---------------------------------------------------------------------- */

static void keep(const char *name, const rnd_canvas *c)
{
    const char *dir = getenv("EYE3D_KEEP");
    if (!dir || !*dir)
        return;
    char path[512];
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    if (rnd_png_write_file(path, c, NULL, NULL) != 0)
        fprintf(stderr, "eye3d: cannot write %s\n", path);
}

/* Render the eye; 0 or the code (a failed check names it). */
static int eye_render(const rnd_eye3d_in *in, rnd_canvas *c, const char *what)
{
    int rc = rnd_eye3d_render(eye, in, c);
    CHECK(rc == 0, "%s: rnd_eye3d_render: %s: %s", what, rnd_strerror(rc), rnd_eye3d_errmsg(eye));
    return rc;
}

typedef int (*pix_class)(const unsigned char *p);

static long count_px(const rnd_canvas *c, pix_class f, double *cx, double *cy)
{
    long n = 0;
    double sx = 0, sy = 0;
    for (int y = 0; y < c->h; y++)
        for (int x = 0; x < c->w; x++)
            if (f(rnd_canvas_at(c, x, y))) {
                n++;
                sx += x + 0.5;
                sy += y + 0.5;
            }
    if (cx)
        *cx = n ? sx / n : T_NAN;
    if (cy)
        *cy = n ? sy / n : T_NAN;
    return n;
}

/* The pupil: near black and grey (the axes' rod is bluish, the muscles'
 * shadow sides coloured; the darkest of those stays above 24). */
static int is_pupil(const unsigned char *p)
{
    int mx = p[0] > p[1] ? (p[0] > p[2] ? p[0] : p[2]) : (p[1] > p[2] ? p[1] : p[2]);
    return mx <= 24 && abs(p[0] - p[1]) <= 4 && abs(p[1] - p[2]) <= 4;
}

/* Test colours for the two bellies: green (lateral) and magenta (medial),
 * far from the sclera, iris (blue), tendon and annulus (tan). */
#define GREEN 0x2FA044u
#define MAGENTA 0xB03CB0u
static int is_green(const unsigned char *p) { return p[1] > p[0] + 40 && p[1] > p[2] + 30; }
static int is_magenta(const unsigned char *p) { return p[0] > p[1] + 40 && p[2] > p[1] + 40; }

/* Compare c with the golden NAME (or write it with GOLDEN_UPDATE=1). */
static void golden(const char *name, const rnd_canvas *c)
{
    const char *dir = getenv("GOLDEN_DIR") ? getenv("GOLDEN_DIR") : GOLDEN_DIR_DEFAULT;
    char path[512];
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    if (getenv("GOLDEN_UPDATE") && !strcmp(getenv("GOLDEN_UPDATE"), "1")) {
        rnd_png_meta meta = {name, NULL, "golden image of tests/unit_eye3d.c", NULL, NULL};
        int rc = rnd_png_write_file(path, c, &meta, NULL);
        CHECK(rc == 0, "golden %s written to %s: %s", name, path, rnd_strerror(rc));
        if (!rc)
            printf("eye3d: wrote %s\n", path);
        return;
    }
    rnd_canvas ref = {0};
    int rc = rnd_png_read_file(path, &ref, NULL, NULL);
    CHECK(rc == 0, "golden %s: cannot read %s (GOLDEN_UPDATE=1 %s creates it)", name, path, "unit_eye3d");
    if (rc)
        return;
    CHECK(ref.w == c->w && ref.h == c->h, "golden %s: size %dx%d vs %dx%d", name, c->w, c->h, ref.w, ref.h);
    if (ref.w == c->w && ref.h == c->h) {
        double sum = 0;
        long off = 0;
        for (int y = 0; y < c->h; y++)
            for (int x = 0; x < c->w; x++) {
                const unsigned char *a = rnd_canvas_at(c, x, y), *b = rnd_canvas_at(&ref, x, y);
                int big = 0;
                for (int k = 0; k < 3; k++) {
                    sum += abs(a[k] - b[k]);
                    big |= abs(a[k] - b[k]) > 48;
                }
                off += big;
            }
        double mad = sum / (3.0 * c->w * c->h), frac = (double)off / ((double)c->w * c->h);
        CHECK(mad < 1.5, "golden %s: mean abs diff %.3f", name, mad);
        CHECK(frac < 0.01, "golden %s: %.3f %% pixels differ by > 48", name, 100.0 * frac);
        if (mad >= 1.5 || frac >= 0.01) {
            char out[512];
            const char *bdir = getenv("BUILD") && *getenv("BUILD") ? getenv("BUILD") : "/tmp";
            snprintf(out, sizeof out, "%s/golden_%s.actual.png", bdir, name);
            if (rnd_png_write_file(out, c, NULL, NULL) == 0)
                fprintf(stderr, "eye3d: golden %s differs; this run's picture is %s\n", name, out);
        }
    }
    rnd_canvas_release(&ref);
}

/* Largest channel difference between two canvases of one size (-1: sizes). */
static int max_diff(const rnd_canvas *a, const rnd_canvas *b, long *ndiff)
{
    if (a->w != b->w || a->h != b->h)
        return -1;
    int m = 0;
    long n = 0;
    for (int y = 0; y < a->h; y++)
        for (int x = 0; x < a->w; x++) {
            const unsigned char *p = rnd_canvas_at(a, x, y), *q = rnd_canvas_at(b, x, y);
            int d = 0;
            for (int k = 0; k < 3; k++)
                if (abs(p[k] - q[k]) > d)
                    d = abs(p[k] - q[k]);
            n += d > 0;
            if (d > m)
                m = d;
        }
    if (ndiff)
        *ndiff = n;
    return m;
}

/* ---- figure 2.1 ----------------------------------------------------------------------- */

static void check_golden_21(void)
{
    rnd_eye3d_in in;
    rnd_eye3d_defaults(&in);
    rnd_canvas c = {0};
    if (eye_render(&in, &c, "fig-2-1") == 0) {
        keep("fig-2-1", &c);
        golden("fig-2-1", &c);
        /* the picture holds its parts: sclera-lit globe, pupil, red bellies */
        CHECK(count_px(&c, is_pupil, NULL, NULL) > 500, "fig-2-1: no pupil pixels");
        rnd_eye3d_info inf;
        CHECK(rnd_eye3d_info_get(eye, &inf) == 0, "info after a render");
        CHECK_NEAR(inf.path_len[0], 4.4387, 1e-9, "path length at primary position = ltmp (muscle 1)");
        CHECK_NEAR(inf.path_len[1], 4.4387, 1e-9, "path length at primary position = ltmp (muscle 2)");
        CHECK_NEAR(inf.belly_len[0], 4.0, 1e-9, "belly at primary position = lmp");
        for (int k = 0; k < 2; k++) {
            const double *b = inf.label_box[k];
            CHECK(b[0] >= 0 && b[1] >= 0 && b[2] <= c.w && b[3] <= c.h && b[2] > b[0],
                  "muscle label %d on the canvas: %.0f %.0f %.0f %.0f", k, b[0], b[1], b[2], b[3]);
        }
        const double *a = inf.label_box[0], *b = inf.label_box[1];
        CHECK(a[2] <= b[0] || b[2] <= a[0] || a[3] <= b[1] || b[3] <= a[1], "the two muscle labels overlap");
    }
    rnd_canvas_release(&c);
}

/* theta -20, 0, +20: pupil centre, path lengths, belly pixel counts. */
static void check_theta_series(void)
{
    const double th[3] = {-20.0, 0.0, 20.0};
    double px[3], py[3], ex[3], ey[3];
    long green[3], mag[3];
    rnd_canvas c = {0};
    const double r = 1.24, G = 180.0 / (M_PI * r);
    for (int i = 0; i < 3; i++) {
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        in.theta = th[i];
        /* agonist = lateral: its belly green, the medial's magenta */
        in.color1 = GREEN;
        in.color2 = MAGENTA;
        if (eye_render(&in, &c, "theta series") != 0)
            goto done;
        char name[64];
        snprintf(name, sizeof name, "eye_theta%+g", th[i]);
        keep(name, &c);
        long n = count_px(&c, is_pupil, &px[i], &py[i]);
        CHECK(n > 300, "theta %g: %ld pupil pixels", th[i], n);
        rnd_eye3d_info inf;
        rnd_eye3d_info_get(eye, &inf);
        ex[i] = inf.pupil_px[0];
        ey[i] = inf.pupil_px[1];
        /* the pupil's centroid lies on the front pole's projection (a disc
         * on a sphere, foreshortened: within 4 px) */
        CHECK(hypot(px[i] - ex[i], py[i] - ey[i]) < 4.0, "theta %g: pupil at (%.1f, %.1f), pole at (%.1f, %.1f)",
              th[i], px[i], py[i], ex[i], ey[i]);
        /* the paths are the model's ltm1 = ltmp - theta/G, ltm2 = ltmp + theta/G */
        CHECK_NEAR(inf.path_len[0], 4.4387 - th[i] / G, 1e-9, "ltm1 = ltmp - theta/G");
        CHECK_NEAR(inf.path_len[1], 4.4387 + th[i] / G, 1e-9, "ltm2 = ltmp + theta/G");

        /* the bellies measured from above, where both lie in full view */
        in.cam_az = 0.0;
        in.cam_el = 90.0;
        if (eye_render(&in, &c, "theta series, top view") != 0)
            goto done;
        snprintf(name, sizeof name, "eye_top_theta%+g", th[i]);
        keep(name, &c);
        green[i] = count_px(&c, is_green, NULL, NULL);
        mag[i] = count_px(&c, is_magenta, NULL, NULL);
    }
    /* the pupil moves one way across the picture, in steps of many pixels */
    double d1 = px[1] - px[0], d2 = px[2] - px[1];
    CHECK(d1 * d2 > 0 && fabs(d1) > 20 && fabs(d2) > 20, "pupil x %.1f %.1f %.1f: not monotonic in theta", px[0], px[1],
          px[2]);
    CHECK((ex[1] - ex[0]) * d1 > 0, "pupil moves the way the pole's projection does");
    /* agonist (lateral, green) shortens with theta, antagonist lengthens */
    CHECK(green[0] > green[1] && green[1] > green[2], "lateral belly pixels %ld %ld %ld: not decreasing", green[0],
          green[1], green[2]);
    CHECK(mag[0] < mag[1] && mag[1] < mag[2], "medial belly pixels %ld %ld %ld: not increasing", mag[0], mag[1], mag[2]);
    /* by about the belly's change, 0.433 cm of 4 cm (10.8 %) a step: at least 4 % */
    CHECK(green[1] < 0.96 * green[0] && mag[2] > 1.04 * mag[1], "belly changes too small: %ld %ld, %ld %ld", green[0],
          green[1], mag[1], mag[2]);
    printf("eye3d: pupil x %.1f %.1f %.1f px; lateral belly %ld %ld %ld px, medial %ld %ld %ld px\n", px[0], px[1],
           px[2], green[0], green[1], green[2], mag[0], mag[1], mag[2]);
done:
    rnd_canvas_release(&c);
}

/* lm given by the run (here: tendon stretched differently) is what is drawn. */
static void check_lm_inputs(void)
{
    rnd_eye3d_in in;
    rnd_eye3d_defaults(&in);
    in.cam_az = 0;
    in.cam_el = 90;
    in.color1 = GREEN;
    in.color2 = MAGENTA;
    in.theta = 10;
    rnd_canvas c = {0};
    long g[2] = {0, 0};
    const double lm1[2] = {3.3, 3.7};
    for (int i = 0; i < 2; i++) {
        in.lm1 = lm1[i];
        in.lm2 = 4.2;
        if (eye_render(&in, &c, "lm inputs"))
            break;
        rnd_eye3d_info inf;
        rnd_eye3d_info_get(eye, &inf);
        CHECK_NEAR(inf.belly_len[0], lm1[i], 1e-12, "belly 1 as given");
        g[i] = count_px(&c, is_green, NULL, NULL);
    }
    CHECK(g[1] > g[0] * 1.05, "a longer lm1 draws a longer belly: %ld vs %ld px", g[1], g[0]);
    rnd_canvas_release(&c);
}

/* From the medial side the lateral rectus passes behind the globe. */
static void check_depth(void)
{
    rnd_canvas c = {0};
    long inside[2] = {0, 0}, outside[2] = {0, 0};
    for (int dt = 1; dt >= 0; dt--) {
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        in.cam_az = 90.0;
        in.cam_el = 20.0;
        in.color1 = GREEN; /* the lateral: far */
        in.color2 = MAGENTA;
        in.depth_test = dt;
        in.labels = 0;
        if (eye_render(&in, &c, "depth"))
            goto done;
        keep(dt ? "eye_side_depth" : "eye_side_nodepth", &c);
        rnd_eye3d_info inf;
        rnd_eye3d_info_get(eye, &inf);
        for (int y = 0; y < c.h; y++)
            for (int x = 0; x < c.w; x++) {
                if (!is_green(rnd_canvas_at(&c, x, y)))
                    continue;
                double d = hypot(x + 0.5 - inf.globe_px[0], y + 0.5 - inf.globe_px[1]);
                if (d < 0.95 * inf.globe_rpx)
                    inside[dt]++;
                else if (d > 1.05 * inf.globe_rpx)
                    outside[dt]++;
            }
    }
    CHECK(inside[1] == 0, "depth test on: %ld pixels of the far muscle show through the globe", inside[1]);
    CHECK(inside[0] > 2000, "depth test off: only %ld far-muscle pixels over the globe (the check cannot fail)",
          inside[0]);
    CHECK(outside[1] > 2000, "the far muscle's part beyond the globe is visible: %ld px", outside[1]);
    printf("eye3d: far muscle over the globe %ld px with the depth test, %ld without; %ld px beside it\n", inside[1],
           inside[0], outside[1]);
done:
    rnd_canvas_release(&c);
}

/* The shortcuts (draw_all 0: hidden triangles left out, the iris's
 * shading only near it) change no pixel: the same bytes as drawing and
 * shading everything, over eye positions and cameras where the iris sits
 * at the silhouette, faces the camera or is hidden, and the shortcuts do
 * leave work out. */
static void check_shortcuts(void)
{
    /* w, h 0: the default 1280 x 960; r 0: the default 1.24 cm */
    static const struct { double theta, az, el; int samples, scalar, w, h; double r; } cf[] = {
        {0, -50, 28, 4, 0, 0, 0, 0},    {-50, -50, 28, 4, 1, 0, 0, 0},   {50, -50, 28, 4, 0, 0, 0, 0},
        {20, 90, 20, 4, 0, 0, 0, 0},    {-20, 0, 0, 4, 0, 0, 0, 0},      {35, 180, -30, 4, 1, 0, 0, 0},
        {-35, -120, 60, 4, 0, 0, 0, 0}, {50, 40, 5, 4, 0, 0, 0, 0},      {-50, -90, 89, 4, 0, 0, 0, 0},
        {10, -50, 28, 0, 0, 0, 0, 0},   {45, 75, -15, 2, 1, 0, 0, 0},    {-45, -75, 15, 2, 0, 0, 0, 0},
        {15, -50, 28, 4, 0, 100, 80, 0}, {-30, 120, 40, 4, 1, 1001, 79, 0}, {25, -60, 20, 4, 0, 640, 480, 0.7},
        {-40, 30, -20, 4, 0, 800, 600, 3.0}, {5, -50, 28, 4, 0, 0, 0, 0.55}};
    rnd_canvas a = {0}, b = {0};
    int same = 0, n = (int)(sizeof cf / sizeof cf[0]);
    rnd_eye3d_info ia, ib;
    for (int i = 0; i < n; i++) {
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        in.theta = cf[i].theta;
        in.cam_az = cf[i].az;
        in.cam_el = cf[i].el;
        in.samples = cf[i].samples;
        if (cf[i].w) {
            in.w = cf[i].w;
            in.h = cf[i].h;
        }
        if (cf[i].r > 0) {
            /* the default eye scaled (r 1.24, ltmp 4.4387, lmp 4 cm) */
            in.r = cf[i].r;
            in.ltmp = 4.4387 * cf[i].r / 1.24;
            in.lmp = 4.0 * cf[i].r / 1.24;
        }
        if (cf[i].scalar) {
            in.coloring = RND_EYE3D_COLOR_SCALAR;
            in.value1 = 0.9;
            in.value2 = 0.1;
        }
        if (eye_render(&in, &a, "shortcuts"))
            goto done;
        rnd_eye3d_info_get(eye, &ia);
        in.draw_all = 1;
        if (eye_render(&in, &b, "draw_all"))
            goto done;
        rnd_eye3d_info_get(eye, &ib);
        long diff = 0;
        for (int y = 0; y < a.h; y++)
            diff += memcmp(rnd_canvas_at(&a, 0, y), rnd_canvas_at(&b, 0, y), (size_t)a.w * 3) != 0;
        CHECK(diff == 0, "shortcuts: theta %g cam %g/%g samples %d %dx%d r %g: %ld rows differ from draw_all",
              cf[i].theta, cf[i].az, cf[i].el, cf[i].samples, a.w, a.h, in.r, diff);
        if (cf[i].r > 0 && cf[i].r < 0.6)
            /* a globe smaller than the default's iris radius still shows
             * iris and pupil (their angles are the default's) */
            CHECK(count_px(&a, is_pupil, NULL, NULL) > 1000, "r %g: no pupil on the globe", in.r);
        same += diff == 0;
        CHECK(ib.tris_hidden == 0 && ib.tris_iris == ib.tris_globe, "draw_all: %d hidden, %d of %d iris triangles",
              ib.tris_hidden, ib.tris_iris, ib.tris_globe);
        if (i == 0) {
            CHECK(ia.tris_hidden > 500, "default view: only %d triangles left out as hidden", ia.tris_hidden);
            CHECK(ia.tris_iris > 0 && ia.tris_iris < ia.tris_globe / 2, "default view: %d of %d globe triangles iris",
                  ia.tris_iris, ia.tris_globe);
            CHECK(ia.read_rects > 1 && ia.read_px < (long)a.w * a.h / 2,
                  "default view: %d rectangles of %ld px read back of %d x %d", ia.read_rects, ia.read_px, a.w, a.h);
            printf("eye3d: default view: %d dynamic triangles hidden, %d of %d globe triangles shaded with the iris, "
                   "%d rectangles of %ld px read back\n",
                   ia.tris_hidden, ia.tris_iris, ia.tris_globe, ia.read_rects, ia.read_px);
        }
    }
    printf("eye3d: shortcuts: %d of %d views byte-identical to draw_all\n", same, n);
done:
    rnd_canvas_release(&a);
    rnd_canvas_release(&b);
}

/* 4x MSAA: the globe's rim against the white background mixes. */
static void check_msaa(void)
{
    rnd_canvas c = {0};
    double frac[2] = {0, 0};
    const int samples[2] = {0, 4};
    for (int k = 0; k < 2; k++) {
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        in.samples = samples[k];
        in.labels = 0;
        in.cam_az = 0;
        in.cam_el = 0; /* from the front: the rim is the sclera's against white */
        if (eye_render(&in, &c, "msaa"))
            goto done;
        rnd_eye3d_info inf;
        rnd_eye3d_info_get(eye, &inf);
        long rim = 0, mixed = 0;
        /* walk along rays from the centre at many angles: the last pixel
         * that is not background, and the one inside it */
        for (int i = 0; i < 720; i++) {
            double a = 2 * M_PI * i / 720, ca = cos(a), sa = sin(a);
            int lastx = -1, lasty = -1, px2 = -1, py2 = -1;
            for (double rr = 0.8 * inf.globe_rpx; rr < 1.1 * inf.globe_rpx; rr += 0.25) {
                int x = (int)(inf.globe_px[0] + rr * ca), y = (int)(inf.globe_px[1] + rr * sa);
                const unsigned char *p = rnd_canvas_at(&c, x, y);
                if (p[0] == 255 && p[1] == 255 && p[2] == 255)
                    break;
                if (x != lastx || y != lasty) {
                    px2 = lastx;
                    py2 = lasty;
                    lastx = x;
                    lasty = y;
                }
            }
            if (lastx < 0 || px2 < 0)
                continue;
            const unsigned char *p = rnd_canvas_at(&c, lastx, lasty), *q = rnd_canvas_at(&c, px2, py2);
            double lp = 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2], lq = 0.299 * q[0] + 0.587 * q[1] + 0.114 * q[2];
            rim++;
            mixed += lp > lq + 25.0;
        }
        frac[k] = rim ? (double)mixed / rim : 0;
        CHECK(rim > 500, "msaa: %ld rim pixels found", rim);
    }
    CHECK(frac[0] < 0.05, "no multisampling: %.1f %% of rim pixels mixed with the background", 100 * frac[0]);
    CHECK(frac[1] > 0.25, "4x multisampling: only %.1f %% of rim pixels mixed", 100 * frac[1]);
    printf("eye3d: rim pixels lighter than their inner neighbour by > 25: %.1f %% (1 sample), %.1f %% (4x MSAA)\n",
           100 * frac[0], 100 * frac[1]);
done:
    rnd_canvas_release(&c);
}

static void check_scalar_colors(void)
{
    rnd_eye3d_in in;
    rnd_eye3d_defaults(&in);
    in.coloring = RND_EYE3D_COLOR_SCALAR;
    in.value1 = 0.9;
    in.value2 = 0.1;
    in.cbar_label = "activation";
    in.note = "t = 12 ms   θ = 5.0°";
    in.theta = 5.0;
    rnd_canvas c = {0};
    if (eye_render(&in, &c, "scalar colouring") == 0) {
        keep("eye_scalar", &c);
        /* the colour bar: viridis's ends at its top (yellow-green) and bottom (purple) */
        rnd_color top = rnd_colormap(0.995), bot = rnd_colormap(0.005);
        int x = (int)(c.w - 3.6 * 26 + 10), y0 = (int)(0.3 * c.h + 3), y1 = (int)(0.75 * c.h - 3);
        const unsigned char *a = rnd_canvas_at(&c, x, y0), *b = rnd_canvas_at(&c, x, y1);
        CHECK(abs(a[1] - (int)(top >> 8 & 0xff)) < 12 && abs(b[0] - (int)(bot >> 16 & 0xff)) < 12,
              "colour bar ends: (%d %d %d) (%d %d %d)", a[0], a[1], a[2], b[0], b[1], b[2]);
    }
    rnd_canvas_release(&c);
}

static void check_bad_input(void)
{
    rnd_eye3d_in in;
    rnd_canvas c = {0};
    int rc;
    rnd_eye3d_defaults(&in);
    in.theta = 50.5;
    rc = rnd_eye3d_render(eye, &in, &c);
    CHECK(rc == RND_EINVAL && strstr(rnd_eye3d_errmsg(eye), "theta"), "theta 50.5: %d %s", rc, rnd_eye3d_errmsg(eye));
    in.theta = -51;
    CHECK(rnd_eye3d_render(eye, &in, &c) == RND_EINVAL, "theta -51 refused");
    in.theta = T_NAN;
    CHECK(rnd_eye3d_render(eye, &in, &c) == RND_EINVAL, "theta NaN refused");
    in.theta = 50.0; /* the limit itself is allowed */
    in.w = 160;
    in.h = 120;
    rc = rnd_eye3d_render(eye, &in, &c);
    CHECK(rc == 0, "theta 50 accepted: %s", rnd_eye3d_errmsg(eye));
    rnd_canvas_release(&c);

    rnd_eye3d_defaults(&in);
    in.w = 20000;
    in.h = 100;
    rc = rnd_eye3d_render(eye, &in, &c);
    CHECK(rc == RND_ESIZE, "width 20000: %s (%s)", rnd_strerror(rc), rnd_eye3d_errmsg(eye));
    CHECK(c.pixels == NULL, "a refused size leaves the canvas untouched");
    CHECK(strstr(rnd_eye3d_errmsg(eye), "20000") != NULL, "the message names the size: %s", rnd_eye3d_errmsg(eye));
    rnd_eye3d_defaults(&in);
    in.samples = 3;
    CHECK(rnd_eye3d_render(eye, &in, &c) == RND_EINVAL && strstr(rnd_eye3d_errmsg(eye), "samples"), "samples 3");
    rnd_eye3d_defaults(&in);
    in.ltmp = 1.0;
    rc = rnd_eye3d_render(eye, &in, &c);
    CHECK(rc == RND_EINVAL && strstr(rnd_eye3d_errmsg(eye), "ltmp"), "ltmp 1 cm: %s", rnd_eye3d_errmsg(eye));
    printf("eye3d: %s\n", rnd_eye3d_errmsg(eye));
    rnd_eye3d_defaults(&in);
    in.lm1 = 4.5; /* longer than the path at theta 0 */
    rc = rnd_eye3d_render(eye, &in, &c);
    CHECK(rc == RND_EINVAL && strstr(rnd_eye3d_errmsg(eye), "lm1"), "lm1 past the path: %s", rnd_eye3d_errmsg(eye));
    rnd_eye3d_defaults(&in);
    in.cam_el = 91;
    CHECK(rnd_eye3d_render(eye, &in, &c) == RND_EINVAL, "cam_el 91");
    rnd_eye3d_defaults(&in);
    in.coloring = RND_EYE3D_COLOR_SCALAR;
    in.vmax = in.vmin;
    CHECK(rnd_eye3d_render(eye, &in, &c) == RND_EINVAL, "vmax = vmin");
    rnd_eye3d_defaults(&in);
    in.w = 32;
    CHECK(rnd_eye3d_render(eye, &in, &c) == RND_EINVAL, "w 32");
    CHECK(rnd_eye3d_info_get(eye, &(rnd_eye3d_info){0}) == RND_EINVAL, "no info after a failed render");
    rnd_canvas_release(&c);

    rnd_schem_in si;
    rnd_schem_defaults(&si);
    si.w = 100;
    CHECK(rnd_schem_render(sch, &si, &c) == RND_EINVAL && strstr(rnd_schem_errmsg(sch), "100"), "schematic w 100");
    rnd_schem_defaults(&si);
    rnd_schem_value bad = {"K_g", NULL, "gt/°"};
    si.values = &bad;
    si.n_values = 1;
    CHECK(rnd_schem_render(sch, &si, &c) == RND_EINVAL && strstr(rnd_schem_errmsg(sch), "values[0]"), "NULL value");
    rnd_canvas_release(&c);
}

/* ---- figure 2.2 ------------------------------------------------------------------------- */

static void check_schematic(void)
{
    rnd_schem_in in;
    rnd_schem_defaults(&in);
    rnd_canvas c = {0};
    int rc = rnd_schem_render(sch, &in, &c);
    CHECK(rc == 0, "fig-2-2: %s %s", rnd_strerror(rc), rnd_schem_errmsg(sch));
    if (rc)
        return;
    keep("fig-2-2", &c);
    golden("fig-2-2", &c);
    /* every label of the thesis's notation is drawn, on the canvas, and
     * no two overlap */
    static const char *const sym[] = {"J_g", "B_g", "K_g", "K_pe", "K_pe", "B_pm", "B_pm", "K_t", "K_t",
                                      "F_t1", "F_t2", "l_m1", "l_m2", "θ", "F_act1", "F_act2"};
    enum { NS = sizeof sym / sizeof sym[0] };
    double box[NS][4];
    for (int i = 0; i < NS; i++) {
        int nth = i > 0 && !strcmp(sym[i], sym[i - 1]);
        rc = rnd_schem_label_box(sch, sym[i], nth, box[i]);
        CHECK(rc == 0, "label %s (%d) drawn", sym[i], nth);
        CHECK(box[i][0] >= 0 && box[i][1] >= 0 && box[i][2] <= c.w && box[i][3] <= c.h, "label %s on the canvas",
              sym[i]);
    }
    for (int i = 0; i < NS; i++)
        for (int j = i + 1; j < NS; j++) {
            const double *a = box[i], *b = box[j];
            CHECK(a[2] <= b[0] || b[2] <= a[0] || a[3] <= b[1] || b[3] <= a[1], "labels %s and %s overlap", sym[i],
                  sym[j]);
        }
    /* agonist labels left of the globe, antagonist right */
    double gx, gy, gr;
    rnd_schem_globe(sch, &gx, &gy, &gr);
    CHECK(box[3][2] < gx && box[4][0] > gx, "K_pe of the agonist left, of the antagonist right");
    /* the globe's outline is ink at its radius, its inside light */
    int dark = 0;
    for (int i = 0; i < 36; i++) {
        double a = 2 * M_PI * (i + 0.5) / 36;
        const unsigned char *p = rnd_canvas_at(&c, (int)(gx + gr * cos(a)), (int)(gy + gr * sin(a)));
        dark += p[0] < 120;
    }
    CHECK(dark >= 30, "globe outline: %d of 36 points dark", dark);
    /* subscripts are smaller: "K_pe" is narrower than "Kpe" at one size,
     * and it reaches lower (the subscript's drop) */
    rnd_schem_pen *pen;
    char why[256];
    if (rnd_schem_pen_new(gl, &pen, why, sizeof why) == 0) {
        double a[4], b[4];
        rnd_schem_pen_measure(pen, "K_pe", 30, RND_SCHEM_MATH, a);
        rnd_schem_pen_measure(pen, "Kpe", 30, RND_SCHEM_MATH, b);
        CHECK(a[2] - a[0] < 0.9 * (b[2] - b[0]) && a[3] > b[3], "subscripts: width %.1f vs %.1f, bottom %.1f vs %.1f",
              a[2] - a[0], b[2] - b[0], a[3], b[3]);
        rnd_schem_pen_measure(pen, "a__b", 30, 0, a);
        rnd_schem_pen_measure(pen, "a_b", 30, 0, b);
        CHECK(a[2] - a[0] > b[2] - b[0], "\"__\" is a literal underscore, not a subscript");
        rnd_schem_pen_free(pen);
    }
    /* values beside their elements, the rest in a line below */
    const rnd_schem_value vals[] = {{"J_g", "6e-5", "gt·s²/°"}, {"B_g", "0.0158", "gt·s/°"}, {"K_g", "0.79", "gt/°"},
                                    {"B_pm", "0.06", "gt·s/°"}, {"K_t", "2.5", "gt/°"},      {"M", "0.748", "g"},
                                    {"F_max", "100", "gt"},     {"K_pe", "0.9", "gt/°"},     {"r", "1.24", "cm"}};
    in.values = vals;
    in.n_values = sizeof vals / sizeof vals[0];
    in.title = "Figure 2.2: The eye plant model";
    in.h = 780;
    rc = rnd_schem_render(sch, &in, &c);
    CHECK(rc == 0, "fig-2-2 with values: %s", rnd_schem_errmsg(sch));
    if (!rc) {
        keep("fig-2-2-values", &c);
        double kg[4];
        rnd_schem_label_box(sch, "K_g", 0, kg);
        CHECK(kg[3] - kg[1] > 45, "K_g's box holds its value line: %.1f px tall", kg[3] - kg[1]);
        for (int i = 0; i < NS; i++)
            for (int j = i + 1; j < NS; j++) {
                double a[4], b[4];
                int ni = i > 0 && !strcmp(sym[i], sym[i - 1]), nj = !strcmp(sym[j], sym[j - 1]);
                rnd_schem_label_box(sch, sym[i], ni, a);
                rnd_schem_label_box(sch, sym[j], nj, b);
                CHECK(a[2] <= b[0] || b[2] <= a[0] || a[3] <= b[1] || b[3] <= a[1], "with values: %s and %s overlap",
                      sym[i], sym[j]);
            }
    }
    rnd_canvas_release(&c);
}

/* ---- WebP ---------------------------------------------------------------------------------- */

typedef struct membuf {
    unsigned char *p;
    size_t n;
} membuf;

static int mem_write(void *user, const void *data, size_t len)
{
    membuf *m = user;
    unsigned char *q = realloc(m->p, m->n + len);
    if (!q)
        return 1;
    memcpy(q + m->n, data, len);
    m->p = q;
    m->n += len;
    return 0;
}

/* Decode: frame count, size, end timestamps (ms), frames as canvases. */
static int decode(const membuf *m, int *w, int *h, int *nframes, int *ts, int maxf, rnd_canvas *frames, int *loop)
{
    WebPData d = {m->p, m->n};
    WebPAnimDecoderOptions o;
    WebPAnimDecoderOptionsInit(&o);
    o.color_mode = MODE_RGBA;
    WebPAnimDecoder *dec = WebPAnimDecoderNew(&d, &o);
    if (!dec)
        return -1;
    WebPAnimInfo info;
    WebPAnimDecoderGetInfo(dec, &info);
    *w = (int)info.canvas_width;
    *h = (int)info.canvas_height;
    *nframes = (int)info.frame_count;
    *loop = (int)info.loop_count;
    int i = 0;
    while (WebPAnimDecoderHasMoreFrames(dec)) {
        uint8_t *buf;
        int t;
        if (!WebPAnimDecoderGetNext(dec, &buf, &t))
            break;
        if (i < maxf) {
            ts[i] = t;
            rnd_canvas *c = &frames[i];
            if (rnd_canvas_alloc(c, *w, *h) == 0)
                for (int y = 0; y < *h; y++)
                    for (int x = 0; x < *w; x++) {
                        const uint8_t *s = buf + ((size_t)y * *w + x) * 4;
                        memcpy(rnd_canvas_at(c, x, y), s, 3);
                    }
        }
        i++;
    }
    WebPAnimDecoderDelete(dec);
    return i;
}

static void check_webp(void)
{
    enum { NF = 6, W = 320, H = 240 };
    rnd_canvas fr[NF] = {{0}}, dec[NF] = {{0}};
    membuf m = {0};
    rnd_webp *a = NULL;
    char why[256];
    int rc = rnd_webp_new(W, H, NULL, &a, why, sizeof why);
    CHECK(rc == 0, "rnd_webp_new: %s", why);
    if (rc)
        return;
    for (int i = 0; i < NF; i++) {
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        in.w = W;
        in.h = H;
        in.theta = 2.0 * i;
        if (eye_render(&in, &fr[i], "webp frame"))
            goto done;
        rc = rnd_webp_add(a, &fr[i], 40);
        CHECK(rc == 0, "rnd_webp_add %d: %s", i, rnd_webp_errmsg(a));
    }
    CHECK(rnd_webp_frames(a) == NF, "frames counted");
    rc = rnd_webp_finish(a, mem_write, &m);
    CHECK(rc == 0, "rnd_webp_finish: %s", rnd_webp_errmsg(a));
    CHECK(rnd_webp_add(a, &fr[0], 40) == RND_EINVAL, "add after finish refused");
    CHECK(rnd_webp_finish(a, mem_write, &m) == RND_EINVAL, "finish twice refused");
    int w, h, n, loop, ts[NF + 2];
    int got = decode(&m, &w, &h, &n, ts, NF, dec, &loop);
    CHECK(got == NF && n == NF, "decoded %d frames (info %d), %d put in", got, n, NF);
    CHECK(w == W && h == H, "decoded size %dx%d", w, h);
    CHECK(loop == 0, "loops for ever: loop_count %d", loop);
    for (int i = 0; i < got && i < NF; i++)
        CHECK(ts[i] == 40 * (i + 1), "frame %d ends at %d ms, not %d", i, ts[i], 40 * (i + 1));
    if (got == NF) {
        long nd;
        CHECK(max_diff(&dec[0], &fr[0], &nd) == 0, "first frame equals the eye3d render (lossless): %ld px differ", nd);
        CHECK(max_diff(&dec[NF - 1], &fr[NF - 1], &nd) == 0, "last frame equals the render: %ld px differ", nd);
        CHECK(max_diff(&dec[2], &fr[2], &nd) == 0, "a middle frame too: %ld px differ", nd);
    }
    printf("eye3d: lossless WebP of %d frames %dx%d: %zu bytes\n", NF, W, H, m.n);
    rnd_webp_free(a);
    a = NULL;

    /* lossy: close, not exact */
    rnd_webp_opts o;
    rnd_webp_defaults(&o);
    o.lossless = 0;
    o.quality = 90;
    free(m.p);
    m = (membuf){0};
    if (rnd_webp_new(W, H, &o, &a, why, sizeof why) == 0) {
        rnd_webp_add(a, &fr[0], 100);
        rnd_webp_add(a, &fr[NF - 1], 100);
        rc = rnd_webp_finish(a, mem_write, &m);
        CHECK(rc == 0, "lossy finish: %s", rnd_webp_errmsg(a));
        rnd_canvas_release(&dec[0]);
        got = decode(&m, &w, &h, &n, ts, 1, dec, &loop);
        CHECK(got == 2 && ts[0] == 100, "lossy: %d frames, first ends at %d", got, ts[0]);
        double sum = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++)
                for (int k = 0; k < 3; k++)
                    sum += abs(rnd_canvas_at(&dec[0], x, y)[k] - rnd_canvas_at(&fr[0], x, y)[k]);
        CHECK(sum / (3.0 * W * H) < 3.0, "lossy q90: mean abs diff %.2f", sum / (3.0 * W * H));
        printf("eye3d: lossy q90 WebP of 2 frames: %zu bytes, mean abs diff %.2f\n", m.n, sum / (3.0 * W * H));
        rnd_webp_free(a);
        a = NULL;
    }

    /* equal consecutive frames merge into one of the summed duration */
    free(m.p);
    m = (membuf){0};
    if (rnd_webp_new(W, H, NULL, &a, why, sizeof why) == 0) {
        rnd_webp_add(a, &fr[0], 40);
        rnd_webp_add(a, &fr[0], 40);
        rnd_webp_add(a, &fr[1], 40);
        rnd_webp_finish(a, mem_write, &m);
        got = decode(&m, &w, &h, &n, ts, 0, NULL, &loop);
        CHECK(got == 2, "A A B decodes to %d frames (2: A for 80 ms, B)", got);
        rnd_webp_free(a);
        a = NULL;
    }

    /* bad input */
    CHECK(rnd_webp_new(0, 10, NULL, &a, why, sizeof why) == RND_EINVAL && strstr(why, "size"), "size 0: %s", why);
    CHECK(rnd_webp_new(20000, 10, NULL, &a, why, sizeof why) == RND_EINVAL, "size 20000");
    o.lossless = 1;
    o.method = 9;
    CHECK(rnd_webp_new(10, 10, &o, &a, why, sizeof why) == RND_EINVAL && strstr(why, "method"), "method 9: %s", why);
    if (rnd_webp_new(16, 16, NULL, &a, why, sizeof why) == 0) {
        CHECK(rnd_webp_finish(a, mem_write, &m) == RND_EINVAL && strstr(rnd_webp_errmsg(a), "0 frames"),
              "0 frames: %s", rnd_webp_errmsg(a));
        rnd_webp_free(a);
        a = NULL;
    }
    if (rnd_webp_new(16, 16, NULL, &a, why, sizeof why) == 0) {
        rnd_canvas t = {0};
        rnd_canvas_alloc(&t, 16, 16);
        memset(t.pixels, 200, (size_t)t.h * t.stride);
        CHECK(rnd_webp_add(a, &t, 0) == RND_EINVAL && strstr(rnd_webp_errmsg(a), "duration"), "duration 0");
        CHECK(rnd_webp_add(a, &fr[0], 40) == RND_EINVAL, "a frame of another size refused");
        int ok = 1;
        for (int i = 0; i < RND_WEBP_MAX_FRAMES && ok; i++) {
            t.pixels[0] = (unsigned char)i; /* frames differ: none merges */
            ok = rnd_webp_add(a, &t, 1) == 0;
        }
        CHECK(ok, "2000 frames taken");
        rc = rnd_webp_add(a, &t, 1);
        CHECK(rc == RND_EINVAL && strstr(rnd_webp_errmsg(a), "2000"), "frame 2001: %s", rnd_webp_errmsg(a));
        rnd_canvas_release(&t);
        rnd_webp_free(a);
        a = NULL;
    }
done:
    rnd_webp_free(a);
    free(m.p);
    for (int i = 0; i < NF; i++) {
        rnd_canvas_release(&fr[i]);
        rnd_canvas_release(&dec[i]);
    }
}

/* ---- both backends ---------------------------------------------------------------------------- */

/* The figures compared across backends: fig-2-1 at theta -20, 0, 20 and
 * fig-2-2, as rendered into canvas c by whichever context e, s use. */
#define NCMP 4
static int cmp_render(rnd_eye3d *e, rnd_schem *s, int i, rnd_canvas *c)
{
    if (i == 3) {
        rnd_schem_in si;
        rnd_schem_defaults(&si);
        return rnd_schem_render(s, &si, c);
    }
    rnd_eye3d_in in;
    rnd_eye3d_defaults(&in);
    in.theta = -20.0 + 20.0 * i;
    return rnd_eye3d_render(e, &in, c);
}

/* Render the figures with the other backend, in a child process (one
 * backend a process, as the engine runs; two contexts in one process are
 * checked in unit_gl.c, check_both_sizes), and compare them with this
 * process's. */
static void check_backends(void)
{
    if (!strchr(rnd_gl_backends(), ' ')) {
        printf("eye3d: one GL backend in this build (%s): no comparison\n", rnd_gl_backends());
        return;
    }
    const char *mine = rnd_gl_backend_of(gl), *other = strcmp(mine, "osmesa") ? "osmesa" : "egl";
    char dir[] = "/tmp/unit_eye3d.XXXXXX";
    if (!mkdtemp(dir)) {
        CHECK(0, "mkdtemp: %s", strerror(errno));
        return;
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        setenv("SACCADE_GL", other, 1);
        rnd_gl *g2 = NULL;
        rnd_eye3d *e2 = NULL;
        rnd_schem *s2 = NULL;
        char why[256], path[600];
        int bad = rnd_gl_new(64, 64, &g2, why, sizeof why) || rnd_eye3d_new(g2, &e2, why, sizeof why) ||
                  rnd_schem_new(g2, &s2, why, sizeof why);
        rnd_canvas c = {0};
        for (int i = 0; i < NCMP && !bad; i++) {
            snprintf(path, sizeof path, "%s/%d.png", dir, i);
            bad = cmp_render(e2, s2, i, &c) || rnd_png_write_file(path, &c, NULL, NULL);
        }
        if (bad)
            fprintf(stderr, "eye3d: child on %s: %s\n", other, why);
        _exit(bad ? 1 : 0);
    }
    int st = 0;
    CHECK(pid > 0 && waitpid(pid, &st, 0) == pid && WIFEXITED(st) && WEXITSTATUS(st) == 0,
          "the %s child rendered the figures", other);
    rnd_canvas a = {0}, b = {0};
    int same = 0;
    for (int i = 0; i < NCMP; i++) {
        char path[600];
        snprintf(path, sizeof path, "%s/%d.png", dir, i);
        if (WIFEXITED(st) && WEXITSTATUS(st) == 0 && cmp_render(eye, sch, i, &a) == 0 &&
            rnd_png_read_file(path, &b, NULL, NULL) == 0) {
            long nd = 0;
            int d = max_diff(&a, &b, &nd);
            /* one llvmpipe behind both backends: the same pixels */
            CHECK(d == 0, "figure %d: %s and %s differ by up to %d in %ld px", i, mine, other, d, nd);
            same += d == 0;
        }
        unlink(path);
    }
    rmdir(dir);
    printf("eye3d: %d of %d figures (2.1 at theta -20, 0, 20; 2.2) identical with %s and %s\n", same, NCMP, mine,
           other);
    rnd_canvas_release(&a);
    rnd_canvas_release(&b);
}

int main(void)
{
    char why[256];
    int rc = rnd_gl_new(64, 64, &gl, why, sizeof why);
    CHECK(rc == 0, "rnd_gl_new: %s", why);
    if (rc)
        return check_done("eye3d");
    rc = rnd_eye3d_new(gl, &eye, why, sizeof why);
    CHECK(rc == 0, "rnd_eye3d_new: %s", why);
    if (!rc) {
        rc = rnd_schem_new(gl, &sch, why, sizeof why);
        CHECK(rc == 0, "rnd_schem_new: %s", why);
    }
    if (!rc) {
        printf("eye3d: backend %s, %s\n", rnd_gl_backend_of(gl), rnd_gl_describe(gl));
        check_golden_21();
        check_theta_series();
        check_lm_inputs();
        check_depth();
        check_msaa();
        check_shortcuts();
        check_scalar_colors();
        check_bad_input();
        check_schematic();
        check_webp();
        check_backends();
    }
    rnd_schem_free(sch);
    rnd_eye3d_free(eye);
    rnd_gl_free(gl);
    return check_done("eye3d");
}
