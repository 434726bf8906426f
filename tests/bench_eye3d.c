/* bench_eye3d.c - speed of figures 2.1 and 2.2 and of the animation (make bench).
 *
 * Reports:
 *   per backend (each in a child process, cold): context creation, the
 *   renderer's creation (shaders, sphere mesh, fonts) and the first frame
 *   of figure 2.1 (llvmpipe compiles its shader variants there);
 *   warm, in this process: one 1280 x 960 frame of figure 2.1 with 4x
 *   multisampling, PNG encoding (to memory) included, median of FRAMES,
 *   against the budget of 25 ms; the same frame drawn with draw_all 1
 *   (what leaving out the hidden triangles and the iris's shading far
 *   from the iris saves, same pixels); beside it the floor of such a frame on
 *   this GL: a clear, one full-screen quad of a one-line shader, the
 *   resolve and read back of the whole target, with 4 and with 1 sample a
 *   pixel, and the PNG of figure 2.1 alone; figure 2.2 likewise;
 *   25 frames of a saccade's figure 2.1 plus the animated WebP encoding,
 *   against 1.5 s, at 800 x 600 (an animation's size) and at 1280 x 960,
 *   lossless (the default) and lossy q90, with the file sizes.
 * Budgets are printed with the numbers, never asserted (speed is measured
 * here, not tested).  BENCH_WEBP=file.webp writes the 800 x 600 animation. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "render/eye3d.h"
#include "render/png.h"
#include "render/schematic.h"
#include "render/webp.h"

#define FRAMES 15

static double load_avg(void)
{
    double l = NAN;
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf", &l) != 1)
            l = NAN;
        fclose(f);
    }
    return l;
}

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct sink {
    size_t n;
    unsigned char *p;
    int keep;
} sink;

static int sink_write(void *user, const void *data, size_t len)
{
    sink *s = user;
    if (s->keep) {
        unsigned char *q = realloc(s->p, s->n + len);
        if (!q)
            return 1;
        memcpy(q + s->n, data, len);
        s->p = q;
    }
    s->n += len;
    return 0;
}

/* Cold start of one backend, in a child: prints its line. */
static void cold(const char *backend)
{
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        setenv("SACCADE_GL", backend, 1);
        char why[256];
        rnd_gl *gl = NULL;
        rnd_eye3d *e = NULL;
        rnd_canvas c = {0};
        double t0 = now_ms();
        if (rnd_gl_new(64, 64, &gl, why, sizeof why)) {
            printf("bench_eye3d: %-6s no context: %s\n", backend, why);
            fflush(stdout);
            _exit(0);
        }
        double t1 = now_ms();
        if (rnd_eye3d_new(gl, &e, why, sizeof why)) {
            printf("bench_eye3d: %-6s rnd_eye3d_new: %s\n", backend, why);
            fflush(stdout);
            _exit(1);
        }
        double t2 = now_ms();
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        int rc = rnd_eye3d_render(e, &in, &c);
        double t3 = now_ms();
        printf("bench_eye3d: %-6s context %7.1f ms, renderer %7.1f ms, first frame %7.1f ms%s\n", backend, t1 - t0,
               t2 - t1, t3 - t2, rc ? " (failed)" : "");
        fflush(stdout); /* _exit does not flush */
        _exit(rc ? 1 : 0);
    }
    int st;
    if (pid > 0)
        waitpid(pid, &st, 0);
}

/* The floor of a w x h frame with samples on this GL: clear colour and
 * depth, one full-screen quad (a constant colour), resolve and read back
 * the whole target; median ms of FRAMES.  No figure that clears, covers
 * and resolves the whole target can be faster; fig 2.1 resolves only the
 * bands it drew in (about a third of the canvas). */
