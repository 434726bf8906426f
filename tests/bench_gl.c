/* bench_gl.c - the GL backends side by side (make bench).
 *
 * For each backend of the build, in a fresh process each time (so every
 * number includes loading the driver and creating llvmpipe's screen, as a
 * study's worker pays it), the median of RUNS processes of:
 *   rnd_gl_new           the context and its 1600x1200 plain target;
 *   first frame          shader compile, a 1280x960 frame of 20,000 lit
 *                        triangles with depth 24 and 4x MSAA, resolve and
 *                        readback (llvmpipe JIT-compiles its variants here);
 *   warm frame           the same frame again, median of FRAMES;
 *   plain warm frame     the frame on the plain target (no depth, 1 sample);
 *   rnd_ctx_new + first figure: the 2-D renderer's start (plot.h, fonts
 *                        included) and its first 1600x1200 figure. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "render/figure.h"
#include "render/gl.h"

#define RUNS 5
#define FRAMES 10
#define FW 1280
#define FH 960
#define NTRI 20000

enum { T_NEW, T_FIRST, T_WARM, T_PLAIN, T_CTX, T_FIG, NT };
static const char *const tname[NT] = {"rnd_gl_new", "first frame (depth, 4x MSAA)", "warm frame (depth, 4x MSAA)",
                                      "warm frame (plain target)", "rnd_ctx_new", "first figure (plot.h)"};

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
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

static const char *const vs_src = "#version 330 core\n"
                                  "layout(location = 0) in vec3 a_pos;\n"
                                  "layout(location = 1) in vec3 a_nrm;\n"
                                  "out float v_light;\n"
                                  "void main() {\n"
                                  "  v_light = 0.2 + 0.8 * max(dot(normalize(a_nrm), vec3(0.3, 0.5, 0.8)), 0.0);\n"
                                  "  gl_Position = vec4(a_pos, 1.0);\n"
                                  "}\n";
static const char *const fs_src = "#version 330 core\n"
                                  "in float v_light;\n"
                                  "out vec4 o_col;\n"
                                  "void main() { o_col = vec4(vec3(0.9, 0.85, 0.8) * v_light, 1.0); }\n";

/* A sphere of NTRI triangles (position, normal), radius 0.9. */
static float *sphere(int *nvert)
{
    int st = 100, sl = NTRI / (2 * st);
    float *v = malloc(sizeof(float) * 6 * 6 * (size_t)(st * sl)), *p = v;
    if (!v)
        return NULL;
    for (int i = 0; i < st; i++)
        for (int j = 0; j < sl; j++) {
            double th[2] = {M_PI * i / st, M_PI * (i + 1) / st}, ph[2] = {2 * M_PI * j / sl, 2 * M_PI * (j + 1) / sl};
            int quad[6][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
            for (int k = 0; k < 6; k++) {
                double t = th[quad[k][0]], f = ph[quad[k][1]];
                double x = sin(t) * cos(f), y = cos(t), z = sin(t) * sin(f);
                *p++ = (float)(0.9 * x * FH / FW);
                *p++ = (float)(0.9 * y);
                *p++ = (float)(0.5 * z);
                *p++ = (float)x;
                *p++ = (float)y;
                *p++ = (float)-z;
            }
        }
    *nvert = 6 * st * sl;
    return v;
}

static int frame(rnd_gl *g, const rnd_gl_target *t, int nvert, rnd_canvas *c)
{
    const rnd_glapi *gl = rnd_gl_api(g);
    if (rnd_gl_begin_target(g, FW, FH, t) != RND_OK)
        return -1;
    gl->ClearColor(1, 1, 1, 1);
    gl->ClearDepth(1.0);
    gl->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl->Enable(GL_DEPTH_TEST);
    gl->DrawArrays(GL_TRIANGLES, 0, nvert);
    gl->Disable(GL_DEPTH_TEST);
    return rnd_gl_read(g, c);
}

/* One process's measurements: t[NT] in ms; 0 when all ran. */
static int measure(double *t)
{
    rnd_gl *g = NULL;
    rnd_canvas c = {0};
    char why[512];
    int nvert = 0, rc = -1;
    float *v = sphere(&nvert);
    const rnd_gl_target ms = {24, 4};
    if (!v || rnd_canvas_alloc(&c, FW, FH) != RND_OK)
        goto done;
    double t0 = now_ms();
    if (rnd_gl_new(1600, 1200, &g, why, sizeof why) != RND_OK) {
        fprintf(stderr, "bench_gl: rnd_gl_new: %s\n", why);
        goto done;
    }
    t[T_NEW] = now_ms() - t0;

    t0 = now_ms();
    const rnd_glapi *gl = rnd_gl_api(g);
    if (rnd_gl_begin(g, 1, 1) != RND_OK)
        goto done;
    GLuint vs = gl->CreateShader(GL_VERTEX_SHADER), fs = gl->CreateShader(GL_FRAGMENT_SHADER), prog, vao, vbo;
    gl->ShaderSource(vs, 1, &vs_src, NULL);
    gl->ShaderSource(fs, 1, &fs_src, NULL);
    gl->CompileShader(vs);
    gl->CompileShader(fs);
    prog = gl->CreateProgram();
    gl->AttachShader(prog, vs);
    gl->AttachShader(prog, fs);
    gl->LinkProgram(prog);
    gl->DeleteShader(vs);
    gl->DeleteShader(fs);
    gl->UseProgram(prog);
    gl->GenVertexArrays(1, &vao);
    gl->BindVertexArray(vao);
    gl->GenBuffers(1, &vbo);
    gl->BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(float) * 6 * (size_t)nvert), v, GL_STATIC_DRAW);
    gl->VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void *)0);
    gl->VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void *)(3 * sizeof(float)));
    gl->EnableVertexAttribArray(0);
    gl->EnableVertexAttribArray(1);
    if (frame(g, &ms, nvert, &c) != RND_OK)
        goto done;
    t[T_FIRST] = now_ms() - t0;

    double w[FRAMES], p[FRAMES];
    for (int i = 0; i < FRAMES; i++) {
        t0 = now_ms();
        if (frame(g, &ms, nvert, &c) != RND_OK)
            goto done;
        w[i] = now_ms() - t0;
    }
    for (int i = 0; i < FRAMES; i++) {
        t0 = now_ms();
        if (frame(g, NULL, nvert, &c) != RND_OK)
            goto done;
        p[i] = now_ms() - t0;
    }
    t[T_WARM] = median(w, FRAMES);
    t[T_PLAIN] = median(p, FRAMES);
    if (getenv("BENCH_GL_PNG"))
        rnd_png_write_file(getenv("BENCH_GL_PNG"), &c, NULL, NULL);
    gl->DeleteBuffers(1, &vbo);
    gl->DeleteVertexArrays(1, &vao);
    gl->DeleteProgram(prog);
    rnd_gl_free(g);
    g = NULL;

    /* the 2-D renderer, a fresh context of the same backend */
    rnd_ctx *ctx = NULL;
    t0 = now_ms();
    if (rnd_ctx_new(&ctx, why, sizeof why) != RND_OK) {
        fprintf(stderr, "bench_gl: rnd_ctx_new: %s\n", why);
        goto done;
    }
    t[T_CTX] = now_ms() - t0;
    static double xs[2000], ys[2000];
    for (int i = 0; i < 2000; i++) {
        xs[i] = 0.2 * i / 1999.0;
        ys[i] = 10.0 / (1.0 + exp(-(xs[i] - 0.05) / 0.01));
    }
    rnd_fig *f = rnd_fig_new(2, 2);
    for (int r = 0; r < 2; r++)
        for (int k = 0; k < 2; k++) {
            rnd_panel *pn = rnd_fig_panel(f, r, k);
            rnd_panel_set_title(pn, "Position");
            rnd_panel_set_xlabel(pn, "t (s)");
            rnd_panel_set_ylabel(pn, "θ (°)");
            rnd_panel_line(pn, xs, ys, 2000, 1, "θ");
        }
    rnd_canvas fc = {0};
    t0 = now_ms();
    int frc = rnd_fig_render(ctx, f, &fc);
    t[T_FIG] = now_ms() - t0;
    rnd_canvas_release(&fc);
    rnd_fig_free(f);
    rnd_ctx_free(ctx);
    rc = frc == RND_OK ? 0 : -1;
