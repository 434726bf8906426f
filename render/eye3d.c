/* eye3d.c - figure 2.1: the globe and the horizontal recti in 3-D. */
#include "eye3d.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "schematic.h"

#define E3_DEG (M_PI / 180.0)
#define E3_INSERT_DEG 55.0 /* insertion, from the front pole */
#define E3_RING 0.35       /* annulus radius, cm */
#define E3_W_GLOBE 0.9     /* band width at the globe, cm */
#define E3_W_ORIGIN 0.3
#define E3_T_BELLY 0.3 /* thickness */
#define E3_T_ORIGIN 0.12
#define E3_T_TENDON 0.07
#define E3_IRIS 0.6 /* cm, radii on the sphere */
#define E3_PUPIL 0.2
#define E3_CAM_DIST 30.0 /* cm: a mild perspective */
#define E3_FOV_DEG 14.0

#define E3_SCLERA 0xF3EFE7u
#define E3_IRIS_COL 0x4F7DA6u
#define E3_PUPIL_COL 0x0A0A0Au
#define E3_TENDON 0xDDD3BCu
#define E3_AXIS 0x3A3F45u
#define E3_RING_COL 0xB9A27Eu
#define E3_MUSCLE 0xB5413Bu
#define E3_INK 0x1E2328u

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

/* ---- small linear algebra ------------------------------------------------------------- */

typedef struct v3 {
    double x, y, z;
} v3;

static v3 V(double x, double y, double z) { return (v3){x, y, z}; }
static v3 vadd(v3 a, v3 b) { return V(a.x + b.x, a.y + b.y, a.z + b.z); }
static v3 vsub(v3 a, v3 b) { return V(a.x - b.x, a.y - b.y, a.z - b.z); }
static v3 vmul(v3 a, double s) { return V(a.x * s, a.y * s, a.z * s); }
static double vdot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static v3 vcross(v3 a, v3 b) { return V(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
static double vlen(v3 a) { return sqrt(vdot(a, a)); }
static v3 vnorm(v3 a)
{
    double l = vlen(a);
    return l > 1e-12 ? vmul(a, 1.0 / l) : V(0, 0, 1);
}

/* 4x4 row-major m[r][c]; uploaded transposed (GL takes columns) */
typedef struct m4 {
    double m[4][4];
} m4;

static m4 mmul(const m4 *a, const m4 *b)
{
    m4 r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a->m[i][k] * b->m[k][j];
            r.m[i][j] = s;
        }
    return r;
}

static double smooth01(double a, double b, double x)
{
    double t = (x - a) / (b - a);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3 - 2 * t);
}

/* ---- the renderer ----------------------------------------------------------------------- */

typedef struct e3_vtx {
    float p[3], n[3];
    unsigned char c[4];
    float m[2]; /* kind (1: globe), specular strength */
} e3_vtx;

struct rnd_eye3d {
    rnd_gl *gl;
    const rnd_glapi *api;
    rnd_schem_pen *pen;
    GLuint prog, vao[2], vbo[2], ibo[2];
    GLint u_mvp, u_scale, u_campos, u_l1, u_l2, u_eye, u_sclera, u_iris, u_pupil, u_cos;
    size_t nsphere;       /* indices of the sphere mesh */
    size_t vcap, icap;    /* bytes of the dynamic buffers */
    e3_vtx *v;
    size_t nv, capv;
    unsigned *idx;
    size_t ni, capi;
    int oom;
    m4 vp;        /* head frame to clip (with the pixel fit) */
    int w, h, valid;
    rnd_eye3d_info info;
    char errmsg[320];
};

static void e3_fail(rnd_eye3d *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void e3_fail(rnd_eye3d *e, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->errmsg, sizeof e->errmsg, fmt, ap);
    va_end(ap);
}

const char *rnd_eye3d_errmsg(const rnd_eye3d *e) { return e ? e->errmsg : ""; }

void rnd_eye3d_defaults(rnd_eye3d_in *in)
{
    if (!in)
        return;
    memset(in, 0, sizeof *in);
    in->w = 1280;
    in->h = 960;
    in->cam_az = -50.0;
    in->cam_el = 28.0;
    in->agonist = RND_EYE3D_LATERAL;
    in->r = 1.24;
    in->ltmp = 4.4387;
    in->lm1 = in->lm2 = NAN;
    in->lmp = 4.0;
    in->coloring = RND_EYE3D_COLOR_FIXED;
    in->color1 = in->color2 = E3_MUSCLE;
    in->vmin = 0.0;
    in->vmax = 1.0;
    in->labels = 1;
    in->samples = 4;
    in->depth_test = 1;
}

static int e3_reserve(rnd_eye3d *e, size_t nv, size_t ni)
{
    if (e->oom)
        return RND_ENOMEM;
    if (e->nv + nv > e->capv) {
        size_t cap = e->capv ? e->capv : 16384;
        while (cap < e->nv + nv)
            cap *= 2;
        e3_vtx *p = realloc(e->v, cap * sizeof *p);
        if (!p)
            return e->oom = RND_ENOMEM;
        e->v = p;
        e->capv = cap;
    }
    if (e->ni + ni > e->capi) {
        size_t cap = e->capi ? e->capi : 65536;
        while (cap < e->ni + ni)
            cap *= 2;
        unsigned *p = realloc(e->idx, cap * sizeof *p);
        if (!p)
            return e->oom = RND_ENOMEM;
        e->idx = p;
        e->capi = cap;
    }
    return RND_OK;
}

