/* unit_gl.c - the GL backends (render/gl.h), checked on their pixels.
 *
 * For every backend of this build (rnd_gl_backends): a context is created
 * by SACCADE_GL and says which backend it is; known scenes land where they
 * should (clear colour, a scissored band in canvas rows 0..4, a shaded
 * triangle); the depth target shows the near triangle drawn before the far
 * one (and the far one without the test, and on the plain target, which
 * has no depth buffer); multisampling gives coverage steps of 1/samples on
 * a diagonal edge where the single-sampled target has none; targets of
 * several kinds and sizes alternate in one context.  With both backends:
 * contexts of both live in one process and their scenes, and a figure
 * rendered through plot.h, are compared pixel for pixel (tolerance 0: both
 * run Mesa's llvmpipe of one release into the same framebuffer objects),
 * and a target grown in one context after the other drew a smaller one is
 * drawn over its full width (check_both_sizes).
 * SACCADE_GL and SACCADE_EGL_PLATFORM values that are wrong fail with a
 * message naming the variable and the accepted values.
 *
 * Helper modes for tests/cli_gl.sh: "unit_gl --backends" prints
 * rnd_gl_backends(); "unit_gl --compare A.png B.png" compares two PNGs'
 * pixels (exit 0 identical, 1 different, 2 unreadable). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "membuf.h"
#include "render/figure.h"
#include "render/gl.h"

/* The LeakSanitizer suppression of OSMesa's own state is in gl_osmesa.c. */

#define W 64
#define H 48

/* ---- a tiny scene: one shader, triangles of x, y, z, r, g, b ---------------- */

typedef struct scene {
    rnd_gl *g;
    const rnd_glapi *gl;
    GLuint prog, vao, vbo;
} scene;

static const char *const vs_src = "#version 330 core\n"
                                  "layout(location = 0) in vec3 a_pos;\n"
                                  "layout(location = 1) in vec3 a_col;\n"
                                  "out vec3 v_col;\n"
                                  "void main() { v_col = a_col; gl_Position = vec4(a_pos, 1.0); }\n";
static const char *const fs_src = "#version 330 core\n"
                                  "in vec3 v_col;\n"
                                  "out vec4 o_col;\n"
                                  "void main() { o_col = vec4(v_col, 1.0); }\n";

static GLuint compile(const rnd_glapi *gl, GLenum type, const char *src)
{
    GLuint sh = gl->CreateShader(type);
    GLint ok = 0;
    gl->ShaderSource(sh, 1, &src, NULL);
    gl->CompileShader(sh);
    gl->GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[512] = "";
        gl->GetShaderInfoLog(sh, (GLsizei)sizeof log, NULL, log);
        fprintf(stderr, "shader: %s\n", log);
    }
    return sh;
}

/* Shader and buffers in g's context (current: right after a begin). */
static int scene_init(scene *s, rnd_gl *g)
{
    memset(s, 0, sizeof *s);
    s->g = g;
    s->gl = rnd_gl_api(g);
    const rnd_glapi *gl = s->gl;
    if (rnd_gl_begin(g, W, H) != RND_OK)
        return -1;
    GLuint vs = compile(gl, GL_VERTEX_SHADER, vs_src), fs = compile(gl, GL_FRAGMENT_SHADER, fs_src);
    GLint ok = 0;
    s->prog = gl->CreateProgram();
    gl->AttachShader(s->prog, vs);
    gl->AttachShader(s->prog, fs);
    gl->LinkProgram(s->prog);
    gl->DeleteShader(vs);
    gl->DeleteShader(fs);
    gl->GetProgramiv(s->prog, GL_LINK_STATUS, &ok);
    gl->GenVertexArrays(1, &s->vao);
    gl->BindVertexArray(s->vao);
    gl->GenBuffers(1, &s->vbo);
    gl->BindBuffer(GL_ARRAY_BUFFER, s->vbo);
    gl->VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void *)0);
    gl->VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void *)(3 * sizeof(float)));
    gl->EnableVertexAttribArray(0);
    gl->EnableVertexAttribArray(1);
    return ok && gl->GetError() == GL_NO_ERROR ? 0 : -1;
}

static void scene_free(scene *s)
{
    if (!s->g || rnd_gl_begin(s->g, 1, 1) != RND_OK)
        return;
    s->gl->DeleteBuffers(1, &s->vbo);
    s->gl->DeleteVertexArrays(1, &s->vao);
    s->gl->DeleteProgram(s->prog);
}

/* Draw n vertices (6 floats each) as triangles into the bound target. */
static void scene_draw(scene *s, const float *v, int n)
{
    const rnd_glapi *gl = s->gl;
    gl->UseProgram(s->prog);
    gl->BindVertexArray(s->vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, s->vbo);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(n * 6 * (int)sizeof(float)), v, GL_STREAM_DRAW);
    gl->DrawArrays(GL_TRIANGLES, 0, n);
}

