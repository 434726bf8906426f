/* eye3d_gl.c - figure 2.1's GL side: shaders, buffers, the sphere's
 * upload, a frame's uniforms and draw calls (eye3d_impl.h). */
#include "eye3d_impl.h"

#include "grow.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- shaders ------------------------------------------------------------------------- */

static const char e3_vs[] =
    "#version 330 core\n"
    "layout(location = 0) in vec3 a_pos;\n"
    "layout(location = 1) in vec3 a_nrm;\n"
    "layout(location = 2) in vec4 a_color;\n"
    "layout(location = 3) in vec2 a_mat;\n"
    "uniform mat4 u_mvp;\n"
    "uniform float u_scale;\n"
    "out vec3 v_pos;\n"
    "out vec3 v_nrm;\n"
    "out vec4 v_color;\n"
    "flat out vec2 v_mat;\n"
    "void main() {\n"
    "    vec3 p = a_pos * u_scale;\n"
    "    gl_Position = u_mvp * vec4(p, 1.0);\n"
    "    v_pos = p;\n"
    "    v_nrm = a_nrm;\n"
    "    v_color = a_color;\n"
    "    v_mat = a_mat;\n"
    "}\n";

/* Blinn-Phong with a key and a fill light fixed to the camera, ambient
 * 0.3.  Three programs share it.  The globe's (E3_FS_GLOBE) takes its
 * colour from the normal in the eye's own frame (u_eye: head to eye), the
 * front pole +x, with the iris and pupil edges smoothed over a pixel
 * (fwidth), since multisampling smooths only the edges of triangles; the
 * sclera's (E3_FS_SCLERA) is what that computes away from the iris, for
 * the globe's triangles e3_iris_first finds there; the plain one (muscles,
 * axes, annulus) lacks the block.  One program with branches cost every
 * pixel the iris's atan and sines: llvmpipe runs an if as masked code, not
 * a jump, and with multisampling it shades every block a triangle
 * touches, hidden or not (its early depth test feeds the sample masks but
 * never skips the shader).  Each program computes what the one program
 * computed for its pixels, so the pixels are the same (unit_eye3d compares
 * with draw_all, byte for byte). */
#define E3_FS_HEAD                                                                              \
    "#version 330 core\n"                                                                       \
    "in vec3 v_pos;\n"                                                                          \
    "in vec3 v_nrm;\n"                                                                          \
    "in vec4 v_color;\n"                                                                        \
    "flat in vec2 v_mat;\n"                                                                     \
    "uniform vec3 u_campos;\n"                                                                  \
    "uniform vec3 u_l1;\n"                                                                      \
    "uniform vec3 u_l2;\n"                                                                      \
    "uniform mat3 u_eye;\n"                                                                     \
    "uniform vec3 u_sclera, u_iris, u_pupil;\n"                                                 \
    "uniform vec2 u_cos;\n" /* cosines of the iris and pupil angular radii */                   \
    "out vec4 o_color;\n"                                                                       \
    "void main() {\n"                                                                           \
    "    vec3 n = normalize(v_nrm);\n"                                                          \
    "    vec3 base = v_color.rgb;\n"                                                            \
    "    float spec = v_mat.y;\n"
#define E3_FS_GLOBE                                                                             \
    "    if (v_mat.x > 0.5) {\n"                                                                \
    "        n = normalize(v_pos);\n"                                                           \
    "        vec3 e = u_eye * n;\n"                                                             \
    "        float c = e.x, w = max(fwidth(c), 1e-5);\n"                                        \
    "        base = u_sclera;\n"                                                                \
    "        if (c > u_cos.x - 4.0 * w) {\n"                                                    \
    "            float az = atan(e.z, e.y);\n"                                                  \
    "            float rr = clamp((1.0 - c) / (1.0 - u_cos.x), 0.0, 1.0);\n"                    \
    "            vec3 iris = u_iris * (0.82 + 0.12 * sin(37.0 * az) * sin(11.0 * az + 3.0 * rr)\n" \
    "                                 + 0.22 * (1.0 - rr)) * mix(1.0, 0.55, smoothstep(0.8, 1.0, rr));\n" \
    "            float in_iris = smoothstep(u_cos.x - w, u_cos.x + w, c);\n"                    \
    "            float in_pupil = smoothstep(u_cos.y - w, u_cos.y + w, c);\n"                   \
    "            base = mix(mix(u_sclera, iris, in_iris), u_pupil, in_pupil);\n"                \
    "            spec = mix(spec, 0.0, in_pupil);\n"                                            \
    "        }\n"                                                                               \
    "    }\n"
