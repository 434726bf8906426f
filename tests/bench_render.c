/* bench_render.c - speed of the figure renderer (make bench).
 *
 * Reports, on one synthetic saccade (2,000 rows, 4 panels, 2-4 series a
 * panel, a band and reference lines, 1600 x 1200):
 *   context creation (GL context, fonts, shader compile), once a worker;
 *   the first render (llvmpipe JIT-compiles its shader variants here);
 *   then the median over FRAMES frames in the warm context of
 *   draw+readback (rnd_fig_render) and PNG encoding (to memory),
 *   against the budget of 30 ms a figure for both;
 * and, once, PNG encoder settings side by side (time and size, on libpng's
 * single stream), which is how the default (level 3, no filter) was
 * chosen; then the default settings on libpng's single stream against the
 * sliced encoder (render/png.h) on 1, 2 and all threads, on this figure and
 * on figure 2.1's pixels (tests/golden/fig-2-1.png, 1280 x 960, or
 * GOLDEN_DIR).  BENCH_PNG=file.png writes the figure. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

#include "render/canvas.h"
#include "render/plot.h"
#include "render/png.h"

#include "membuf.h"

#define N 2000
#define FRAMES 20

enum { C_T, C_TH, C_DTH, C_F1, C_F2, C_N1, C_A1, C_N2, C_A2, C_LO, C_HI, NC };
static double tab[N * NC];

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static double cpu_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* A 10 degree saccade with a glissade, its velocity, tendon forces and
 * the innervation/activation of both muscles: smooth but with fast parts,
 * like the model's output. */
static void make_data(void)
{
    for (int i = 0; i < N; i++) {
        double t = 0.25 * i / (N - 1), *r = &tab[i * NC];
        double tau = 0.011, z = (t - 0.05) / tau;
        r[C_T] = t;
        r[C_TH] = 10.0 / (1.0 + exp(-z)) + 0.3 * exp(-pow((t - 0.1) / 0.01, 2));
        r[C_DTH] = 10.0 / tau * exp(-z) / pow(1.0 + exp(-z), 2);
        r[C_F1] = 20.0 + 40.0 * exp(-pow((t - 0.045) / 0.008, 2)) + 5.0 / (1.0 + exp(-z));
        r[C_F2] = 20.0 - 10.0 * exp(-pow((t - 0.05) / 0.01, 2)) - 3.0 / (1.0 + exp(-z));
        r[C_N1] = t > 0.04 && t < 0.06 ? 1.0 : 0.25;
        r[C_A1] = 0.25 + 0.7 * exp(-pow((t - 0.055) / 0.012, 2));
        r[C_N2] = t > 0.04 && t < 0.06 ? 0.0 : 0.2;
        r[C_A2] = 0.2 - 0.18 * exp(-pow((t - 0.055) / 0.012, 2));
        r[C_LO] = 9.0 / (1.0 + exp(-z)) - 0.4;
        r[C_HI] = 11.0 / (1.0 + exp(-(t - 0.045) / tau)) + 0.4;
    }
}

static rnd_fig *make_fig(void)
{
    rnd_fig *f = rnd_fig_new(2, 2);
    rnd_fig_set_title(f, "Saccade 10°, synthetic");
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    rnd_panel_set_title(p, "Position");
    rnd_panel_set_xlabel(p, "time (s)");
    rnd_panel_set_ylabel(p, "θ (°)");
    rnd_panel_band(p, &tab[C_T], &tab[C_LO], &tab[C_HI], N, NC, "empirical range");
    rnd_panel_line(p, &tab[C_T], &tab[C_TH], N, NC, "model");
    rnd_panel_hline(p, 10.0, "target");
    p = rnd_fig_panel(f, 0, 1);
    rnd_panel_set_title(p, "Phase portrait");
    rnd_panel_set_xlabel(p, "θ (°)");
    rnd_panel_set_ylabel(p, "dθ/dt (°/s)");
    rnd_panel_line(p, &tab[C_TH], &tab[C_DTH], N, NC, NULL);
    p = rnd_fig_panel(f, 1, 0);
    rnd_panel_set_title(p, "Tendon force");
    rnd_panel_set_xlabel(p, "time (s)");
    rnd_panel_set_ylabel(p, "force (gf)");
    rnd_panel_line(p, &tab[C_T], &tab[C_F1], N, NC, "Ft1");
    rnd_series_set_dash(rnd_panel_line(p, &tab[C_T], &tab[C_F2], N, NC, "Ft2"), RND_DASH_DASHED);
    p = rnd_fig_panel(f, 1, 1);
    rnd_panel_set_title(p, "Innervation and activation");
    rnd_panel_set_xlabel(p, "time (s)");
    rnd_panel_set_ylabel(p, "n, a");
    rnd_panel_line(p, &tab[C_T], &tab[C_N1], N, NC, "n1");
    rnd_series_set_dash(rnd_panel_line(p, &tab[C_T], &tab[C_A1], N, NC, "a1"), RND_DASH_DOTTED);
    rnd_series_set_dash(rnd_panel_line(p, &tab[C_T], &tab[C_N2], N, NC, "n2"), RND_DASH_DASHDOT);
    rnd_series_set_dash(rnd_panel_line(p, &tab[C_T], &tab[C_A2], N, NC, "a2"), RND_DASH_LONG);
    return f;
}