static void scene_clear(scene *s, float r, float g, float b)
{
    s->gl->Disable(GL_SCISSOR_TEST);
    s->gl->ClearColor(r, g, b, 1.0f);
    s->gl->ClearDepth(1.0);
    s->gl->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

/* GL_KEEP=dir: write the test's pictures there, to look at. */
static void keep(const char *backend, const char *what, const rnd_canvas *c)
{
    const char *dir = getenv("GL_KEEP");
    char path[512];
    if (!dir || !*dir)
        return;
    snprintf(path, sizeof path, "%s/%s-%s.png", dir, backend, what);
    if (rnd_png_write_file(path, c, NULL, NULL) != RND_OK)
        fprintf(stderr, "unit_gl: cannot write %s\n", path);
}

static int is_rgb(const rnd_canvas *c, int x, int y, int r, int g, int b)
{
    const unsigned char *p = rnd_canvas_at(c, x, y);
    return p[0] == r && p[1] == g && p[2] == b;
}

/* ---- the scenes ------------------------------------------------------------- */

/* A near red triangle (z -0.5) and, drawn after it, a far blue one (z +0.5)
 * that covers it and more.  With the depth test the centre stays red. */
static const float near_far[] = {
    /* near, red */
    -0.5f, -0.5f, -0.5f, 1, 0, 0, 0.5f, -0.5f, -0.5f, 1, 0, 0, 0.0f, 0.5f, -0.5f, 1, 0, 0,
    /* far, blue: the whole window */
    -1.0f, -1.0f, 0.5f, 0, 0, 1, 3.0f, -1.0f, 0.5f, 0, 0, 1, -1.0f, 3.0f, 0.5f, 0, 0, 1};

/* Draw near_far into target t (depth test on or off); centre into *mid,
 * a corner (only the far one covers it) into *corner. */
static int depth_scene(scene *s, const rnd_gl_target *t, int test, rnd_canvas *c)
{
    int rc = rnd_gl_begin_target(s->g, W, H, t);
    if (rc)
        return rc;
    scene_clear(s, 1, 1, 1);
    if (test) {
        s->gl->Enable(GL_DEPTH_TEST);
        s->gl->DepthFunc(GL_LESS);
    }
    scene_draw(s, near_far, 6);
    s->gl->Disable(GL_DEPTH_TEST);
    return rnd_gl_read(s->g, c);
}

/* White, and a black triangle whose long edge runs from (0, 0) to (W, 0.37 H)
 * in pixels: a diagonal that crosses pixels at every coverage. */
static int edge_scene(scene *s, const rnd_gl_target *t, int w, int h, rnd_canvas *c)
{
    const float e = 2.0f * 0.37f - 1.0f;
    const float v[] = {-1, -1, 0, 0, 0, 0, 1, e, 0, 0, 0, 0, -1, 1, 0, 0, 0, 0};
    int rc = rnd_gl_begin_target(s->g, w, h, t);
    if (rc)
        return rc;
    scene_clear(s, 1, 1, 1);
    scene_draw(s, v, 3);
    return rnd_gl_read(s->g, c);
}

/* Pixels neither black nor white (channel 0; the scene is grey). */
static int count_partial(const rnd_canvas *c)
{
    int n = 0;
    for (int y = 0; y < c->h; y++)
        for (int x = 0; x < c->w; x++) {
            int v = rnd_canvas_at(c, x, y)[0];
            n += v != 0 && v != 255;
        }
    return n;
}

/* Of the partial pixels, those whose darkness is not a multiple of
 * 255/samples (+-2): a resolve of 'samples' samples gives only those. */
static int count_off_steps(const rnd_canvas *c, int samples)
{
    int n = 0;
    for (int y = 0; y < c->h; y++)
        for (int x = 0; x < c->w; x++) {
            int v = 255 - rnd_canvas_at(c, x, y)[0], best = 255;
            if (v == 0 || v == 255)
                continue;
            for (int k = 1; k < samples; k++) {
                int d = abs(v - (255 * k + samples / 2) / samples);
                best = d < best ? d : best;
            }
            n += best > 2;
        }
    return n;
}

/* Total darkness in pixels of full coverage. */
static double coverage(const rnd_canvas *c)
{
    double sum = 0.0;
    for (int y = 0; y < c->h; y++)
        for (int x = 0; x < c->w; x++)
            sum += (255 - rnd_canvas_at(c, x, y)[0]) / 255.0;
    return sum;
}

/* ---- the Renderer chunk of png.h ------------------------------------------- */

static void text_renderer(void *user, const char *key, const char *value)
{
    if (!strcmp(key, "Renderer"))
        snprintf(user, 64, "%s", value);
}

/* The Renderer tEXt of a 4x4 PNG written with meta (NULL allowed):
 * "(none)" when there is no such chunk, "(error)" when it fails. */
static void png_renderer(const rnd_png_meta *meta, char out[64])
{
    rnd_canvas c = {0};
    membuf m = {0};
    snprintf(out, 64, "(error)");
    if (rnd_canvas_alloc(&c, 4, 4) == RND_OK) {
        memset(c.pixels, 200, (size_t)c.stride * 4);
        rnd_canvas back = {0};
        if (rnd_png_write(&c, meta, NULL, mem_write, &m) == RND_OK) {
            snprintf(out, 64, "(none)");
            if (rnd_png_read(m.p, m.n, &back, text_renderer, out) != RND_OK)
                snprintf(out, 64, "(error)");
        }
        rnd_canvas_release(&back);
    }
    rnd_canvas_release(&c);
    free(m.p);
}

/* ---- per backend ------------------------------------------------------------ */

static rnd_gl *open_backend(const char *name)
{
    rnd_gl *g = NULL;
    char why[512];
    setenv("SACCADE_GL", name, 1);
    int rc = rnd_gl_new(W, H, &g, why, sizeof why);
    unsetenv("SACCADE_GL");
    CHECK(rc == RND_OK && g, "%s: rnd_gl_new: %s: %s", name, rnd_strerror(rc), why);
    return rc == RND_OK ? g : NULL;
}

static void check_known_scene(const char *name, scene *s)
{
    rnd_canvas c = {0};
    rnd_canvas_alloc(&c, W, H);
    const rnd_glapi *gl = s->gl;
    CHECK(rnd_gl_begin(s->g, W, H) == RND_OK, "%s: begin: %s", name, rnd_gl_errmsg(s->g));
    /* 0.2, 0.4, 0.6 are exactly 51, 102, 153 of 255 */
    scene_clear(s, 0.2f, 0.4f, 0.6f);
    gl->Enable(GL_SCISSOR_TEST);
    gl->Scissor(10, 0, 10, 5); /* GL rows 0..4 = canvas rows 0..4 (gl.h) */
    gl->ClearColor(1, 0, 0, 1);
    gl->Clear(GL_COLOR_BUFFER_BIT);
    gl->Disable(GL_SCISSOR_TEST);
    /* a green triangle over the lower right corner of the window */
    const float tri_lr[] = {1, -1, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 1, 0};
    scene_draw(s, tri_lr, 3);
    int rc = rnd_gl_read(s->g, &c);
    CHECK(rc == RND_OK, "%s: read: %s %s", name, rnd_strerror(rc), rnd_gl_errmsg(s->g));
    CHECK(is_rgb(&c, 0, H - 1, 51, 102, 153) && is_rgb(&c, 30, 20, 51, 102, 153), "%s: clear colour", name);
    CHECK(is_rgb(&c, 10, 0, 255, 0, 0) && is_rgb(&c, 19, 4, 255, 0, 0), "%s: scissored band at canvas rows 0..4",
          name);
    CHECK(is_rgb(&c, 10, 5, 51, 102, 153) && is_rgb(&c, 9, 0, 51, 102, 153) && is_rgb(&c, 20, 4, 51, 102, 153),
          "%s: band ends at row 5 and columns 9, 20", name);
    /* NDC (1, -1) is GL row 0, canvas row 0: the triangle's right angle is
     * at the canvas's top right */
    CHECK(is_rgb(&c, W - 2, 1, 0, 255, 0), "%s: triangle at the top right of the canvas", name);
    CHECK(is_rgb(&c, W - 2, H - 2, 51, 102, 153), "%s: nothing at the bottom right", name);
    keep(name, "known", &c);
    rnd_canvas_release(&c);
}

static void check_depth(const char *name, scene *s)
{
    rnd_canvas c = {0};
    rnd_canvas_alloc(&c, W, H);
    const rnd_gl_target d24 = {24, 0}, d16 = {16, 0}, d24ms = {24, 4}, plain = {0, 0};
    int rc = depth_scene(s, &d24, 1, &c);
    CHECK(rc == RND_OK, "%s: depth 24: %s %s", name, rnd_strerror(rc), rnd_gl_errmsg(s->g));
    CHECK(is_rgb(&c, W / 2, H / 2, 255, 0, 0), "%s: depth 24: the near (red) triangle at the centre", name);
    CHECK(is_rgb(&c, 1, 1, 0, 0, 255), "%s: depth 24: the far (blue) one around it", name);
    keep(name, "depth", &c);
    rc = depth_scene(s, &d16, 1, &c);
    CHECK(rc == RND_OK && is_rgb(&c, W / 2, H / 2, 255, 0, 0), "%s: depth 16: near triangle in front", name);
    rc = depth_scene(s, &d24ms, 1, &c);
    CHECK(rc == RND_OK && is_rgb(&c, W / 2, H / 2, 255, 0, 0), "%s: depth 24 + 4x MSAA: near triangle in front",
          name);
    /* the checks above could fail: without the test the later (far) one wins */
    rc = depth_scene(s, &d24, 0, &c);
    CHECK(rc == RND_OK && is_rgb(&c, W / 2, H / 2, 0, 0, 255), "%s: depth test off: the far triangle drawn last",
          name);
    /* the plain target (today's) has no depth buffer: the test always passes */
    rc = depth_scene(s, &plain, 1, &c);
    CHECK(rc == RND_OK && is_rgb(&c, W / 2, H / 2, 0, 0, 255), "%s: plain target: no depth buffer", name);
    rnd_canvas_release(&c);
}

static void check_msaa(const char *name, scene *s)
{
    rnd_canvas c = {0};
    const int w = 200, h = 150; /* larger than the context's first target: both grow */
    rnd_canvas_alloc(&c, w, h);
    /* corners (0, 0), (w, 0.37 h), (0, h) in pixels: base h on x = 0,
     * apex at x = w, area w h / 2 */
    const double area = 0.5 * w * h;
    const rnd_gl_target ss = {0, 0}, ms4 = {0, 4}, ms8 = {0, 8};
    int rc = edge_scene(s, &ss, w, h, &c);
    CHECK(rc == RND_OK, "%s: edge, 1 sample: %s %s", name, rnd_strerror(rc), rnd_gl_errmsg(s->g));
    int p0 = count_partial(&c);
    double a0 = coverage(&c);
    CHECK(p0 == 0, "%s: 1 sample: %d partial pixels (want 0)", name, p0);
    keep(name, "edge-1", &c);
    rc = edge_scene(s, &ms4, w, h, &c);
    CHECK(rc == RND_OK, "%s: edge, 4x MSAA: %s %s", name, rnd_strerror(rc), rnd_gl_errmsg(s->g));
    int p4 = count_partial(&c), off4 = count_off_steps(&c, 4);
    double a4 = coverage(&c);
    keep(name, "edge-4", &c);
    printf("gl: %s: diagonal edge %dx%d: %d partial pixels with 4x MSAA, %d with 1 sample\n", name, w, h, p4, p0);
    /* the two slanted edges cross about 2 w + h = 550 pixels (the third
     * lies on a pixel boundary); a crossed pixel has 0..4 samples covered,
     * so at least a third of them show a step (309 measured) */
    CHECK(p4 > (2 * w + h) / 3 && p4 <= 2 * w + h, "%s: 4x MSAA: %d partial pixels along the edge", name, p4);
    CHECK(off4 == 0, "%s: 4x MSAA: %d partial pixels not a multiple of 1/4", name, off4);
    CHECK_NEAR(a0, area, 0.01 * area, "1 sample: covered area (pixels)");
    CHECK_NEAR(a4, area, 0.005 * area, "4x MSAA: covered area (pixels)");
    if (rnd_gl_max_samples(s->g) >= 8) {
        rc = edge_scene(s, &ms8, w, h, &c);
        int p8 = count_partial(&c), off8 = count_off_steps(&c, 8);
        CHECK(rc == RND_OK && p8 > (2 * w + h) / 3 && off8 == 0, "%s: 8x MSAA: rc %d, %d partial, %d off 1/8 steps", name, rc,
              p8, off8);
    } else {
        rc = rnd_gl_begin_target(s->g, w, h, &ms8);
        CHECK(rc == RND_ESIZE && strstr(rnd_gl_errmsg(s->g), "GL_MAX_SAMPLES"),
              "%s: 8 samples above GL_MAX_SAMPLES %d: rc %d, \"%s\"", name, rnd_gl_max_samples(s->g), rc,
              rnd_gl_errmsg(s->g));
    }
    /* rnd_gl_read_area: the area equals the full read's pixels there, the
     * rest of the canvas keeps what it had (grey 77 here), both with the
     * multisampled target (the resolve of the area) and the plain one */
    for (int k = 0; k < 2; k++) {
        const rnd_gl_target *t = k ? &ms4 : &ss;
        rnd_canvas full = {0}, part = {0};
        rnd_canvas_alloc(&full, w, h);
        rnd_canvas_alloc(&part, w, h);
        int ax = 37, ay = 21, aw = 101, ah = 64;
        rc = edge_scene(s, t, w, h, &full);
        /* one area (rnd_gl_read_area), then three rectangles, one of them
         * empty (rnd_gl_read_rects) */
        const int rects[4][4] = {{5, 2, 60, 20}, {70, 20, 71, 20}, {90, 30, 150, 77}, {w - 5, h - 3, w, h}};
        for (int pass = 0; pass < 2; pass++) {
            memset(part.pixels, 77, (size_t)part.stride * (size_t)h);
            int rc2 = pass ? rnd_gl_read_rects(s->g, &part, rects, 4) : rnd_gl_read_area(s->g, &part, ax, ay, aw, ah);
            long in_diff = 0, out_kept = 0, out_n = 0;
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++) {
                    const unsigned char *a = rnd_canvas_at(&full, x, y), *b = rnd_canvas_at(&part, x, y);
                    int in = 0;
                    if (!pass)
                        in = x >= ax && x < ax + aw && y >= ay && y < ay + ah;
                    for (int r = 0; pass && r < 4; r++)
                        in |= x >= rects[r][0] && x < rects[r][2] && y >= rects[r][1] && y < rects[r][3];
                    if (in)
                        in_diff += memcmp(a, b, 3) != 0;
                    else {
                        out_n++;
                        out_kept += b[0] == 77 && b[1] == 77 && b[2] == 77;
                    }
                }
            CHECK(rc == RND_OK && rc2 == RND_OK && in_diff == 0 && out_kept == out_n,
                  "%s: %s %d samples: rc %d %d, %ld pixels differ inside, %ld of %ld kept outside", name,
                  pass ? "rnd_gl_read_rects" : "rnd_gl_read_area", t->samples, rc, rc2, in_diff, out_kept, out_n);
        }
        static const int bad[2][4] = {{0, 0, 10, 10}, {10, 10, 5, 20}};
        memset(part.pixels, 77, (size_t)part.stride * (size_t)h);
        CHECK(rnd_gl_read_rects(s->g, &part, bad, 2) == RND_EINVAL && rnd_canvas_at(&part, 0, 0)[0] == 77 &&
                  rnd_gl_read_rects(s->g, &part, NULL, 0) == RND_OK && rnd_gl_read_rects(s->g, &part, rects, -1) == RND_EINVAL,
              "%s: rnd_gl_read_rects: a reversed rectangle refused before anything is read", name);
        CHECK(rnd_gl_read_area(s->g, &part, w - 10, 0, 11, 5) == RND_EINVAL &&
                  rnd_gl_read_area(s->g, &part, -1, 0, 5, 5) == RND_EINVAL &&
                  rnd_gl_read_area(s->g, &part, 0, 0, 0, 0) == RND_OK,
              "%s: rnd_gl_read_area: an area outside the target refused, an empty one read", name);
        rnd_canvas_release(&full);
        rnd_canvas_release(&part);
    }
    /* the plain target again, smaller, after the resolve wrote into it */
    rnd_canvas small = {0};
    rnd_canvas_alloc(&small, 32, 32);
    rc = edge_scene(s, NULL, 32, 32, &small);
    CHECK(rc == RND_OK && count_partial(&small) == 0 && is_rgb(&small, 1, 30, 0, 0, 0) &&
              is_rgb(&small, 30, 30, 255, 255, 255),
          "%s: plain target after MSAA: rc %d", name, rc);
    rnd_canvas_release(&small);
    rnd_canvas_release(&c);
}

