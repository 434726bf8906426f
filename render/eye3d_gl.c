/* eye3d_gl.c - figure 2.1's GL side: shaders, buffers, the sphere's
 * upload, a frame's uniforms and draw calls (eye3d_impl.h). */
#include "eye3d_impl.h"

#include <stdio.h>
#include <stdlib.h>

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
 * 0.3.  Kind 1 is the globe: its colour comes from the normal in the eye's
 * own frame (u_eye: head to eye), the front pole +x; the iris and pupil
 * edges are smoothed over a pixel (fwidth), since multisampling smooths
 * only the edges of triangles. */
static const char e3_fs[] =
    "#version 330 core\n"
    "in vec3 v_pos;\n"
    "in vec3 v_nrm;\n"
    "in vec4 v_color;\n"
    "flat in vec2 v_mat;\n"
    "uniform vec3 u_campos;\n"
    "uniform vec3 u_l1;\n"
    "uniform vec3 u_l2;\n"
    "uniform mat3 u_eye;\n"
    "uniform vec3 u_sclera, u_iris, u_pupil;\n"
    "uniform vec2 u_cos;\n" /* cosines of the iris and pupil angular radii */
    "out vec4 o_color;\n"
    "void main() {\n"
    "    vec3 n = normalize(v_nrm);\n"
    "    vec3 base = v_color.rgb;\n"
    "    float spec = v_mat.y;\n"
    "    if (v_mat.x > 0.5) {\n"
    "        n = normalize(v_pos);\n"
    "        vec3 e = u_eye * n;\n"
    "        float c = e.x, w = max(fwidth(c), 1e-5);\n"
    "        base = u_sclera;\n"
    /* the iris's pattern only where it shows: most of the globe is sclera,
     * and llvmpipe skips a branch no pixel of a block takes */
    "        if (c > u_cos.x - 4.0 * w) {\n"
    "            float az = atan(e.z, e.y);\n"
    "            float rr = clamp((1.0 - c) / (1.0 - u_cos.x), 0.0, 1.0);\n"
    "            vec3 iris = u_iris * (0.82 + 0.12 * sin(37.0 * az) * sin(11.0 * az + 3.0 * rr)\n"
    "                                 + 0.22 * (1.0 - rr)) * mix(1.0, 0.55, smoothstep(0.8, 1.0, rr));\n"
    "            float in_iris = smoothstep(u_cos.x - w, u_cos.x + w, c);\n"
    "            float in_pupil = smoothstep(u_cos.y - w, u_cos.y + w, c);\n"
    "            base = mix(mix(u_sclera, iris, in_iris), u_pupil, in_pupil);\n"
    "            spec = mix(spec, 0.0, in_pupil);\n"
    "        }\n"
    "    }\n"
    "    vec3 v = normalize(u_campos - v_pos);\n"
    "    if (dot(n, v) < 0.0) n = -n;\n" /* the inside of an open band seen from behind */
    "    float d1 = max(dot(n, u_l1), 0.0), d2 = max(dot(n, u_l2), 0.0);\n"
    /* x^64 by six squarings: cheaper than pow's exp2(log2) */
    "    float s1 = max(dot(n, normalize(u_l1 + v)), 0.0);\n"
    "    s1 *= s1; s1 *= s1; s1 *= s1; s1 *= s1; s1 *= s1; s1 *= s1;\n"
    "    vec3 col = base * (0.30 + 0.62 * d1 + 0.22 * d2) + vec3(spec * s1);\n"
    "    o_color = vec4(min(col, vec3(1.0)), 1.0);\n"
    "}\n";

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
    a->BindVertexArray(e->vao[0]);
    a->BindBuffer(GL_ARRAY_BUFFER, e->vbo[0]);
    a->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(e->nv * sizeof *e->v), e->v, GL_STATIC_DRAW);
    a->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, e->ibo[0]);
    a->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(e->ni * sizeof *e->idx), e->idx, GL_STATIC_DRAW);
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
    unsigned prog = 0;
    if ((rc = rnd_schem_gl_program(a, e3_vs, e3_fs, &prog, e->errmsg, sizeof e->errmsg)) != RND_OK)
        goto fail;
    e->prog = prog;