#define E3_FS_TAIL                                                                              \
    "    vec3 v = normalize(u_campos - v_pos);\n"                                               \
    "    if (dot(n, v) < 0.0) n = -n;\n" /* the inside of an open band seen from behind */      \
    "    float d1 = max(dot(n, u_l1), 0.0), d2 = max(dot(n, u_l2), 0.0);\n"                     \
    /* x^64 by six squarings: cheaper than pow's exp2(log2) */                                  \
    "    float s1 = max(dot(n, normalize(u_l1 + v)), 0.0);\n"                                   \
    "    s1 *= s1; s1 *= s1; s1 *= s1; s1 *= s1; s1 *= s1; s1 *= s1;\n"                         \
    "    vec3 col = base * (0.30 + 0.62 * d1 + 0.22 * d2) + vec3(spec * s1);\n"                 \
    "    o_color = vec4(min(col, vec3(1.0)), 1.0);\n"                                           \
    "}\n"

/* the globe's far from the iris: what E3_FS_GLOBE computes there */
#define E3_FS_SCLERA                                                                            \
    "    n = normalize(v_pos);\n"                                                               \
    "    base = u_sclera;\n"

static const char e3_fs_globe[] = E3_FS_HEAD E3_FS_GLOBE E3_FS_TAIL;
static const char e3_fs_plain[] = E3_FS_HEAD E3_FS_TAIL;
static const char e3_fs_sclera[] = E3_FS_HEAD E3_FS_SCLERA E3_FS_TAIL;

/* The clear of the rectangles read back: white, depth 1 (the far plane,
 * what glClear(1.0) writes) at every sample. */
static const char e3_clear_vs[] = "#version 330 core\n"
                                  "layout(location = 0) in vec2 a_pos;\n"
                                  "void main() { gl_Position = vec4(a_pos, 0.0, 1.0); }\n";
static const char e3_clear_fs[] = "#version 330 core\n"
                                  "out vec4 o_color;\n"
                                  "void main() { o_color = vec4(1.0); gl_FragDepth = 1.0; }\n";

static void e3_uniform_col(const rnd_glapi *a, GLint loc, rnd_color c)
{
    a->Uniform3f(loc, (float)(c >> 16 & 0xff) / 255.0f, (float)(c >> 8 & 0xff) / 255.0f, (float)(c & 0xff) / 255.0f);
}

/* ---- life -------------------------------------------------------------------------------- */