static double floor_frame(rnd_gl *gl, int w, int h, int samples)
{
    static const char vs[] = "#version 330 core\nlayout(location = 0) in vec2 p;\n"
                             "void main() { gl_Position = vec4(p, 0.5, 1.0); }\n";
    static const char fs[] = "#version 330 core\nout vec4 o;\nvoid main() { o = vec4(0.5, 0.6, 0.7, 1.0); }\n";
    static const float quad[] = {-1, -1, 1, -1, 1, 1, -1, -1, 1, 1, -1, 1};
    const rnd_gl_target t = {24, samples};
    const rnd_glapi *a = rnd_gl_api(gl);
    char why[256];
    unsigned prog = 0;
    GLuint vao = 0, vbo = 0;
    rnd_canvas c = {0};
    double tt[FRAMES], ms = NAN;
    if (rnd_gl_begin_target(gl, w, h, &t) || rnd_schem_gl_program(a, vs, fs, &prog, why, sizeof why) ||
        rnd_canvas_alloc(&c, w, h))
        return NAN;
    a->GenVertexArrays(1, &vao);
    a->BindVertexArray(vao);
    a->GenBuffers(1, &vbo);
    a->BindBuffer(GL_ARRAY_BUFFER, vbo);
    a->BufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STATIC_DRAW);
    a->VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), NULL);
    a->EnableVertexAttribArray(0);
    for (int i = -2; i < FRAMES; i++) {
        double t0 = now_ms();
        if (rnd_gl_begin_target(gl, w, h, &t))
            goto done;
        a->ClearColor(1, 1, 1, 1);
        a->ClearDepth(1);
        a->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        a->Enable(GL_DEPTH_TEST);
        a->UseProgram(prog);
        a->BindVertexArray(vao);
        a->DrawArrays(GL_TRIANGLES, 0, 6);
        a->Disable(GL_DEPTH_TEST);
        if (rnd_gl_read(gl, &c))
            goto done;
        if (i >= 0)
            tt[i] = now_ms() - t0;
    }
    qsort(tt, FRAMES, sizeof *tt, cmp_d);
    ms = tt[FRAMES / 2];
done:
    a->BindVertexArray(0);
    a->DeleteBuffers(1, &vbo);
    a->DeleteVertexArrays(1, &vao);
    a->DeleteProgram(prog);
    rnd_canvas_release(&c);
    return ms;
}

/* The 25-frame animation at w x h: render and encode, total ms. */
static double animation(rnd_eye3d *e, int w, int h, int lossless, size_t *bytes, const char *path)
{
    rnd_webp_opts o;
    rnd_webp_defaults(&o);
    if (!lossless) {
        o.lossless = 0;
        o.quality = 90;
    }
    rnd_webp *a = NULL;
    rnd_canvas c = {0};
    sink s = {0, NULL, path != NULL};
    char why[256];
    double t0 = now_ms();
    if (rnd_webp_new(w, h, &o, &a, why, sizeof why)) {
        fprintf(stderr, "bench_eye3d: rnd_webp_new: %s\n", why);
        return NAN;
    }
    for (int i = 0; i < 25; i++) {
        /* a 10 deg saccade's shape over the first 100 ms (frame every 4 ms) */
        double t = 4.0 * i, th = 10.0 / (1.0 + exp(-(t - 25.0) / 5.0));
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        in.w = w;
        in.h = h;
        in.theta = th;
        in.coloring = RND_EYE3D_COLOR_SCALAR;
        in.value1 = t < 22 ? 1.0 : 0.3;
        in.value2 = t < 22 ? 0.0 : 0.1;
        in.cbar_label = "activation";
        char note[64];
        snprintf(note, sizeof note, "t = %.0f ms   θ = %.1f°", t, th);
        in.note = note;
        if (rnd_eye3d_render(e, &in, &c) || rnd_webp_add(a, &c, 40)) {
            fprintf(stderr, "bench_eye3d: frame %d: %s %s\n", i, rnd_eye3d_errmsg(e), rnd_webp_errmsg(a));
            break;
        }
    }
    rnd_webp_finish(a, sink_write, &s);
    double t1 = now_ms();
    *bytes = s.n;
    if (path && s.p) {
        FILE *f = fopen(path, "wb");
        if (f) {
            fwrite(s.p, 1, s.n, f);
            fclose(f);
        }
    }
    free(s.p);
    rnd_webp_free(a);
    rnd_canvas_release(&c);
    return t1 - t0;
}

/* ---- the speed levers (issue 15 item 6), side by side ---------------------------- */

/* fig 2.1 at w x h with samples, PNG at zlib level: median ms of FRAMES. */
static double lever_frame(rnd_eye3d *e, int w, int h, int samples, int level)
{
    rnd_canvas c = {0};
    rnd_eye3d_in in;
    rnd_png_opts po = {level, 0, -1, 0};
    double tt[FRAMES];
    rnd_eye3d_defaults(&in);
    in.w = w;
    in.h = h;
    in.samples = samples;
    for (int i = -2; i < FRAMES; i++) {
        in.theta = 0.5 * i;
        double t0 = now_ms();
        sink s = {0, NULL, 0};
        if (rnd_eye3d_render(e, &in, &c) || rnd_png_write(&c, NULL, &po, sink_write, &s))
            return NAN;
        if (i >= 0)
            tt[i] = now_ms() - t0;
    }
    rnd_canvas_release(&c);
    qsort(tt, FRAMES, sizeof *tt, cmp_d);
    return tt[FRAMES / 2];
}