static void e3_vert(rnd_eye3d *e, v3 p, v3 n, rnd_color c, double kind, double spec)
{
    e3_vtx *t = &e->v[e->nv++];
    t->p[0] = (float)p.x;
    t->p[1] = (float)p.y;
    t->p[2] = (float)p.z;
    t->n[0] = (float)n.x;
    t->n[1] = (float)n.y;
    t->n[2] = (float)n.z;
    t->c[0] = (unsigned char)(c >> 16 & 0xff);
    t->c[1] = (unsigned char)(c >> 8 & 0xff);
    t->c[2] = (unsigned char)(c & 0xff);
    t->c[3] = 255;
    t->m[0] = (float)kind;
    t->m[1] = (float)spec;
}

/* Index a grid of rows x cols vertices starting at base as quads. */
static void e3_grid(rnd_eye3d *e, size_t base, int rows, int cols)
{
    for (int i = 0; i + 1 < rows; i++)
        for (int j = 0; j + 1 < cols; j++) {
            unsigned a = (unsigned)(base + (size_t)i * cols + j), b = a + 1, c = a + (unsigned)cols, d = c + 1;
            unsigned *q = &e->idx[e->ni];
            q[0] = a;
            q[1] = b;
            q[2] = d;
            q[3] = a;
            q[4] = d;
            q[5] = c;
            e->ni += 6;
        }
}

/* A tube of radius rad around the segment a..b (a cone when rad_b differs). */
static void e3_tube(rnd_eye3d *e, v3 a, v3 b, double rad_a, double rad_b, rnd_color col, int nseg)
{
    if (e3_reserve(e, 2 * (size_t)(nseg + 1), 6 * (size_t)nseg))
        return;
    v3 ax = vnorm(vsub(b, a));
    v3 u = vnorm(vcross(ax, fabs(ax.z) < 0.9 ? V(0, 0, 1) : V(1, 0, 0))), w = vcross(ax, u);
    double slope = (rad_a - rad_b) / vlen(vsub(b, a));
    size_t base = e->nv;
    for (int k = 0; k < 2; k++)
        for (int j = 0; j <= nseg; j++) {
            double t = 2 * M_PI * j / nseg;
            v3 rd = vadd(vmul(u, cos(t)), vmul(w, sin(t)));
            v3 p = vadd(k ? b : a, vmul(rd, k ? rad_b : rad_a));
            e3_vert(e, p, vnorm(vadd(rd, vmul(ax, slope))), col, 0, 0.15);
        }
    e3_grid(e, base, 2, nseg + 1);
}

/* ---- geometry of the muscles ---------------------------------------------------------------
 *
 * Worked in the plane z = 0 of a "canonical" side, the medial one (y > 0):
 * the lateral muscle is its mirror image (y -> -y, and the eye's rotation
 * mirrored with it).  The origin O = (-d, ring); the straight part leaves
 * the globe at the tangent point T at angle phiT (from +x); the insertion
 * at phiI = insertion angle + the eye's rotation toward the back of this
 * side; wrapped arc = r (phiT - phiI) while positive. */

typedef struct e3_path {
    double ox, oy;     /* origin */
    double phiT, phiI; /* tangent point and insertion angles */
    double ls, la;     /* straight and arc lengths (la 0: unwrapped) */
    double ux, uy;     /* direction of the straight part */
    double nx, ny;     /* its outward normal (away from the centre) */
    double len;
} e3_path;

static void e3_path_make(double r, double d, double rot, e3_path *p)
{
    p->ox = -d;
    p->oy = E3_RING;
    double D = hypot(p->ox, p->oy), phiO = atan2(p->oy, p->ox);
    p->phiT = phiO - acos(r / D);
    p->phiI = E3_INSERT_DEG * E3_DEG + rot;
    double arc = p->phiT - p->phiI;
    if (arc >= 0) {
        double tx = r * cos(p->phiT), ty = r * sin(p->phiT);
        p->ls = sqrt(D * D - r * r);
        p->la = r * arc;
        p->ux = (tx - p->ox) / p->ls;
        p->uy = (ty - p->oy) / p->ls;
        p->nx = cos(p->phiT);
        p->ny = sin(p->phiT);
    } else {
        /* insertion in sight of the origin: a straight line to it */
        double ix = r * cos(p->phiI), iy = r * sin(p->phiI);
        p->ls = hypot(ix - p->ox, iy - p->oy);
        p->la = 0;
        p->ux = (ix - p->ox) / p->ls;
        p->uy = (iy - p->oy) / p->ls;
        p->nx = p->uy; /* perpendicular, turned away from the centre */
        p->ny = -p->ux;
        if (p->nx * ix + p->ny * iy < 0) {
            p->nx = -p->nx;
            p->ny = -p->ny;
        }
    }
    p->len = p->ls + p->la;
}

/* The path length at primary position for an origin d behind the centre. */
static double e3_len0(double r, double d)
{
    e3_path p;
    e3_path_make(r, d, 0.0, &p);
    return p.len;
}

/* d with e3_len0(r, d) = ltmp (increasing in d), or -1 outside the range
 * [lo, hi] it can give (returned in *lo, *hi). */