/* The sphere into the static buffers (vao[0]): it never changes. */
static int e3_sphere(rnd_eye3d *e)
{
    const rnd_glapi *a = e->api;
    if (e3_sphere_mesh(e) != RND_OK)
        return RND_ENOMEM;
    /* the nearest face plane, from the float corners GL draws */
    e->inscribed = 1.0;
    for (size_t i = 0; i + 2 < e->ni; i += 3) {
        const float *p0 = e->v[e->idx[i]].p, *p1 = e->v[e->idx[i + 1]].p, *p2 = e->v[e->idx[i + 2]].p;
        v3 A = V(p0[0], p0[1], p0[2]), B = V(p1[0], p1[1], p1[2]), C = V(p2[0], p2[1], p2[2]);
        double dist = fabs(vdot(vnorm(vcross(vsub(B, A), vsub(C, A))), A));
        if (dist < e->inscribed)
            e->inscribed = dist;
    }
    /* the corners and the order stay here too: each frame sorts the
     * triangles near the iris first (e3_iris_first) */
    e->sp = malloc(e->nv * 3 * sizeof *e->sp);
    e->sidx = malloc(e->ni * sizeof *e->sidx);
    e->sorder = malloc(e->ni * sizeof *e->sorder);
    if (!e->sp || !e->sidx || !e->sorder)
        return RND_ENOMEM;
    for (size_t i = 0; i < e->nv; i++)
        memcpy(&e->sp[3 * i], e->v[i].p, sizeof e->v[i].p);
    memcpy(e->sidx, e->idx, e->ni * sizeof *e->idx);
    a->BindVertexArray(e->vao[0]);
    a->BindBuffer(GL_ARRAY_BUFFER, e->vbo[0]);
    a->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(e->nv * sizeof *e->v), e->v, GL_STATIC_DRAW);
    a->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, e->ibo[0]);
    a->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(e->ni * sizeof *e->idx), e->idx, GL_DYNAMIC_DRAW);
    e->nsphere = e->ni;
    e->nv = e->ni = 0;
    return RND_OK;
}

static void e3_attribs(const rnd_glapi *a)
{
    const GLsizei st = (GLsizei)sizeof(e3_vtx);
    a->VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, st, (void *)offsetof(e3_vtx, p));
    a->VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, st, (void *)offsetof(e3_vtx, n));
    a->VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, st, (void *)offsetof(e3_vtx, c));
    a->VertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, st, (void *)offsetof(e3_vtx, m));
    for (GLuint i = 0; i < 4; i++)
        a->EnableVertexAttribArray(i);
}

int rnd_eye3d_new(rnd_gl *gl, rnd_eye3d **out, char *errmsg, size_t errlen)
{
    if (errmsg && errlen)
        errmsg[0] = '\0';
    if (!gl || !out)
        return RND_EINVAL;
    *out = NULL;
    rnd_eye3d *e = calloc(1, sizeof *e);
    if (!e)
        return RND_ENOMEM;
    e->gl = gl;
    e->api = rnd_gl_api(gl);
    int rc = rnd_schem_pen_new(gl, &e->pen, e->errmsg, sizeof e->errmsg);
    if (rc)
        goto fail;
    if ((rc = rnd_gl_begin(gl, 1, 1)) != RND_OK) {
        e3_fail(e, "rnd_gl_begin: %s", rnd_gl_errmsg(gl));
        goto fail;
    }
    const rnd_glapi *a = e->api;
    static const char *const fs[3] = {e3_fs_globe, e3_fs_plain, e3_fs_sclera};
    for (int k = 0; k < 3; k++) {
        e3_prog *p = &e->prog[k];
        unsigned id = 0;
        if ((rc = rnd_schem_gl_program(a, e3_vs, fs[k], &id, e->errmsg, sizeof e->errmsg)) != RND_OK)
            goto fail;
        p->id = id;
#define E3_U(name) p->name = a->GetUniformLocation(p->id, #name)
        E3_U(u_mvp);
        E3_U(u_scale);
        E3_U(u_campos);
        E3_U(u_l1);
        E3_U(u_l2);
        E3_U(u_eye);
        E3_U(u_sclera);
        E3_U(u_iris);
        E3_U(u_pupil);
        E3_U(u_cos);
#undef E3_U
    }
    unsigned cp = 0;
    if ((rc = rnd_schem_gl_program(a, e3_clear_vs, e3_clear_fs, &cp, e->errmsg, sizeof e->errmsg)) != RND_OK)
        goto fail;
    e->clear_prog = cp;
    a->GenVertexArrays(1, &e->clear_vao);
    a->GenBuffers(1, &e->clear_vbo);
    a->BindVertexArray(e->clear_vao);
    a->BindBuffer(GL_ARRAY_BUFFER, e->clear_vbo);
    a->VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), NULL);
    a->EnableVertexAttribArray(0);
    a->GenVertexArrays(2, e->vao);
    a->GenBuffers(2, e->vbo);
    a->GenBuffers(2, e->ibo);
    for (int i = 0; i < 2; i++) {
        a->BindVertexArray(e->vao[i]);
        a->BindBuffer(GL_ARRAY_BUFFER, e->vbo[i]);
        a->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, e->ibo[i]);
        e3_attribs(a);
    }
    if ((rc = e3_sphere(e)) != RND_OK) {
        e3_fail(e, "sphere mesh: out of memory");
        goto fail;
    }
    a->BindVertexArray(0);
    if ((rc = rnd_schem_gl_check(a, "eye3d buffers", e->errmsg, sizeof e->errmsg)) != RND_OK)
        goto fail;
    *out = e;
    return RND_OK;