/* A wide and then a tall target in one context: covering both (16384 x
 * 16384 with 4 samples and depth, 8 GiB) is more than llvmpipe gives, so
 * the second one is made alone; a fresh context, since what it grows to
 * stays. */
static void check_wide_tall(void)
{
    rnd_gl *g = NULL;
    char why[256];
    if (rnd_gl_new(64, 64, &g, why, sizeof why) != RND_OK)
        return;
    const rnd_gl_target t = {24, 4};
    int rc1 = rnd_gl_begin_target(g, 16384, 64, &t);
    if (rc1 == RND_ESIZE) {
        printf("gl: wide then tall: skipped (16384 over this GL's limit)\n");
    } else {
        int rc2 = rnd_gl_begin_target(g, 64, 16384, &t);
        rnd_canvas c = {0};
        rnd_canvas_alloc(&c, 64, 16384);
        const rnd_glapi *a = rnd_gl_api(g);
        a->ClearColor(0, 1, 0, 1);
        a->Clear(GL_COLOR_BUFFER_BIT);
        int rc3 = rc2 ? rc2 : rnd_gl_read(g, &c);
        CHECK(rc1 == RND_OK && rc2 == RND_OK && rc3 == RND_OK && is_rgb(&c, 63, 16383, 0, 255, 0),
              "wide then tall 4x targets: rc %d %d %d (%s)", rc1, rc2, rc3, rnd_gl_errmsg(g));
        rnd_canvas_release(&c);
    }
    rnd_gl_free(g);
}