/* The default settings (level 3, no filter) on libpng's single stream and
 * sliced on 1, 2 and all threads, side by side on c: min and median wall
 * time of PNG_RUNS runs taken in turn (a loaded moment hits every variant
 * alike), CPU time of the process (all threads) and bytes.  0, or the
 * encoder's error. */
#define PNG_RUNS 15
static int png_paths(const char *what, const rnd_canvas *c, membuf *mb)
{
    static const struct {
        const char *name;
        int threads;
    } path[] = {{"single stream (libpng)", -1}, {"sliced, 1 thread", 1}, {"sliced, 2 threads", 2},
                {"sliced, all CPUs", 0}};
    enum { NP = sizeof path / sizeof path[0] };
    double wall[NP][PNG_RUNS], cpu[NP];
    size_t bytes[NP];
    for (int k = 0; k < NP; k++)
        cpu[k] = 0;
    for (int i = -1; i < PNG_RUNS; i++) /* i = -1: warm-up */
        for (int k = 0; k < NP; k++) {
            rnd_png_opts o = {-1, 0, -1, path[k].threads};
            mb->n = 0;
            double c0 = cpu_ms(), t0 = now_ms();
            int e = rnd_png_write(c, NULL, &o, mem_write, mb);
            double t1 = now_ms(), c1 = cpu_ms();
            if (e) {
                fprintf(stderr, "bench_render: PNG of %s, %s: %s\n", what, path[k].name, rnd_strerror(e));
                return e;
            }
            if (i >= 0) {
                wall[k][i] = t1 - t0;
                cpu[k] += (c1 - c0) / PNG_RUNS;
            }
            bytes[k] = mb->n;
        }
    double load[1] = {NAN};
    if (getloadavg(load, 1) != 1)
        load[0] = NAN;
    printf("bench_render: PNG of %s %dx%d, default settings, %d runs in turn (load %.2f, %ld CPUs):\n", what,
           c->w, c->h, PNG_RUNS, load[0], sysconf(_SC_NPROCESSORS_ONLN));
    for (int k = 0; k < NP; k++) {
        double med = median(wall[k], PNG_RUNS);
        printf("bench_render:   %-24s %7.2f ms median, %7.2f min, CPU %7.2f ms, %9zu bytes\n", path[k].name, med,
               wall[k][0], cpu[k], bytes[k]);
    }
    return 0;
}