static double e3_solve_origin(double r, double ltmp, double *lo, double *hi)
{
    double a = 1.05 * r, b = 20.0 * r;
    *lo = e3_len0(r, a);
    *hi = e3_len0(r, b);
    if (!(ltmp >= *lo && ltmp <= *hi))
        return -1;
    for (int i = 0; i < 200 && b - a > 1e-12; i++) {
        double m = 0.5 * (a + b);
        if (e3_len0(r, m) < ltmp)
            a = m;
        else
            b = m;
    }
    return 0.5 * (a + b);
}

/* Point, outward normal and curvature weight at arc length s of the path
 * (canonical side, z = 0). */
static void e3_path_at(const e3_path *p, double r, double s, double *x, double *y, double *nx, double *ny,
                       double *k)
{
    if (s <= p->ls) {
        *x = p->ox + p->ux * s;
        *y = p->oy + p->uy * s;
        *nx = p->nx;
        *ny = p->ny;
        /* the band's cross-section bends to the sphere's over the last
         * 0.8 cm before it touches (no kink where the arc begins) */
        *k = smooth01(p->ls - 0.8, p->ls, s);
        return;
    }
    double phi = p->phiT - (s - p->ls) / r;
    *nx = cos(phi);
    *ny = sin(phi);
    *x = r * *nx;
    *y = r * *ny;
    *k = 1.0;
}

/* One muscle band: canonical side mirrored by sigma (+1 medial, -1
 * lateral), belly of length lm from the origin in colour belly. */
static void e3_muscle(rnd_eye3d *e, double r, const e3_path *p, double sigma, double lm, rnd_color belly)
{
    enum { NT = 11 }; /* points across the top surface */
    double ss[160];
    int ns = 0;
    /* samples along: dense enough for the arc (2 deg) and the taper, and
     * a pair around the belly-tendon junction to keep it sharp */
    int nstr = 36, narc = p->la > 0 ? (int)ceil(p->la / r / (2.0 * E3_DEG)) + 1 : 0;
    if (narc > 60)
        narc = 60;
    for (int i = 0; i <= nstr; i++)
        ss[ns++] = p->ls * i / nstr;
    for (int i = 1; i <= narc; i++)
        ss[ns++] = p->ls + p->la * i / narc;
    double j0 = lm - 0.012, j1 = lm + 0.012;
    if (j0 > 0 && j1 < p->len) {
        ss[ns++] = j0;
        ss[ns++] = j1;
    }
    /* insertion sort: a few dozen values */
    for (int i = 1; i < ns; i++)
        for (int j = i; j > 0 && ss[j] < ss[j - 1]; j--) {
            double t = ss[j];
            ss[j] = ss[j - 1];
            ss[j - 1] = t;
        }
    if (e3_reserve(e, (size_t)ns * (NT + 2) * 2, (size_t)ns * (NT + 2) * 6 * 2))
        return;
    v3 grid[160][NT];
    rnd_color cols[160];
    const v3 Z = V(0, 0, 1);
    for (int i = 0; i < ns; i++) {
        double s = ss[i], x, y, nx, ny, k;
        e3_path_at(p, r, s, &x, &y, &nx, &ny, &k);
        double wdt = E3_W_ORIGIN + (E3_W_GLOBE - E3_W_ORIGIN) * smooth01(0.0, 0.45 * lm, s);
        double tb = E3_T_ORIGIN + (E3_T_BELLY - E3_T_ORIGIN) * smooth01(0.0, 0.35 * lm, s);
        /* the belly narrows into its tendon over its last 0.6 cm */
        double th = tb + (E3_T_TENDON - tb) * smooth01(lm - 0.6, lm, s);
        if (s > lm)
            th = E3_T_TENDON;
        cols[i] = s <= lm ? belly : E3_TENDON;
        v3 P = V(x, y, 0), N = V(nx, ny, 0);
        for (int j = 0; j < NT; j++) {
            double u = -1.0 + 2.0 * j / (NT - 1), a = 0.5 * wdt * u;
            double b = th * pow(fmax(0.0, 1.0 - u * u), 0.6) + 0.004;
            v3 q;
            if (k > 1e-3) {
                double Rc = r / k; /* the cross-section on a cylinder of radius r/k */
                q = vadd(vsub(P, vmul(N, Rc)), vmul(vadd(vmul(N, cos(a / Rc)), vmul(Z, sin(a / Rc))), Rc + b));
            } else {
                q = vadd(P, vadd(vmul(N, b), vmul(Z, a)));
            }
            grid[i][j] = q;
        }
    }
    /* top surface with normals from the grid's differences, then a flat
     * bottom between the two edges; both mirrored to their side */
    size_t base = e->nv;
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < NT; j++) {
            v3 ds = vsub(grid[i < ns - 1 ? i + 1 : i][j], grid[i > 0 ? i - 1 : i][j]);
            v3 du = vsub(grid[i][j < NT - 1 ? j + 1 : j], grid[i][j > 0 ? j - 1 : j]);
            v3 n = vnorm(vcross(ds, du));
            /* outward: away from the path line below the band */
            double sx, sy, snx, sny, sk;
            e3_path_at(p, r, ss[i], &sx, &sy, &snx, &sny, &sk);
            if (vdot(n, vsub(grid[i][j], V(sx - snx * 0.5, sy - sny * 0.5, 0))) < 0)
                n = vmul(n, -1);
            v3 q = grid[i][j];
            e3_vert(e, V(q.x, sigma * q.y, q.z), V(n.x, sigma * n.y, n.z), cols[i], 0, 0.18);
        }
    e3_grid(e, base, ns, NT);
    base = e->nv;
    for (int i = 0; i < ns; i++) {
        double sx, sy, snx, sny, sk;
        e3_path_at(p, r, ss[i], &sx, &sy, &snx, &sny, &sk);
        for (int j = 0; j < 2; j++) {
            v3 q = grid[i][j ? NT - 1 : 0];
            e3_vert(e, V(q.x, sigma * q.y, q.z), V(-snx, -sigma * sny, 0), cols[i], 0, 0.1);
        }
    }
    e3_grid(e, base, ns, 2);
}