static void check_bad_targets(const char *name, rnd_gl *g)
{
    const rnd_gl_target d8 = {8, 0}, s3 = {0, 3}, s32 = {0, 32};
    int rc = rnd_gl_begin_target(g, W, H, &d8);
    CHECK(rc == RND_EINVAL && strstr(rnd_gl_errmsg(g), "depth_bits 8"), "%s: depth 8: rc %d \"%s\"", name, rc,
          rnd_gl_errmsg(g));
    rc = rnd_gl_begin_target(g, W, H, &s3);
    CHECK(rc == RND_EINVAL && strstr(rnd_gl_errmsg(g), "samples 3"), "%s: samples 3: rc %d \"%s\"", name, rc,
          rnd_gl_errmsg(g));
    rc = rnd_gl_begin_target(g, W, H, &s32);
    CHECK(rc == RND_EINVAL, "%s: samples 32: rc %d", name, rc);
    rc = rnd_gl_begin(g, 100000, 10);
    CHECK(rc == RND_ESIZE && strstr(rnd_gl_errmsg(g), "GL_MAX_RENDERBUFFER_SIZE"), "%s: huge target: rc %d \"%s\"",
          name, rc, rnd_gl_errmsg(g));
    CHECK(rnd_gl_begin(g, 0, 10) == RND_EINVAL, "%s: zero width", name);
}