/* 25 frames at w x h with samples into a lossless WebP of effort q: ms. */
static double lever_anim(rnd_eye3d *e, int w, int h, int samples, double q, size_t *bytes)
{
    rnd_webp_opts o;
    rnd_webp_defaults(&o);
    o.quality = q;
    rnd_webp *a = NULL;
    rnd_canvas c = {0};
    sink s = {0, NULL, 0};
    char why[256];
    double t0 = now_ms();
    if (rnd_webp_new(w, h, &o, &a, why, sizeof why))
        return NAN;
    for (int i = 0; i < 25; i++) {
        double t = 4.0 * i;
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        in.w = w;
        in.h = h;
        in.samples = samples;
        in.theta = 10.0 / (1.0 + exp(-(t - 25.0) / 5.0));
        in.coloring = RND_EYE3D_COLOR_SCALAR;
        in.value1 = t < 22 ? 1.0 : 0.3;
        in.value2 = t < 22 ? 0.0 : 0.1;
        if (rnd_eye3d_render(e, &in, &c) || rnd_webp_add(a, &c, 40))
            break;
    }
    rnd_webp_finish(a, sink_write, &s);
    double ms = now_ms() - t0;
    *bytes = s.n;
    free(s.p);
    rnd_webp_free(a);
    rnd_canvas_release(&c);
    return ms;
}

/* The table, in a process of its own: LP_NUM_THREADS is read when the
 * first context is made, so each thread count needs a fresh process. */
static void levers(const char *threads)
{
    fflush(NULL);
    pid_t pid = fork();
    if (pid != 0) {
        int st;
        if (pid > 0)
            waitpid(pid, &st, 0);
        return;
    }
    setenv("LP_NUM_THREADS", threads, 1);
    char why[256];
    rnd_gl *gl = NULL;
    rnd_eye3d *e = NULL;
    if (rnd_gl_new(64, 64, &gl, why, sizeof why) || rnd_eye3d_new(gl, &e, why, sizeof why)) {
        printf("bench_eye3d: levers: %s\n", why);
        _exit(1);
    }
    static const struct { int w, h, samples, level; } fr[] = {
        {1280, 960, 4, 3}, {1280, 960, 0, 3}, {1280, 960, 4, 1}, {1280, 960, 0, 1}, {800, 600, 4, 3}, {800, 600, 0, 3}};
    for (size_t i = 0; i < sizeof fr / sizeof fr[0]; i++)
        printf("bench_eye3d: lever LP_NUM_THREADS=%s fig 2.1 %4dx%-4d samples %d PNG level %d: %7.1f ms (budget 25)\n",
               threads, fr[i].w, fr[i].h, fr[i].samples, fr[i].level,
               lever_frame(e, fr[i].w, fr[i].h, fr[i].samples, fr[i].level));
    static const struct { int w, h, samples; double q; } an[] = {
        {800, 600, 4, 25}, {800, 600, 0, 25}, {800, 600, 0, 0}, {640, 480, 0, 0}};
    for (size_t i = 0; i < sizeof an / sizeof an[0]; i++) {
        size_t bytes = 0;
        double ms = lever_anim(e, an[i].w, an[i].h, an[i].samples, an[i].q, &bytes);
        printf("bench_eye3d: lever LP_NUM_THREADS=%s animation 25 x %dx%d samples %d WebP lossless effort %2.0f: "
               "%6.0f ms (budget 1500) %8zu bytes\n",
               threads, an[i].w, an[i].h, an[i].samples, an[i].q, ms, bytes);
    }
    rnd_eye3d_free(e);
    rnd_gl_free(gl);
    fflush(NULL);
    _exit(0);
}