fail:
    if (errmsg && errlen)
        snprintf(errmsg, errlen, "%s", e->errmsg[0] ? e->errmsg : rnd_strerror(rc));
    rnd_eye3d_free(e);
    return rc;
}

void rnd_eye3d_free(rnd_eye3d *e)
{
    if (!e)
        return;
    if (rnd_gl_begin(e->gl, 1, 1) == RND_OK) {
        const rnd_glapi *a = e->api;
        for (int k = 0; k < 3; k++)
            if (e->prog[k].id)
                a->DeleteProgram(e->prog[k].id);
        a->DeleteBuffers(2, e->vbo);
        a->DeleteBuffers(2, e->ibo);
        a->DeleteVertexArrays(2, e->vao);
        if (e->clear_prog)
            a->DeleteProgram(e->clear_prog);
        a->DeleteBuffers(1, &e->clear_vbo);
        a->DeleteVertexArrays(1, &e->clear_vao);
    }
    rnd_schem_pen_free(e->pen);
    free(e->sp);
    free(e->cq);
    free(e->bx);
    free(e->pxy);
    free(e->rects);
    free(e->sidx);
    free(e->sorder);
    free(e->v);
    free(e->idx);
    free(e);
}

/* ---- a frame ------------------------------------------------------------------------------ */

/* The uniforms of one frame into program p (a uniform it lacks is -1,
 * which GL ignores). */
static void e3_uniforms(const rnd_glapi *a, const e3_prog *p, const float mvp[16], v3 campos, v3 l1, v3 l2,
                        const float eye[9])
{
    a->UseProgram(p->id);
    a->UniformMatrix4fv(p->u_mvp, 1, GL_FALSE, mvp);
    a->Uniform3f(p->u_campos, (float)campos.x, (float)campos.y, (float)campos.z);
    a->Uniform3f(p->u_l1, (float)l1.x, (float)l1.y, (float)l1.z);
    a->Uniform3f(p->u_l2, (float)l2.x, (float)l2.y, (float)l2.z);
    a->UniformMatrix3fv(p->u_eye, 1, GL_FALSE, eye);
    e3_uniform_col(a, p->u_sclera, E3_SCLERA);
    e3_uniform_col(a, p->u_iris, E3_IRIS_COL);
    e3_uniform_col(a, p->u_pupil, E3_PUPIL_COL);
    a->Uniform2f(p->u_cos, (float)cos(asin(E3_IRIS / E3_R0)), (float)cos(asin(E3_PUPIL / E3_R0)));
}

/* Is p behind the ball of radius R about the origin, seen from cam (or
 * inside it)?  The segment cam..p enters the ball before p. */
static int e3_behind_ball(v3 cam, v3 p, double R)
{
    v3 d = vsub(p, cam);
    double L = vlen(d);
    if (!(L > 0))
        return 0;
    v3 u = vmul(d, 1.0 / L);
    double b = vdot(u, cam), disc = b * b - (vdot(cam, cam) - R * R);
    if (disc <= 0)
        return 0;
    double t = -b - sqrt(disc); /* where the ray enters the ball */
    return t > 0 && t < L;
}