int main(void)
{
    int rc = 1;
    rnd_ctx *ctx = NULL;
    rnd_fig *fig = NULL;
    rnd_canvas cv = {0};
    membuf mb = {0};
    make_data();

    char why[256];
    double t0 = now_ms();
    int e = rnd_ctx_new(&ctx, why, sizeof why);
    double t_ctx = now_ms() - t0;
    if (e) {
        fprintf(stderr, "bench_render: rnd_ctx_new: %s: %s\n", rnd_strerror(e), why);
        goto done;
    }
    fig = make_fig();
    if (!fig || rnd_fig_status(fig)) {
        fprintf(stderr, "bench_render: building the figure failed\n");
        goto done;
    }
    t0 = now_ms();
    e = rnd_fig_render(ctx, fig, &cv);
    double t_first = now_ms() - t0;
    if (e) {
        fprintf(stderr, "bench_render: rnd_fig_render: %s: %s\n", rnd_strerror(e), rnd_ctx_errmsg(ctx));
        goto done;
    }
    const char *lp = getenv("LP_NUM_THREADS");
    printf("bench_render: %s, LP_NUM_THREADS=%s\n", rnd_ctx_describe(ctx), lp ? lp : "(unset)");
    printf("bench_render: context creation %8.1f ms\n", t_ctx);
    printf("bench_render: first render     %8.1f ms  (1600x1200, shader JIT included)\n", t_first);

    /* wall clock is what the budget is about; CPU time (all threads of
     * the process) is printed too because this machine is shared and
     * noisy, and CPU time is what a busy neighbour does not inflate */
    double draw[FRAMES], enc[FRAMES], tot[FRAMES], cpu[FRAMES], lay[FRAMES], gld[FRAMES], rd[FRAMES];
    rnd_timing tm = {0};
    for (int i = 0; i < FRAMES; i++) {
        double c0 = cpu_ms();
        t0 = now_ms();
        e = rnd_fig_render(ctx, fig, &cv);
        double t1 = now_ms();
        mb.n = 0;
        if (!e)
            e = rnd_png_write(&cv, NULL, NULL, mem_write, &mb);
        double t2 = now_ms();
        cpu[i] = cpu_ms() - c0;
        if (e) {
            fprintf(stderr, "bench_render: frame %d: %s: %s\n", i, rnd_strerror(e), rnd_ctx_errmsg(ctx));
            goto done;
        }
        rnd_ctx_timing(ctx, &tm);
        draw[i] = t1 - t0;
        enc[i] = t2 - t1;
        tot[i] = t2 - t0;
        lay[i] = tm.layout_ms;
        gld[i] = tm.draw_ms;
        rd[i] = tm.read_ms;
    }
    double md = median(draw, FRAMES), me = median(enc, FRAMES), mt = median(tot, FRAMES);
    printf("bench_render: draw+readback    %8.2f ms  (median of %d, min %.2f)\n", md, FRAMES, draw[0]);
    printf("bench_render:   of which layout+tessellation %.2f, GL draw %.2f, readback %.2f ms\n",
           median(lay, FRAMES), median(gld, FRAMES), median(rd, FRAMES));
    printf("bench_render:   %zu vertices, %zu triangles, %zu draw calls\n", tm.vertices, tm.triangles,
           tm.draw_calls);
    printf("bench_render: PNG encode       %8.2f ms  (median, min %.2f), %zu bytes\n", me, enc[0], mb.n);
    printf("bench_render: per figure       %8.2f ms  (median, min %.2f; CPU %.2f ms; budget 30 ms: %s)\n", mt,
           tot[FRAMES / 2 > 0 ? 0 : 0], median(cpu, FRAMES), mt <= 30.0 ? "met" : "MISSED");

    /* BENCH_PNG=path keeps the benchmark's figure, to look at */
    const char *keep = getenv("BENCH_PNG");
    if (keep && *keep && rnd_png_write_file(keep, &cv, NULL, NULL) != 0)
        fprintf(stderr, "bench_render: could not write %s\n", keep);

    /* the encoder settings that were weighed, on the same pixels, each on
     * libpng's single stream (threads -1) as when they were chosen */
    static const struct {
        const char *name;
        rnd_png_opts o;
    } set[] = {
        {"libpng defaults (6, adaptive)", {6, 0xf8, Z_DEFAULT_STRATEGY, -1}},
        {"level 1, no filter", {1, 0x08, -1, -1}},
        {"level 2, no filter", {2, 0x08, -1, -1}},
        {"level 3, no filter (default)", {3, 0x08, -1, -1}},
        {"level 4, no filter", {4, 0x08, -1, -1}},
        {"level 3, sub", {3, 0x10, -1, -1}},
        {"level 3, up", {3, 0x20, -1, -1}},
        {"level 3, paeth", {3, 0x80, -1, -1}},
        {"level 3, adaptive", {3, 0xf8, -1, -1}},
        {"Z_RLE, no filter", {3, 0x08, Z_RLE, -1}},
        {"Z_RLE, up", {3, 0x20, Z_RLE, -1}},
        {"level 2, up", {2, 0x20, -1, -1}},
    };
    /* minimum of 7: on a shared machine noise only ever adds */
    printf("bench_render: PNG settings, single stream (min of 7):\n");
    for (size_t k = 0; k < sizeof set / sizeof set[0]; k++) {
        double t[7];
        for (int i = 0; i < 7; i++) {
            mb.n = 0;
            t0 = now_ms();
            e = rnd_png_write(&cv, NULL, &set[k].o, mem_write, &mb);
            t[i] = now_ms() - t0;
            if (e)
                goto done;
        }
        median(t, 7);
        printf("bench_render:   %-31s %7.2f ms %9zu bytes\n", set[k].name, t[0], mb.n);
    }

    /* the default encoder's two paths on this figure and on figure 2.1's
     * pixels (the golden image, 1280 x 960: issue 15's budget) */
    if (png_paths("four-panel figure", &cv, &mb))
        goto done;
    rnd_canvas f21 = {0};
    const char *g = getenv("GOLDEN_DIR") ? getenv("GOLDEN_DIR") : "tests/golden";
    char path[1024];
    snprintf(path, sizeof path, "%s/fig-2-1.png", g);
    if (rnd_png_read_file(path, &f21, NULL, NULL) == 0) {
        e = png_paths("fig 2.1 (golden)", &f21, &mb);
        rnd_canvas_release(&f21);
        if (e)
            goto done;
    } else {
        printf("bench_render: %s not readable: no fig 2.1 line\n", path);
    }
    rc = 0;
done:
    free(mb.p);
    rnd_canvas_release(&cv);
    rnd_fig_free(fig);
    rnd_ctx_free(ctx);
    return rc;
}