/* The annulus of Zinn: a ring of radius E3_RING in the plane x = -d. */
static void e3_annulus(rnd_eye3d *e, double d)
{
    enum { NA = 40, NB = 10 };
    if (e3_reserve(e, (NA + 1) * (NB + 1), NA * NB * 6))
        return;
    size_t base = e->nv;
    const double tube = 0.06;
    for (int i = 0; i <= NA; i++) {
        double a = 2 * M_PI * i / NA;
        v3 c = V(-d, E3_RING * cos(a), E3_RING * sin(a)), rd = V(0, cos(a), sin(a));
        for (int j = 0; j <= NB; j++) {
            double b = 2 * M_PI * j / NB;
            v3 n = vadd(vmul(rd, cos(b)), V(sin(b), 0, 0));
            e3_vert(e, vadd(c, vmul(n, tube)), n, E3_RING_COL, 0, 0.1);
        }
    }
    e3_grid(e, base, NA + 1, NB + 1);
}

/* ---- life -------------------------------------------------------------------------------- */

#define E3_STACKS 48
#define E3_SLICES 96

static int e3_sphere(rnd_eye3d *e)
{
    const rnd_glapi *a = e->api;
    size_t nv = (size_t)(E3_STACKS + 1) * (E3_SLICES + 1), ni = (size_t)E3_STACKS * E3_SLICES * 6;
    e->nv = e->ni = 0;
    if (e3_reserve(e, nv, ni))
        return RND_ENOMEM;
    for (int i = 0; i <= E3_STACKS; i++) {
        double th = M_PI * i / E3_STACKS;
        for (int j = 0; j <= E3_SLICES; j++) {
            double ph = 2 * M_PI * j / E3_SLICES;
            /* poles on the x axis: the front pole, where the iris is, gets
             * the rings of the mesh */
            v3 n = V(cos(th), sin(th) * cos(ph), sin(th) * sin(ph));
            e3_vert(e, n, n, E3_SCLERA, 1, 0.16);
        }
    }
    e3_grid(e, 0, E3_STACKS + 1, E3_SLICES + 1);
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

/* ---- the camera ---------------------------------------------------------------------------- */

/* View and perspective (aspect 1), y up: clip coordinates before the fit. */
static m4 e3_camera(double az, double el, v3 target, v3 *campos)
{
    v3 dir = V(cos(el) * cos(az), cos(el) * sin(az), sin(el));
    v3 eye = vadd(target, vmul(dir, E3_CAM_DIST));
    v3 f = vmul(dir, -1), up = fabs(dir.z) > 0.999 ? V(1, 0, 0) : V(0, 0, 1);
    v3 s = vnorm(vcross(f, up)), u = vcross(s, f);
    m4 view = {{{s.x, s.y, s.z, -vdot(s, eye)},
                {u.x, u.y, u.z, -vdot(u, eye)},
                {-f.x, -f.y, -f.z, vdot(f, eye)},
                {0, 0, 0, 1}}};
    double n = E3_CAM_DIST - 12.0, fa = E3_CAM_DIST + 12.0, t = 1.0 / tan(0.5 * E3_FOV_DEG * E3_DEG);
    m4 proj = {{{t, 0, 0, 0}, {0, t, 0, 0}, {0, 0, -(fa + n) / (fa - n), -2 * fa * n / (fa - n)}, {0, 0, -1, 0}}};
    *campos = eye;
    return mmul(&proj, &view);
}

static int e3_clip(const m4 *m, v3 p, double c[4])
{
    for (int i = 0; i < 4; i++)
        c[i] = m->m[i][0] * p.x + m->m[i][1] * p.y + m->m[i][2] * p.z + m->m[i][3];
    return c[3] > 1e-9;
}

int rnd_eye3d_project(const rnd_eye3d *e, const double xyz[3], double *px, double *py)
{
    double c[4];
    if (!e || !e->valid || !xyz || !e3_clip(&e->vp, V(xyz[0], xyz[1], xyz[2]), c))
        return RND_EINVAL;
    /* clip -> NDC -> canvas pixels (NDC y -1 is canvas row 0: gl.h) */
    if (px)
        *px = (c[0] / c[3] + 1.0) * 0.5 * e->w;
    if (py)
        *py = (c[1] / c[3] + 1.0) * 0.5 * e->h;
    return RND_OK;
}

int rnd_eye3d_info_get(const rnd_eye3d *e, rnd_eye3d_info *out)
{
    if (!e || !e->valid || !out)
        return RND_EINVAL;
    *out = e->info;
    return RND_OK;
}

/* ---- rendering ------------------------------------------------------------------------------- */

static int e3_check(rnd_eye3d *e, const rnd_eye3d_in *in)
{
    const double num[] = {in->theta, in->cam_az, in->cam_el, in->r, in->ltmp, in->lmp, in->vmin, in->vmax};
    static const char *const name[] = {"theta", "cam_az", "cam_el", "r", "ltmp", "lmp", "vmin", "vmax"};
    for (size_t i = 0; i < sizeof num / sizeof num[0]; i++)
        if (!isfinite(num[i])) {
            e3_fail(e, "%s: not a finite number", name[i]);
            return RND_EINVAL;
        }
    if (fabs(in->theta) > RND_EYE3D_THETA_MAX) {
        e3_fail(e, "theta %g deg: outside -%g..%g deg (the recti's moment arm is the globe radius only up to "
                   "about 40 deg, thesis 2.3)",
                in->theta, RND_EYE3D_THETA_MAX, RND_EYE3D_THETA_MAX);
        return RND_EINVAL;
    }
    if (in->w < 64 || in->h < 64) {
        e3_fail(e, "size %dx%d: w and h must be at least 64", in->w, in->h);
        return RND_EINVAL;
    }
    if (fabs(in->cam_el) > 90.0) {
        e3_fail(e, "cam_el %g deg: outside -90..90", in->cam_el);
        return RND_EINVAL;
    }
    if (!(in->r >= 0.5 && in->r <= 3.0)) {
        e3_fail(e, "r %g cm: outside 0.5..3 cm", in->r);
        return RND_EINVAL;
    }
    if (in->agonist != RND_EYE3D_LATERAL && in->agonist != RND_EYE3D_MEDIAL) {
        e3_fail(e, "agonist %d: RND_EYE3D_LATERAL (0) or RND_EYE3D_MEDIAL (1)", in->agonist);
        return RND_EINVAL;
    }
    if (in->samples != 0 && in->samples != 2 && in->samples != 4 && in->samples != 8) {
        e3_fail(e, "samples %d: accepted 0, 2, 4, 8", in->samples);
        return RND_EINVAL;
    }
    if (in->coloring != RND_EYE3D_COLOR_FIXED && in->coloring != RND_EYE3D_COLOR_SCALAR) {
        e3_fail(e, "coloring %d: FIXED or SCALAR", (int)in->coloring);
        return RND_EINVAL;
    }
    if (in->coloring == RND_EYE3D_COLOR_SCALAR &&
        (!(in->vmax > in->vmin) || !isfinite(in->value1) || !isfinite(in->value2))) {
        e3_fail(e, "colour bar: vmin %g, vmax %g, value1 %g, value2 %g: finite, vmax > vmin", in->vmin, in->vmax,
                in->value1, in->value2);
        return RND_EINVAL;
    }
    return RND_OK;
}

static rnd_color e3_mapped(const rnd_eye3d_in *in, double v)
{
    double t = (v - in->vmin) / (in->vmax - in->vmin);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return in->cmap ? in->cmap(t) : rnd_colormap(t);
}

static void e3_uniform_col(const rnd_glapi *a, GLint loc, rnd_color c)
{
    a->Uniform3f(loc, (float)(c >> 16 & 0xff) / 255.0f, (float)(c >> 8 & 0xff) / 255.0f, (float)(c & 0xff) / 255.0f);
}

/* Project with e->vp (set), into pixels. */
static void e3_px(const rnd_eye3d *e, v3 p, double *x, double *y)
{
    const double q[3] = {p.x, p.y, p.z};
    if (rnd_eye3d_project(e, q, x, y) != RND_OK) {
        *x = *y = -1e4;
    }
}

/* The colour bar at the right: gradient, range ticks, the label above, a
 * marker for each muscle's value. */
static void e3_colorbar(rnd_eye3d *e, const rnd_eye3d_in *in, double fs, double x0, double y0, double y1,
                        const char *mk1, const char *mk2)
{
    rnd_schem_pen *p = e->pen;
    const double bw = 0.9 * fs;
    const int n = 96;
    for (int i = 0; i < n; i++) {
        double ya = y1 - (y1 - y0) * i / n, yb = y1 - (y1 - y0) * (i + 1) / n;
        const double q[8] = {x0, ya + 0.5, x0 + bw, ya + 0.5, x0 + bw, yb - 0.5, x0, yb - 0.5};
        rnd_schem_pen_fill(p, q, 4, in->cmap ? in->cmap((i + 0.5) / n) : rnd_colormap((i + 0.5) / n));
    }
    const double fr[8] = {x0, y0, x0 + bw, y0, x0 + bw, y1, x0, y1};
    rnd_schem_pen_polyline(p, fr, 4, 1, fmax(1.0, fs / 18.0), E3_INK);
    for (int k = 0; k <= 4; k++) {
        double v = in->vmin + (in->vmax - in->vmin) * k / 4.0, y = y1 - (y1 - y0) * k / 4.0;
        char t[32];
        snprintf(t, sizeof t, "%.3g", v);
        rnd_schem_pen_line(p, x0 + bw, y, x0 + bw + 0.3 * fs, y, fmax(1.0, fs / 18.0), E3_INK);
        rnd_schem_pen_text(p, t, x0 + bw + 0.45 * fs, y, 0.8 * fs, RND_SCHEM_LEFT | RND_SCHEM_MIDDLE, E3_INK, NULL);
    }
    if (in->cbar_label && in->cbar_label[0])
        rnd_schem_pen_text(p, in->cbar_label, x0 + 0.5 * bw, y0 - 0.6 * fs, 0.85 * fs,
                           RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, E3_INK, NULL);
    const double val[2] = {in->value1, in->value2};
    const char *mk[2] = {mk1, mk2};
    for (int k = 0; k < 2; k++) {
        double t = (val[k] - in->vmin) / (in->vmax - in->vmin);
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double y = y1 - (y1 - y0) * t;
        rnd_schem_pen_arrowhead(p, x0 - 1, y, 1, 0, 0.55 * fs, E3_INK);
        rnd_schem_pen_text(p, mk[k], x0 - 0.65 * fs, y, 0.75 * fs, RND_SCHEM_RIGHT | RND_SCHEM_MIDDLE, E3_INK, NULL);
    }
}

/* A muscle's label beside its belly's straight part, away from the
 * globe, with a leader line; the box goes to info. */
static int e3_overlap(const double *a, const double *b, double pad)
{
    return a[0] < b[2] + pad && b[0] < a[2] + pad && a[1] < b[3] + pad && b[1] < a[3] + pad;
}

/* avoid: a box already taken (another label), or NULL */
static void e3_muscle_label(rnd_eye3d *e, const char *text, v3 anchor, double fs, double *box, const double *avoid)
{
    double ax, ay, gx = e->info.globe_px[0], gy = e->info.globe_px[1];
    e3_px(e, anchor, &ax, &ay);
    double dx = ax - gx, dy = ay - gy, l = hypot(dx, dy);
    if (l < 1) {
        dx = 0;
        dy = 1;
        l = 1;
    }
    dx /= l;
    dy /= l;
    double tx = ax + dx * 2.2 * fs, ty = ay + dy * 2.2 * fs;
    int flags = dx > 0.35 ? RND_SCHEM_LEFT : dx < -0.35 ? RND_SCHEM_RIGHT : RND_SCHEM_CENTER;
    flags |= dy > 0.35 ? RND_SCHEM_TOP : dy < -0.35 ? RND_SCHEM_BOTTOM : RND_SCHEM_MIDDLE;
    double m[4];
    rnd_schem_pen_measure(e->pen, text, fs, flags, m);
    /* keep the whole label on the canvas */
    double sx = 0, sy = 0, pad = 0.4 * fs;
    if (tx + m[0] < pad)
        sx = pad - (tx + m[0]);
    if (tx + m[2] > e->w - pad)
        sx = e->w - pad - (tx + m[2]);
    if (ty + m[1] < pad)
        sy = pad - (ty + m[1]);
    if (ty + m[3] > e->h - pad)
        sy = e->h - pad - (ty + m[3]);
    tx += sx;
    ty += sy;
    /* seen from the side both bands project to one place: step the second
     * label down (or up, near the bottom) until it is clear of the first */
    double step = 1.3 * (m[3] - m[1]), dir = ty + m[3] + 3 * step > e->h ? -1.0 : 1.0;
    for (int i = 0; avoid && i < 8; i++) {
        const double b[4] = {tx + m[0], ty + m[1], tx + m[2], ty + m[3]};
        if (!e3_overlap(b, avoid, 0.3 * fs))
            break;
        ty += dir * step;
    }
    rnd_schem_pen_text(e->pen, text, tx, ty, fs, flags, E3_INK, box);
    /* leader: from the anchor to the nearest point of the label's box */
    double lx = fmin(fmax(ax, box[0]), box[2]), ly = fmin(fmax(ay, box[1]), box[3]);
    double ll = hypot(lx - ax, ly - ay);
    if (ll > 0.6 * fs)
        rnd_schem_pen_line(e->pen, ax, ay, ax + (lx - ax) * (1 - 0.25 * fs / ll), ay + (ly - ay) * (1 - 0.25 * fs / ll),
                           fmax(1.0, fs / 16.0), E3_INK);
    rnd_schem_pen_disc(e->pen, ax, ay, fmax(1.5, fs / 8.0), 0, E3_INK);
}

int rnd_eye3d_render(rnd_eye3d *e, const rnd_eye3d_in *in, rnd_canvas *out)
{
    if (!e)
        return RND_EINVAL;
    e->valid = 0;
    e->errmsg[0] = '\0';
    if (!in || !out) {
        e3_fail(e, "rnd_eye3d_render: NULL %s", in ? "canvas" : "input");
        return RND_EINVAL;
    }
    int rc = e3_check(e, in);
    if (rc)
        return rc;
    const double r = in->r;
    double lo, hi, d = e3_solve_origin(r, in->ltmp, &lo, &hi);
    if (d < 0) {
        e3_fail(e, "ltmp %g cm: an origin behind a globe of radius %g cm gives %.4g..%.4g cm", in->ltmp, r, lo, hi);
        return RND_EINVAL;
    }
    /* the eye's rotation about z: toward the agonist's side for theta > 0
     * (lateral = -y for this right eye) */
    const double th = in->theta * E3_DEG;
    const double psi = in->agonist == RND_EYE3D_MEDIAL ? th : -th;
    e3_path path[2]; /* [0] lateral, [1] medial */
    e3_path_make(r, d, -psi, &path[0]); /* mirrored: the lateral side sees -psi */
    e3_path_make(r, d, psi, &path[1]);
    /* muscle 1 (agonist) is path[ag] */
    const int ag = in->agonist == RND_EYE3D_MEDIAL ? 1 : 0;
    double lm[2]; /* by side */
    const double lmi[2] = {in->lm1, in->lm2};
    for (int k = 0; k < 2; k++) {
        int side = k == 0 ? ag : 1 - ag;
        double L = path[side].len, v = lmi[k];
        if (isnan(v))
            v = L - (in->ltmp - in->lmp);
        if (!(v > 0 && v <= L + 1e-9)) {
            e3_fail(e, "lm%d %g cm: outside (0, %.4g] (the muscle-tendon path ltm%d at theta %g deg; lmp %g)", k + 1, v,
                    L, k + 1, in->theta, in->lmp);
            return RND_EINVAL;
        }
        lm[side] = v;
    }

    /* the target first: a size GL refuses fails before out is touched */
    rnd_gl_target tg = {24, in->samples};
    if ((rc = rnd_gl_begin_target(e->gl, in->w, in->h, &tg)) != RND_OK) {
        e3_fail(e, "size %dx%d, samples %d: %s", in->w, in->h, in->samples, rnd_gl_errmsg(e->gl));
        return rc;
    }
    if ((rc = rnd_canvas_alloc(out, in->w, in->h)) != RND_OK) {
        e3_fail(e, "rnd_canvas_alloc(%dx%d): %s", in->w, in->h, rnd_strerror(rc));
        return rc;
    }
    e->w = in->w;
    e->h = in->h;
    const double fs = fmax(11.0, 26.0 * sqrt((double)in->w * in->h / (1280.0 * 960.0)));

    /* camera: looking at the middle of the scene, framed to fit points that
     * do not depend on theta, so that frames of a saccade line up */
    const double axlen = 2.05 * r;
    v3 target = V(0.5 * (axlen - d), 0, 0), campos;
    m4 cam = e3_camera(in->cam_az * E3_DEG, in->cam_el * E3_DEG, target, &campos);
    double bx0 = 1e30, by0 = 1e30, bx1 = -1e30, by1 = -1e30;
    {
        v3 pts[64];
        int np = 0;
        for (int i = 0; i < 26; i++) {
            int a = i % 3 - 1, b = i / 3 % 3 - 1, c = i / 9 - 1;
            if (a == 0 && b == 0 && c == 0)
                c = 1;
            pts[np++] = vmul(vnorm(V(a, b, c)), r + E3_T_BELLY);
        }
        pts[np++] = V(axlen + 0.25, 0, 0);
        pts[np++] = V(0, axlen + 0.25, 0);
        pts[np++] = V(0, 0, axlen + 0.25);
        pts[np++] = V(-d, E3_RING + 0.3, 0);
        pts[np++] = V(-d, -E3_RING - 0.3, 0);
        pts[np++] = V(-d, 0, E3_RING + 0.1);
        pts[np++] = V(-d, 0, -E3_RING - 0.1);
        for (int i = 0; i < np; i++) {
            double c[4];
            if (!e3_clip(&cam, pts[i], c))
                continue;
            double X = c[0] / c[3], Y = c[1] / c[3];
            bx0 = fmin(bx0, X);
            bx1 = fmax(bx1, X);
            by0 = fmin(by0, Y);
            by1 = fmax(by1, Y);
        }
    }
    /* the drawing box: margins for the labels, the colour bar, the title */
    double mx0 = 5.0 * fs, mx1 = in->w - 5.0 * fs, my0 = 2.5 * fs, my1 = in->h - 2.0 * fs;
    if (in->title && in->title[0])
        my0 += 1.8 * fs;
    if (in->coloring == RND_EYE3D_COLOR_SCALAR)
        mx1 -= 4.5 * fs;
    double k = fmin((mx1 - mx0) / (bx1 - bx0), (my1 - my0) / (by1 - by0));
    double cx = 0.5 * (mx0 + mx1) - k * 0.5 * (bx0 + bx1), cy = 0.5 * (my0 + my1) + k * 0.5 * (by0 + by1);
    /* pixel px = cx + k X, py = cy - k Y, as clip rows (canvas row 0 is NDC -1) */
    m4 fit = {{{2 * k / in->w, 0, 0, 2 * cx / in->w - 1},
               {0, -2 * k / in->h, 0, 2 * cy / in->h - 1},
               {0, 0, 1, 0},
               {0, 0, 0, 1}}};
    /* fit acts on NDC: compose it with the w division kept (x' = a x + b w) */
    e->vp = mmul(&fit, &cam);
    e->valid = 1; /* for the projection below; cleared again on failure */

    /* geometry that moves: muscles, axes, annulus */
    e->nv = e->ni = 0;
    e->oom = 0;
    rnd_color belly[2];
    for (int k2 = 0; k2 < 2; k2++) {
        int side = k2 == 0 ? ag : 1 - ag;
        double v = k2 == 0 ? in->value1 : in->value2;
        rnd_color c = k2 == 0 ? in->color1 : in->color2;
        belly[side] = in->coloring == RND_EYE3D_COLOR_SCALAR ? e3_mapped(in, v) : c;
    }
    e3_muscle(e, r, &path[0], -1.0, lm[0], belly[0]);
    e3_muscle(e, r, &path[1], +1.0, lm[1], belly[1]);
    const double arad = 0.0125; /* cm: the axes are thin rods */
    const v3 axis[3] = {V(1, 0, 0), V(0, 1, 0), V(0, 0, 1)};
    for (int i = 0; i < 3; i++) {
        /* from the centre out: the parts inside the globe are hidden, and
         * stubs of the negative halves beside it read as stray marks */
        v3 a0 = V(0, 0, 0), a1 = vmul(axis[i], axlen), tip = vmul(axis[i], axlen + 0.22);
        e3_tube(e, a0, a1, arad, arad, E3_AXIS, 16);
        e3_tube(e, a1, tip, 3.6 * arad, 0.0005, E3_AXIS, 24);
    }
    e3_annulus(e, d);
    if (e->oom) {
        e3_fail(e, "muscle meshes: out of memory");
        e->valid = 0;
        return RND_ENOMEM;
    }

    const rnd_glapi *a = e->api;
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
    v3 f = vnorm(vsub(target, campos)), up = fabs(f.z) > 0.999 ? V(1, 0, 0) : V(0, 0, 1);
    v3 sx = vnorm(vcross(f, up)), uy = vcross(sx, f);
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

    /* what the labels and tests need */
    rnd_eye3d_info *inf = &e->info;
    memset(inf, 0, sizeof *inf);
    e3_px(e, V(0, 0, 0), &inf->globe_px[0], &inf->globe_px[1]);
    {
        /* silhouette radius: the projection of a radius at right angles to the view */
        double ex, ey;
        e3_px(e, vmul(sx, r), &ex, &ey);
        inf->globe_rpx = hypot(ex - inf->globe_px[0], ey - inf->globe_px[1]);
    }
    e3_px(e, V(r * cos(psi), r * sin(psi), 0), &inf->pupil_px[0], &inf->pupil_px[1]);
    for (int k2 = 0; k2 < 2; k2++) {
        int side = k2 == 0 ? ag : 1 - ag;
        inf->path_len[k2] = path[side].len;
        inf->arc_len[k2] = path[side].la;
        inf->belly_len[k2] = lm[side];
    }
    inf->origin_dist = d;

    /* labels, the colour bar, title and note */
    rnd_schem_pen_begin(e->pen);
    if (in->labels) {
        static const char *const an[3] = {"x", "y", "z"};
        for (int i = 0; i < 3; i++) {
            double tx, ty, bx, by;
            e3_px(e, vmul(axis[i], axlen + 0.22), &tx, &ty);
            e3_px(e, vmul(axis[i], axlen), &bx, &by);
            double dx = tx - bx, dy = ty - by, l = hypot(dx, dy);
            if (l < 1e-6) {
                dx = 1;
                dy = 0;
                l = 1;
            }
            rnd_schem_pen_text(e->pen, an[i], tx + dx / l * 0.8 * fs, ty + dy / l * 0.8 * fs, 1.15 * fs,
                               RND_SCHEM_CENTER | RND_SCHEM_MIDDLE | RND_SCHEM_MATH, E3_INK, NULL);
        }
        for (int side = 0; side < 2; side++) {
            const e3_path *p = &path[side];
            double s = 0.45 * fmin(p->ls, lm[side]), x, y, nx, ny, kk;
            e3_path_at(p, r, s, &x, &y, &nx, &ny, &kk);
            double sg = side ? 1.0 : -1.0;
            v3 an3 = V(x + nx * E3_T_BELLY, sg * (y + ny * E3_T_BELLY), 0);
            e3_muscle_label(e, side ? "medial rectus" : "lateral rectus", an3, fs, inf->label_box[side],
                            side ? inf->label_box[0] : NULL);
        }
    }
    if (in->coloring == RND_EYE3D_COLOR_SCALAR)
        e3_colorbar(e, in, fs, in->w - 3.6 * fs, 0.3 * in->h, 0.75 * in->h, ag ? "MR" : "LR", ag ? "LR" : "MR");
    if (in->title && in->title[0])
        rnd_schem_pen_text(e->pen, in->title, 0.5 * in->w, 0.6 * fs, 1.15 * fs,
                           RND_SCHEM_CENTER | RND_SCHEM_TOP | RND_SCHEM_BOLD, E3_INK, NULL);
    if (in->note && in->note[0])
        rnd_schem_pen_text(e->pen, in->note, 0.8 * fs, in->h - 0.8 * fs, 0.9 * fs, RND_SCHEM_LEFT | RND_SCHEM_BOTTOM,
                           E3_INK, NULL);
    if ((rc = rnd_schem_pen_flush(e->pen, in->w, in->h)) != RND_OK) {
        e3_fail(e, "labels: %s", rnd_schem_pen_errmsg(e->pen));
        e->valid = 0;
        return rc;
    }
    if ((rc = rnd_gl_read(e->gl, out)) != RND_OK) {
        e3_fail(e, "rnd_gl_read: %s", rnd_gl_errmsg(e->gl));
        e->valid = 0;
        return rc;
    }
    return RND_OK;
}