/* Drop the dynamic triangles the globe hides whole (depth test on).  With
 * multisampling llvmpipe shades every fragment a triangle covers, hidden
 * or not (see the shaders), and a third of the muscles' and axes' area
 * lies behind the globe or inside it.  The test is conservative: a ball
 * inside the globe's mesh (its inscribed radius less 1e-4 cm, far above
 * the depth buffer's resolution) hides a convex region (the ball and its
 * shadow cone away from the camera), so a triangle whose three corners lie
 * in it lies in it whole, behind the mesh's front faces at every sample;
 * the depth test would have rejected all of it.  The pixels do not
 * change, but for one case where drawing it was the fault: in 1 of 300
 * random views an axis rod's sliver of a triangle, seen end-on, leaked one
 * sample through the middle of the globe (llvmpipe's depth plane of a
 * near-degenerate triangle), a dark dot that leaving it out removes.
 * Returns the number of indices kept, compacted to the front. */
static size_t e3_cull_hidden(rnd_eye3d *e, v3 cam, double r)
{
    const double R = r * e->inscribed - 1e-4;
    size_t k = 0;
    if (!(R > 0))
        return e->ni;
    for (size_t i = 0; i + 2 < e->ni; i += 3) {
        int hidden = 1;
        for (int j = 0; j < 3 && hidden; j++) {
            const e3_vtx *q = &e->v[e->idx[i + (size_t)j]];
            hidden = e3_behind_ball(cam, V(q->p[0], q->p[1], q->p[2]), R);
        }
        if (!hidden) {
            e->idx[k] = e->idx[i];
            e->idx[k + 1] = e->idx[i + 1];
            e->idx[k + 2] = e->idx[i + 2];
            k += 3;
        }
    }
    return k;
}

/* Put this frame's globe triangles whose pixels may take the iris branch
 * of E3_FS_GLOBE first in e->sorder, the rest after; returns the number of
 * indices of the first part.  The shader takes the branch where
 * c > cos_iris - 4 fwidth(c), c the cosine of a point's angle from the
 * eye's front pole (r the globe's radius, psi the eye's rotation).  A
 * triangle goes last only when that cannot happen at any pixel it shades:
 * c, planar over the triangle on the screen to within 0.02 (5.3 deg
 * triangles; the normalisation and the perspective bend it far less), has
 * gradient gx, gy px^-1, so with G = |gx| + |gy| a shaded pixel (its
 * centre within 1.5 px of the triangle, counting llvmpipe's helper
 * pixels) has c below cmax + 1.5 G and fwidth(c) near G; the test allows
 * cmax + 10 G + 0.02.  That reasoning fails at the rim, where a face seen
 * nearly edge-on has helper pixels that extrapolate v_pos far off the
 * sphere (fwidth(c) then large enough to take the branch anywhere, and
 * smoothstep's width lets a trace of the iris colour in): faces seen at
 * more than acos 0.25 = 75.5 deg, edge-on in the picture (under half a
 * pixel) or behind the camera go first too.  The front faces do not
 * overlap, so their order changes no pixel.  Checked: the same bytes as
 * one program for every face in 1200 random views of every size, eye
 * position, camera and globe radius (without the rim rule 2 of 600 views
 * had a rim pixel off by 1 to 4 levels). */