done:
    rnd_gl_free(g);
    rnd_canvas_release(&c);
    free(v);
    return rc;
}

/* RUNS fresh processes of backend b: medians into med[NT]. */
static int bench_backend(const char *b, double *med)
{
    double all[NT][RUNS];
    for (int r = 0; r < RUNS; r++) {
        int fd[2];
        if (pipe(fd) != 0)
            return -1;
        pid_t pid = fork();
        if (pid < 0)
            return -1;
        if (pid == 0) {
            double t[NT] = {0};
            close(fd[0]);
            setenv("SACCADE_GL", b, 1);
            int rc = measure(t);
            ssize_t n = write(fd[1], t, sizeof t);
            _exit(rc == 0 && n == (ssize_t)sizeof t ? 0 : 1);
        }
        close(fd[1]);
        double t[NT];
        ssize_t n = read(fd[0], t, sizeof t);
        close(fd[0]);
        int st = 0;
        waitpid(pid, &st, 0);
        if (n != (ssize_t)sizeof t || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
            fprintf(stderr, "bench_gl: %s: run %d failed\n", b, r);
            return -1;
        }
        for (int k = 0; k < NT; k++)
            all[k][r] = t[k];
    }
    for (int k = 0; k < NT; k++)
        med[k] = median(all[k], RUNS);
    return 0;
}

int main(void)
{
    char list[64];
    double med[2][NT];
    const char *name[2] = {NULL, NULL};
    int nb = 0;
    snprintf(list, sizeof list, "%s", rnd_gl_backends());
    for (char *b = strtok(list, " "); b && nb < 2; b = strtok(NULL, " ")) {
        if (bench_backend(b, med[nb]) != 0)
            return 1;
        name[nb++] = b;
    }
    printf("bench_gl: GL backends, median of %d fresh processes each (ms)\n", RUNS);
    printf("  %-34s", "");
    for (int i = 0; i < nb; i++)
        printf(" %10s", name[i]);
    printf("\n");
    for (int k = 0; k < NT; k++) {
        printf("  %-34s", tname[k]);
        for (int i = 0; i < nb; i++)
            printf(" %10.1f", med[i][k]);
        printf("\n");
    }
    return 0;
}