static void check_backend(const char *name)
{
    rnd_gl *g = open_backend(name);
    if (!g)
        return;
    CHECK(!strcmp(rnd_gl_backend_of(g), name), "%s: rnd_gl_backend_of says %s", name, rnd_gl_backend_of(g));
    CHECK(rnd_gl_backend() && !strcmp(rnd_gl_backend(), name), "%s: rnd_gl_backend() says %s", name,
          rnd_gl_backend() ? rnd_gl_backend() : "NULL");
    int major = 0, minor = 0;
    CHECK(sscanf(rnd_gl_describe(g), "%d.%d", &major, &minor) == 2 && major * 10 + minor >= 33,
          "%s: GL >= 3.3: \"%s\"", name, rnd_gl_describe(g));
    /* GL 3.x requires GL_MAX_SAMPLES >= 4 */
    CHECK(rnd_gl_max_samples(g) >= 4, "%s: GL_MAX_SAMPLES %d", name, rnd_gl_max_samples(g));
    char ren[64];
    png_renderer(NULL, ren);
    CHECK(!strcmp(ren, name), "%s: a PNG's Renderer chunk says \"%s\"", name, ren);
    png_renderer(&(rnd_png_meta){.renderer = "by hand"}, ren);
    CHECK(!strcmp(ren, "by hand"), "%s: meta.renderer given: \"%s\"", name, ren);
    png_renderer(&(rnd_png_meta){.renderer = ""}, ren);
    CHECK(!strcmp(ren, "(none)"), "%s: meta.renderer \"\": no chunk, got \"%s\"", name, ren);
    printf("gl: %s: %s, GL_MAX_SAMPLES %d\n", name, rnd_gl_describe(g), rnd_gl_max_samples(g));
    scene s;
    CHECK(scene_init(&s, g) == 0, "%s: shader and buffers", name);
    check_known_scene(name, &s);
    check_depth(name, &s);
    check_msaa(name, &s);
    check_bad_targets(name, g);
    scene_free(&s);
    rnd_gl_free(g);
}