static size_t e3_iris_first(rnd_eye3d *e, v3 cam, double r, double psi, double cos_iris)
{
    const double ex = cos(psi), ey = sin(psi);
    size_t head = 0, tail = e->nsphere;
    for (size_t i = 0; i + 2 < e->nsphere; i += 3) {
        double X[3], Y[3], C[3], cmax = -2.0;
        v3 P[3]; /* the corners on the unit sphere */
        int iris = 0;
        for (int k = 0; k < 3; k++) {
            const float *pf = &e->sp[3 * (size_t)e->sidx[i + (size_t)k]];
            P[k] = V(pf[0], pf[1], pf[2]);
            if (!e3_win(e, vmul(P[k], r), &X[k], &Y[k]))
                iris = 1;
            C[k] = ex * P[k].x + ey * P[k].y;
            cmax = fmax(cmax, C[k]);
        }
        const double x1 = X[1] - X[0], y1 = Y[1] - Y[0], x2 = X[2] - X[0], y2 = Y[2] - Y[0];
        const double c1 = C[1] - C[0], c2 = C[2] - C[0], det = x1 * y2 - x2 * y1;
        /* how squarely the camera sees the face: at the rim the helper
         * pixels extrapolate v_pos wildly, fwidth(c) with it */
        v3 nf = vnorm(vcross(vsub(P[1], P[0]), vsub(P[2], P[0])));
        double facing = fabs(vdot(nf, vnorm(vsub(cam, vmul(vadd(vadd(P[0], P[1]), P[2]), r / 3.0)))));
        if (!iris && fabs(det) >= 0.5 && facing >= 0.25) {
            const double gx = (c1 * y2 - c2 * y1) / det, gy = (x1 * c2 - x2 * c1) / det;
            iris = cmax + 10.0 * (fabs(gx) + fabs(gy)) + 0.02 > cos_iris;
        } else {
            iris = 1;
        }
        unsigned *dst = iris ? &e->sorder[head] : &e->sorder[tail - 3];
        memcpy(dst, &e->sidx[i], 3 * sizeof *dst);
        if (iris)
            head += 3;
        else
            tail -= 3;
    }
    return head;
}