#define E3_U(name) e->name = a->GetUniformLocation(e->prog, #name)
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
        if (e->prog)
            a->DeleteProgram(e->prog);
        a->DeleteBuffers(2, e->vbo);
        a->DeleteBuffers(2, e->ibo);
        a->DeleteVertexArrays(2, e->vao);
    }
    rnd_schem_pen_free(e->pen);
    free(e->v);
    free(e->idx);
    free(e);
}

/* ---- a frame ------------------------------------------------------------------------------ */

int e3_gl_draw(rnd_eye3d *e, const rnd_eye3d_in *in, v3 campos, v3 f, v3 sx, v3 uy, double psi)
{
    const double r = in->r;
    int rc;
    const rnd_glapi *a = e->api;
    /* white: eye3d.c fills what it does not read back with 255 */
    a->ClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    a->ClearDepth(1.0);
    a->DepthMask(GL_TRUE);
    a->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (in->depth_test) {
        a->Enable(GL_DEPTH_TEST);
        a->DepthFunc(GL_LESS);
    } else {
        a->Disable(GL_DEPTH_TEST);
    }
    a->Disable(GL_CULL_FACE);
    a->Disable(GL_BLEND);
    a->UseProgram(e->prog);
    float mvp[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            mvp[j * 4 + i] = (float)e->vp.m[i][j];
    a->UniformMatrix4fv(e->u_mvp, 1, GL_FALSE, mvp);
    a->Uniform3f(e->u_campos, (float)campos.x, (float)campos.y, (float)campos.z);
    /* lights fixed to the camera: key from the upper left, fill from the right */
    v3 l1 = vnorm(vadd(vadd(vmul(sx, -0.45), vmul(uy, 0.65)), vmul(f, -0.65)));
    v3 l2 = vnorm(vadd(vadd(vmul(sx, 0.7), vmul(uy, -0.1)), vmul(f, -0.5)));
    a->Uniform3f(e->u_l1, (float)l1.x, (float)l1.y, (float)l1.z);
    a->Uniform3f(e->u_l2, (float)l2.x, (float)l2.y, (float)l2.z);
    /* head to eye: the inverse (transpose) of the rotation by psi about z */
    const float eye[9] = {(float)cos(psi), (float)-sin(psi), 0, (float)sin(psi), (float)cos(psi), 0, 0, 0, 1};
    a->UniformMatrix3fv(e->u_eye, 1, GL_FALSE, eye);
    e3_uniform_col(a, e->u_sclera, E3_SCLERA);
    e3_uniform_col(a, e->u_iris, E3_IRIS_COL);
    e3_uniform_col(a, e->u_pupil, E3_PUPIL_COL);
    a->Uniform2f(e->u_cos, (float)cos(asin(E3_IRIS / r)), (float)cos(asin(E3_PUPIL / r)));

    a->Uniform1f(e->u_scale, (float)r);
    a->BindVertexArray(e->vao[0]);
    /* the sphere's far half is never seen: cull it.  Its grid winds
     * clockwise seen from outside; the fit's y flip makes that
     * counter-clockwise on the canvas, GL's default front (checked by the
     * tests: a wrong face shows the pupil's back and the far muscle) */
    if (in->depth_test) {
        a->Enable(GL_CULL_FACE);
        a->CullFace(GL_BACK);
        a->FrontFace(GL_CCW);
    }
    a->DrawElements(GL_TRIANGLES, (GLsizei)e->nsphere, GL_UNSIGNED_INT, NULL);
    a->Disable(GL_CULL_FACE);
    a->FrontFace(GL_CCW);

    a->Uniform1f(e->u_scale, 1.0f);
    a->BindVertexArray(e->vao[1]);
    a->BindBuffer(GL_ARRAY_BUFFER, e->vbo[1]);
    size_t vb = e->nv * sizeof *e->v, ib = e->ni * sizeof *e->idx;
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
    a->DrawElements(GL_TRIANGLES, (GLsizei)e->ni, GL_UNSIGNED_INT, NULL);
    a->BindVertexArray(0);
    a->Disable(GL_DEPTH_TEST);
    if ((rc = rnd_schem_gl_check(a, "eye3d draw", e->errmsg, sizeof e->errmsg)) != RND_OK) {
        e->vcap = e->icap = 0;
        e->valid = 0;
        return rc;
    }
    return RND_OK;
}