/* ---- choice of backend ------------------------------------------------------ */

static void check_choice(void)
{
    const char *have = rnd_gl_backends();
    char why[512];
    rnd_gl *g = NULL;
    CHECK(!strcmp(have, "osmesa egl") || !strcmp(have, "osmesa") || !strcmp(have, "egl"), "backends \"%s\"", have);

    /* unset: the first of the build's list */
    unsetenv("SACCADE_GL");
    int rc = rnd_gl_new(8, 8, &g, why, sizeof why);
    CHECK(rc == RND_OK && !strncmp(rnd_gl_backend_of(g), have, strlen(rnd_gl_backend_of(g))),
          "SACCADE_GL unset: %s, not the first of \"%s\" (%s)", g ? rnd_gl_backend_of(g) : "none", have, why);
    rnd_gl_free(g);
    g = NULL;

    const char *bad[] = {"bogus", "OSMESA", "egl ", "glx"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        setenv("SACCADE_GL", bad[i], 1);
        rc = rnd_gl_new(8, 8, &g, why, sizeof why);
        char want[64];
        snprintf(want, sizeof want, "SACCADE_GL=%s:", bad[i]);
        CHECK(rc == RND_EINVAL && !g && strstr(why, want) && strstr(why, "accepted values: osmesa, egl"),
              "SACCADE_GL=\"%s\": rc %d, \"%s\"", bad[i], rc, why);
        CHECK(rnd_gl_env_check(why, sizeof why) == RND_EINVAL && strstr(why, want), "rnd_gl_env_check(%s): \"%s\"",
              bad[i], why);
    }
    /* a real name this build left out */
    const char *names[] = {"osmesa", "egl"};
    for (int i = 0; i < 2; i++) {
        setenv("SACCADE_GL", names[i], 1);
        int built = strstr(have, names[i]) != NULL;
        CHECK((rnd_gl_env_check(why, sizeof why) == RND_OK) == built, "rnd_gl_env_check(%s) with \"%s\": \"%s\"",
              names[i], have, why);
        if (!built) {
            rc = rnd_gl_new(8, 8, &g, why, sizeof why);
            CHECK(rc == RND_EINVAL && !g && strstr(why, "this build has no"), "SACCADE_GL=%s not built: rc %d \"%s\"",
                  names[i], rc, why);
        }
    }
    unsetenv("SACCADE_GL");
    CHECK(rnd_gl_env_check(why, sizeof why) == RND_OK && why[0] == '\0', "rnd_gl_env_check unset: \"%s\"", why);

    if (strstr(have, "egl")) {
        /* the EGL platforms: each alone, and a wrong name */
        const char *plat[] = {"surfaceless", "device"};
        setenv("SACCADE_GL", "egl", 1);
        for (int i = 0; i < 2; i++) {
            setenv("SACCADE_EGL_PLATFORM", plat[i], 1);
            rc = rnd_gl_new(8, 8, &g, why, sizeof why);
            CHECK(rc == RND_OK && g, "SACCADE_EGL_PLATFORM=%s: rc %d \"%s\"", plat[i], rc, why);
            rnd_gl_free(g);
            g = NULL;
        }
        setenv("SACCADE_EGL_PLATFORM", "x11", 1);
        rc = rnd_gl_new(8, 8, &g, why, sizeof why);
        CHECK(rc == RND_EGL && !g && strstr(why, "SACCADE_EGL_PLATFORM=x11") && strstr(why, "surfaceless, device"),
              "SACCADE_EGL_PLATFORM=x11: rc %d \"%s\"", rc, why);
        unsetenv("SACCADE_EGL_PLATFORM");
        unsetenv("SACCADE_GL");
    }
}

/* ---- both backends in one process ------------------------------------------- */

/* Pixels that differ and the largest channel difference. */
static long canvas_diff(const rnd_canvas *a, const rnd_canvas *b, int *maxd)
{
    long n = 0;
    *maxd = 0;
    for (int y = 0; y < a->h; y++)
        for (int x = 0; x < a->w; x++) {
            const unsigned char *p = rnd_canvas_at(a, x, y), *q = rnd_canvas_at(b, x, y);
            int d = 0;
            for (int k = 0; k < 3; k++)
                d = abs(p[k] - q[k]) > d ? abs(p[k] - q[k]) : d;
            n += d > 0;
            *maxd = d > *maxd ? d : *maxd;
        }
    return n;
}

#define FN 300
static double ft[FN], fy[FN], fz[FN], flo[FN], fhi[FN];

/* A figure of most of plot.h: lines, dashes, markers, a band, reference
 * lines, a legend, Unicode text, four panels. */