int e3_gl_draw(rnd_eye3d *e, const rnd_eye3d_in *in, v3 campos, v3 f, v3 sx, v3 uy, double psi)
{
    const double r = in->r;
    int rc;
    const rnd_glapi *a = e->api;
    /* white, depth 1, only in the rectangles read back (e->rects: eye3d.c
     * fills the rest of the canvas with 255, and nothing is drawn outside
     * them): a quad each, whose edges on pixel boundaries cover exactly
     * their pixels' samples.  glClear clears the whole target, every
     * sample of it, and cost 10 % of a frame's CPU more (bench_eye3d:
     * the pixels are the same) */
    float *q = rnd_grow(e->cq, &e->cqcap, 12 * (size_t)e->nrects, sizeof *q, 12 * 16);
    if (!q) {
        e3_fail(e, "clear: out of memory");
        e->valid = 0;
        return RND_ENOMEM;
    }
    e->cq = q;
    for (int k = 0; k < e->nrects; k++) {
        const float x0 = (float)(2.0 * e->rects[k][0] / e->w - 1.0), x1 = (float)(2.0 * e->rects[k][2] / e->w - 1.0);
        const float y0 = (float)(2.0 * e->rects[k][1] / e->h - 1.0), y1 = (float)(2.0 * e->rects[k][3] / e->h - 1.0);
        const float v[12] = {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1};
        memcpy(&q[12 * k], v, sizeof v);
    }
    a->DepthMask(GL_TRUE);
    a->Enable(GL_DEPTH_TEST);
    a->DepthFunc(GL_ALWAYS);
    a->Disable(GL_CULL_FACE);
    a->Disable(GL_BLEND);
    a->UseProgram(e->clear_prog);
    a->BindVertexArray(e->clear_vao);
    a->BindBuffer(GL_ARRAY_BUFFER, e->clear_vbo);
    a->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(12 * (size_t)e->nrects * sizeof *q), q, GL_STREAM_DRAW);
    a->DrawArrays(GL_TRIANGLES, 0, 6 * e->nrects);
    if (in->depth_test) {
        a->Enable(GL_DEPTH_TEST);
        a->DepthFunc(GL_LESS);
    } else {
        a->Disable(GL_DEPTH_TEST);
    }
    a->Disable(GL_CULL_FACE);
    a->Disable(GL_BLEND);
    float mvp[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            mvp[j * 4 + i] = (float)e->vp.m[i][j];
    /* lights fixed to the camera: key from the upper left, fill from the right */
    v3 l1 = vnorm(vadd(vadd(vmul(sx, -0.45), vmul(uy, 0.65)), vmul(f, -0.65)));
    v3 l2 = vnorm(vadd(vadd(vmul(sx, 0.7), vmul(uy, -0.1)), vmul(f, -0.5)));
    /* head to eye: the inverse (transpose) of the rotation by psi about z */
    const float eye[9] = {(float)cos(psi), (float)-sin(psi), 0, (float)sin(psi), (float)cos(psi), 0, 0, 0, 1};

    /* the globe: with the shortcuts, the triangles near the iris with its
     * program, the rest with the sclera's */
    const int skip = in->depth_test && !in->draw_all;
    const double cos_iris = cos(asin(E3_IRIS / E3_R0));
    size_t ncap = e->nsphere;
    if (skip)
        ncap = e3_iris_first(e, campos, r, psi, cos_iris);
    e->info.tris_globe = (int)(e->nsphere / 3);
    e->info.tris_iris = (int)(ncap / 3);
    a->BindVertexArray(e->vao[0]);
    a->BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, (GLsizeiptr)(e->nsphere * sizeof *e->sorder),
                     skip ? e->sorder : e->sidx);
    /* the sphere's far half is never seen: cull it.  Its grid winds
     * clockwise seen from outside; the fit's y flip makes that
     * counter-clockwise on the canvas, GL's default front (checked by the
     * tests: a wrong face shows the pupil's back and the far muscle) */
    if (in->depth_test) {
        a->Enable(GL_CULL_FACE);
        a->CullFace(GL_BACK);
        a->FrontFace(GL_CCW);
    }
    for (int k = 0; k < 2; k++) {
        size_t first = k ? ncap : 0, count = k ? e->nsphere - ncap : ncap;
        if (!count)
            continue;
        const e3_prog *p = &e->prog[k ? 2 : 0];
        e3_uniforms(a, p, mvp, campos, l1, l2, eye);
        a->Uniform1f(p->u_scale, (float)r);
        a->DrawElements(GL_TRIANGLES, (GLsizei)count, GL_UNSIGNED_INT, (void *)(first * sizeof(unsigned)));
    }
    a->Disable(GL_CULL_FACE);
    a->FrontFace(GL_CCW);

    e3_uniforms(a, &e->prog[1], mvp, campos, l1, l2, eye);
    a->Uniform1f(e->prog[1].u_scale, 1.0f);
    size_t ni = skip ? e3_cull_hidden(e, campos, r) : e->ni;
    e->info.tris_hidden = (int)((e->ni - ni) / 3);
    e->ni = ni; /* e->idx now lists what is drawn */
    a->BindVertexArray(e->vao[1]);
    a->BindBuffer(GL_ARRAY_BUFFER, e->vbo[1]);
    size_t vb = e->nv * sizeof *e->v, ib = ni * sizeof *e->idx;
    if (vb > e->vcap) {
        e->vcap = vb + vb / 2;
        a->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)e->vcap, NULL, GL_DYNAMIC_DRAW);
    }
    if (ib > e->icap) {
        e->icap = ib + ib / 2;
        a->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)e->icap, NULL, GL_DYNAMIC_DRAW);
    }
    a->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)vb, e->v);
    a->BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, (GLsizeiptr)ib, e->idx);
    a->DrawElements(GL_TRIANGLES, (GLsizei)ni, GL_UNSIGNED_INT, NULL);
    a->BindVertexArray(0);
    a->Disable(GL_DEPTH_TEST);
    if ((rc = rnd_schem_gl_check(a, "eye3d draw", e->errmsg, sizeof e->errmsg)) != RND_OK) {
        e->vcap = e->icap = 0;
        e->valid = 0;
        return rc;
    }
    return RND_OK;
}