int main(void)
{
    printf("bench_eye3d: load average %.2f (2 cores shared)\n", load_avg());
    levers("1");
    levers("2");
    const char *backends = rnd_gl_backends();
    if (strstr(backends, "osmesa"))
        cold("osmesa");
    if (strstr(backends, "egl"))
        cold("egl");

    char why[256];
    rnd_gl *gl = NULL;
    rnd_eye3d *e = NULL;
    rnd_schem *sc = NULL;
    if (rnd_gl_new(64, 64, &gl, why, sizeof why) || rnd_eye3d_new(gl, &e, why, sizeof why) ||
        rnd_schem_new(gl, &sc, why, sizeof why)) {
        fprintf(stderr, "bench_eye3d: %s\n", why);
        return 1;
    }
    printf("bench_eye3d: %s (%s)\n", rnd_gl_describe(gl), rnd_gl_backend_of(gl));
    rnd_canvas c = {0};
    rnd_eye3d_in in;
    rnd_eye3d_defaults(&in);
    double tr[FRAMES], tp[FRAMES], tt[FRAMES];
    size_t png_bytes = 0;
    for (int i = -3; i < FRAMES; i++) {
        in.theta = 0.5 * i;
        double t0 = now_ms();
        if (rnd_eye3d_render(e, &in, &c)) {
            fprintf(stderr, "bench_eye3d: %s\n", rnd_eye3d_errmsg(e));
            return 1;
        }
        double t1 = now_ms();
        sink s = {0, NULL, 0};
        rnd_png_write(&c, NULL, NULL, sink_write, &s);
        double t2 = now_ms();
        if (i >= 0) {
            tr[i] = t1 - t0;
            tp[i] = t2 - t1;
            tt[i] = t2 - t0;
            png_bytes = s.n;
        }
    }
    qsort(tr, FRAMES, sizeof *tr, cmp_d);
    qsort(tp, FRAMES, sizeof *tp, cmp_d);
    qsort(tt, FRAMES, sizeof *tt, cmp_d);
    printf("bench_eye3d: fig 2.1 1280x960 4x MSAA: render %.1f ms + PNG %.1f ms = %.1f ms (median of %d, min %.1f; "
           "budget 25 ms) %zu bytes\n",
           tr[FRAMES / 2], tp[FRAMES / 2], tt[FRAMES / 2], FRAMES, tt[0], png_bytes);
    {
        /* what the shortcuts save (rnd_eye3d_in.draw_all: the same pixels,
         * everything drawn and shaded), and where the frame reads back */
        rnd_eye3d_in all = in;
        double ta[FRAMES];
        all.draw_all = 1;
        for (int i = -2; i < FRAMES; i++) {
            all.theta = 0.5 * i;
            double t0 = now_ms();
            if (rnd_eye3d_render(e, &all, &c))
                return 1;
            if (i >= 0)
                ta[i] = now_ms() - t0;
        }
        qsort(ta, FRAMES, sizeof *ta, cmp_d);
        rnd_eye3d_info inf;
        rnd_eye3d_render(e, &in, &c);
        rnd_eye3d_info_get(e, &inf);
        printf("bench_eye3d: fig 2.1 render %.1f ms with the shortcuts, %.1f ms with draw_all 1 (same pixels); "
               "%d of %d globe triangles with the iris, %d hidden left out; %d rectangles of %ld px read back "
               "(of %d x %d)\n",
               tr[FRAMES / 2], ta[FRAMES / 2], inf.tris_iris, inf.tris_globe, inf.tris_hidden, inf.read_rects,
               inf.read_px, in.w, in.h);
    }
    printf("bench_eye3d: floor 1280x960: clear + full-screen quad + resolve + read: 4x MSAA %.1f ms, 1 sample "
           "%.1f ms; + fig 2.1's PNG %.1f ms (median of %d)\n",
           floor_frame(gl, 1280, 960, 4), floor_frame(gl, 1280, 960, 0), tp[FRAMES / 2], FRAMES);

    rnd_schem_in si;
    rnd_schem_defaults(&si);
    for (int i = -2; i < FRAMES; i++) {
        double t0 = now_ms();
        if (rnd_schem_render(sc, &si, &c)) {
            fprintf(stderr, "bench_eye3d: %s\n", rnd_schem_errmsg(sc));
            return 1;
        }
        sink s = {0, NULL, 0};
        rnd_png_write(&c, NULL, NULL, sink_write, &s);
        if (i >= 0)
            tt[i] = now_ms() - t0;
    }
    qsort(tt, FRAMES, sizeof *tt, cmp_d);
    printf("bench_eye3d: fig 2.2 1600x720: render + PNG %.1f ms (median of %d)\n", tt[FRAMES / 2], FRAMES);

    static const int sz[2][2] = {{800, 600}, {1280, 960}};
    for (int k = 0; k < 2; k++)
        for (int ll = 1; ll >= 0; ll--) {
            size_t bytes = 0;
            double ms = animation(e, sz[k][0], sz[k][1], ll, &bytes, k == 0 && ll ? getenv("BENCH_WEBP") : NULL);
            printf("bench_eye3d: animation 25 frames %dx%d + WebP %-12s %7.0f ms (budget 1500 ms) %8zu bytes\n",
                   sz[k][0], sz[k][1], ll ? "lossless" : "lossy q90", ms, bytes);
        }
    rnd_canvas_release(&c);
    rnd_schem_free(sc);
    rnd_eye3d_free(e);
    rnd_gl_free(gl);
    return 0;
}