static rnd_fig *rich_figure(void)
{
    for (int i = 0; i < FN; i++) {
        double t = 0.1 * i / (FN - 1);
        ft[i] = t;
        fy[i] = 10.0 / (1.0 + exp(-(t - 0.03) / 0.005));
        fz[i] = 400.0 * exp(-pow((t - 0.03) / 0.008, 2));
        flo[i] = 0.9 * fy[i];
        fhi[i] = 1.1 * fy[i];
    }
    rnd_fig *f = rnd_fig_new(2, 2);
    rnd_fig_set_size(f, 640, 480);
    rnd_fig_set_title(f, "Backends side by side: θ, dθ/dt");
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    rnd_panel_set_title(p, "Position");
    rnd_panel_set_xlabel(p, "t (s)");
    rnd_panel_set_ylabel(p, "θ (°)");
    rnd_panel_band(p, ft, flo, fhi, FN, 1, "±10 %");
    rnd_panel_line(p, ft, fy, FN, 1, "θ");
    rnd_panel_hline(p, 10.0, "target");
    p = rnd_fig_panel(f, 0, 1);
    rnd_panel_set_title(p, "Velocity");
    rnd_series_set_dash(rnd_panel_line(p, ft, fz, FN, 1, "dθ/dt"), RND_DASH_DASHED);
    rnd_panel_vline(p, 0.03, "peak");
    p = rnd_fig_panel(f, 1, 0);
    rnd_panel_set_title(p, "Phase");
    rnd_series *s = rnd_panel_line(p, fy, fz, FN, 1, "phase");
    rnd_series_set_marker(s, RND_MARKER_CIRCLE, 4);
    rnd_series_set_marker_every(s, 20);
    p = rnd_fig_panel(f, 1, 1);
    rnd_panel_set_title(p, "Dotted, thick");
    s = rnd_panel_line(p, ft, fz, FN, 1, "F");
    rnd_series_set_dash(s, RND_DASH_DOTTED);
    rnd_series_set_width(s, 3);
    rnd_panel_set_legend(p, RND_LEGEND_OUTSIDE);
    return f;
}

static void check_both(void)
{
    rnd_gl *go = open_backend("osmesa"), *ge = open_backend("egl");
    scene so, se;
    if (!go || !ge)
        goto figure;
    CHECK(scene_init(&so, go) == 0 && scene_init(&se, ge) == 0, "shaders in both contexts");
    rnd_canvas a = {0}, b = {0};
    rnd_canvas_alloc(&a, 200, 150);
    rnd_canvas_alloc(&b, 200, 150);
    const rnd_gl_target ms4 = {24, 4};
    /* alternate: each begin must make its own context current */
    int rc = edge_scene(&so, &ms4, 200, 150, &a);
    rc |= edge_scene(&se, &ms4, 200, 150, &b);
    int maxd = 0;
    long n = canvas_diff(&a, &b, &maxd);
    CHECK(rc == 0 && n == 0, "4x MSAA edge: osmesa vs egl: %ld pixels differ, max %d", n, maxd);
    rc = edge_scene(&so, NULL, 200, 150, &a);
    rc |= edge_scene(&se, NULL, 200, 150, &b);
    n = canvas_diff(&a, &b, &maxd);
    CHECK(rc == 0 && n == 0 && count_partial(&a) == 0, "plain edge: osmesa vs egl: %ld pixels differ, max %d", n,
          maxd);
    rnd_canvas_release(&a);
    rnd_canvas_release(&b);
    scene_free(&so);
    scene_free(&se);
figure:
    rnd_gl_free(go);
    rnd_gl_free(ge);
}

/* The 3-D engineer's sequence (issue 15): a 4x MSAA 1280x960 target in the
 * OSMesa context, the same in the EGL one, then a plain 1600x720 target
 * back in the OSMesa one.  Every pixel of the last must be drawn: the
 * edge scene's triangle reaches the right edge, and its white clear must
 * cover columns 1280..1599 too (they once kept the stale contents: the
 * OSMesa context drew into a 1280-wide buffer). */
static void check_both_sizes(void)
{
    rnd_gl *go = open_backend("osmesa"), *ge = open_backend("egl");
    scene so, se;
    rnd_canvas a = {0}, b = {0}, c = {0};
    if (!go || !ge)
        goto done;
    CHECK(scene_init(&so, go) == 0 && scene_init(&se, ge) == 0, "sizes: shaders in both contexts");
    const rnd_gl_target ms4 = {24, 4};
    rnd_canvas_alloc(&a, 1280, 960);
    rnd_canvas_alloc(&b, 1280, 960);
    rnd_canvas_alloc(&c, 1600, 720);
    int rc = edge_scene(&so, &ms4, 1280, 960, &a);
    CHECK(rc == 0, "sizes: osmesa 1280x960 4x MSAA: %s %s", rnd_strerror(rc), rnd_gl_errmsg(go));
    rc = edge_scene(&se, &ms4, 1280, 960, &b);
    CHECK(rc == 0, "sizes: egl 1280x960 4x MSAA: %s %s", rnd_strerror(rc), rnd_gl_errmsg(ge));
    /* poison the canvas so that a pixel GL never wrote shows */
    memset(c.pixels, 0x55, (size_t)c.stride * (size_t)c.h);
    rc = edge_scene(&so, NULL, 1600, 720, &c);
    CHECK(rc == 0, "sizes: osmesa 1600x720 plain: %s %s", rnd_strerror(rc), rnd_gl_errmsg(go));
    if (rc == 0) {
        long grey = 0, white_right = 0, black_right = 0;
        for (int y = 0; y < c.h; y++)
            for (int x = 0; x < c.w; x++) {
                int v = rnd_canvas_at(&c, x, y)[0];
                grey += v != 0 && v != 255;
                if (x >= 1280) {
                    white_right += v == 255;
                    black_right += v == 0;
                }
            }
        /* the triangle's long edge reaches (1600, 0.37 * 720): right of
         * column 1280 both black (below it) and white (above) must show */
        CHECK(grey == 0 && white_right > 0 && black_right > 0,
              "sizes: osmesa 1600x720 after egl: %ld unwritten/grey pixels, right of 1280: %ld white %ld black",
              grey, white_right, black_right);
        keep("both", "sizes-osmesa-1600", &c);
    }
    scene_free(&so);
    scene_free(&se);
done:
    rnd_canvas_release(&a);
    rnd_canvas_release(&b);
    rnd_canvas_release(&c);
    rnd_gl_free(go);
    rnd_gl_free(ge);
}

/* A plot.h figure with each backend's rnd_ctx, both alive. */
static void check_both_figure(void)
{
    rnd_ctx *co = NULL, *ce = NULL;
    char why[512];
    setenv("SACCADE_GL", "osmesa", 1);
    int rc = rnd_ctx_new(&co, why, sizeof why);
    CHECK(rc == 0, "rnd_ctx_new(osmesa): %s", why);
    setenv("SACCADE_GL", "egl", 1);
    rc = rnd_ctx_new(&ce, why, sizeof why);
    CHECK(rc == 0, "rnd_ctx_new(egl): %s", why);
    unsetenv("SACCADE_GL");
    if (co && ce) {
        rnd_fig *f = rich_figure();
        rnd_canvas a = {0}, b = {0};
        int ra = rnd_fig_render(co, f, &a), rb = rnd_fig_render(ce, f, &b);
        CHECK(ra == 0 && rb == 0, "rich figure renders: %s / %s", rnd_ctx_errmsg(co), rnd_ctx_errmsg(ce));
        if (!ra && !rb) {
            int maxd;
            long n2 = canvas_diff(&a, &b, &maxd);
            /* tolerance 0: one llvmpipe, the same GL calls, the same FBO */
            CHECK(a.w == b.w && a.h == b.h && n2 == 0, "plot.h figure: osmesa vs egl: %ld pixels differ, max %d", n2,
                  maxd);
            keep("both", "figure-osmesa", &a);
            keep("both", "figure-egl", &b);
            printf("gl: plot.h figure %dx%d: osmesa vs egl: %ld pixels differ (max channel diff %d)\n", a.w, a.h, n2,
                   maxd);
            /* and again after the other context ran: still the same */
            rnd_canvas a2 = {0};
            CHECK(rnd_fig_render(co, f, &a2) == 0 && canvas_diff(&a, &a2, &maxd) == 0, "osmesa again: same pixels");
            rnd_canvas_release(&a2);
        }
        rnd_canvas_release(&a);
        rnd_canvas_release(&b);
        rnd_fig_free(f);
    }
    rnd_ctx_free(co);
    rnd_ctx_free(ce);
}

/* ---- helper modes ----------------------------------------------------------- */

static int compare_png(const char *pa, const char *pb)
{
    rnd_canvas a = {0}, b = {0};
    int ret = 2;
    if (rnd_png_read_file(pa, &a, NULL, NULL) != RND_OK || rnd_png_read_file(pb, &b, NULL, NULL) != RND_OK) {
        fprintf(stderr, "unit_gl --compare: cannot read %s or %s\n", pa, pb);
        goto done;
    }
    if (a.w != b.w || a.h != b.h) {
        printf("%s vs %s: size %dx%d vs %dx%d\n", pa, pb, a.w, a.h, b.w, b.h);
        ret = 1;
        goto done;
    }
    int maxd;
    long n = canvas_diff(&a, &b, &maxd);
    printf("%s vs %s: %ld of %ld pixels differ, max channel difference %d\n", pa, pb, n, (long)a.w * a.h, maxd);
    ret = n ? 1 : 0;
done:
    rnd_canvas_release(&a);
    rnd_canvas_release(&b);
    return ret;
}

int main(int argc, char **argv)
{
    if (argc == 2 && !strcmp(argv[1], "--backends")) {
        printf("%s\n", rnd_gl_backends());
        return 0;
    }
    if (argc == 4 && !strcmp(argv[1], "--compare"))
        return compare_png(argv[2], argv[3]);
    unsetenv("SACCADE_EGL_PLATFORM");
    CHECK(rnd_gl_backend() == NULL, "rnd_gl_backend() before any context: NULL");
    char ren[64];
    png_renderer(NULL, ren);
    CHECK(!strcmp(ren, "(none)"), "no GL context yet: no Renderer chunk, got \"%s\"", ren);
    check_choice();
    char list[64];
    snprintf(list, sizeof list, "%s", rnd_gl_backends());
    for (char *b = strtok(list, " "); b; b = strtok(NULL, " "))
        check_backend(b);
    check_wide_tall();
    if (strstr(rnd_gl_backends(), "osmesa") && strstr(rnd_gl_backends(), "egl")) {
        check_both();
        check_both_sizes();
        check_both_figure();
    }
    return check_done("gl");
}
