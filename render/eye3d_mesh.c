/* eye3d_mesh.c - figure 2.1's geometry: the muscles' paths and bands, the
 * axes' rods, the annulus of Zinn and the globe's sphere (eye3d_impl.h). */
#include "eye3d_impl.h"
#include "grow.h"

#include <stdlib.h>

static double smooth01(double a, double b, double x)
{
    double t = (x - a) / (b - a);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3 - 2 * t);
}

static int e3_reserve(rnd_eye3d *e, size_t nv, size_t ni)
{
    if (e->oom)
        return RND_ENOMEM;
    e3_vtx *v = rnd_grow(e->v, &e->capv, e->nv + nv, sizeof *v, 16384);
    if (!v)
        return e->oom = RND_ENOMEM;
    e->v = v;
    unsigned *i = rnd_grow(e->idx, &e->capi, e->ni + ni, sizeof *i, 65536);
    if (!i)
        return e->oom = RND_ENOMEM;
    e->idx = i;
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
void e3_tube(rnd_eye3d *e, v3 a, v3 b, double rad_a, double rad_b, rnd_color col, int nseg)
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

/* ---- geometry of the muscles (the path: eye3d_impl.h) ------------------------------------ */

void e3_path_make(double r, double d, double rot, e3_path *p)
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
double e3_solve_origin(double r, double ltmp, double *lo, double *hi)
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
void e3_path_at(const e3_path *p, double r, double s, double *x, double *y, double *nx, double *ny,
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
void e3_muscle(rnd_eye3d *e, double r, const e3_path *p, double sigma, double lm, rnd_color belly)
{
    enum { NT = 11 }; /* points across the top surface */
    double ss[160];
    int ns = 0;
    /* samples along: dense enough for the arc (3 deg: its chords stray
     * 0.08 px at the default size) and the taper, and a pair around the
     * belly-tendon junction to keep it sharp; 36 straight and 2 deg cost
     * 0.8 ms more a frame for no difference to see */
    int nstr = 24, narc = p->la > 0 ? (int)ceil(p->la / r / (3.0 * E3_DEG)) + 1 : 0;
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
void e3_annulus(rnd_eye3d *e, double d)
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

/* ---- the globe ----------------------------------------------------------------------------- */

/* An icosahedron's faces, each cut into E3_ICO_N^2 triangles and pushed
 * out onto the sphere: triangles of one size everywhere (2880, edges of
 * 5.3 deg: the silhouette's chords stray 0.26 px from the circle at the
 * default 1280 x 960, under MSAA's 4 samples; the 5120 of 4 deg cost 1.2 ms
 * more a frame for 0.04 of 255 mean difference, all at the rim), where the
 * 48 x 96 latitude grid it replaces crowded its 9216 triangles into
 * slivers at the poles: one of them at the front pole, in the iris, where
 * the shader is dearest; llvmpipe shades 4 x 4 blocks, and a sliver pays
 * for every block it touches.  A
 * point on an edge two faces share is computed bit for bit alike in both
 * (the same products, one of them exactly zero, summed in either order), so
 * the mesh has no cracks.  Shading and colours come from the interpolated
 * position (eye3d_gl.c), not from the mesh. */
#define E3_ICO_N 12

int e3_sphere_mesh(rnd_eye3d *e)
{
    const int n = E3_ICO_N;
    const double ph = 0.5 * (1.0 + sqrt(5.0));
    const v3 ico[12] = {V(-1, ph, 0), V(1, ph, 0),  V(-1, -ph, 0), V(1, -ph, 0), V(0, -1, ph), V(0, 1, ph),
                        V(0, -1, -ph), V(0, 1, -ph), V(ph, 0, -1),  V(ph, 0, 1),  V(-ph, 0, -1), V(-ph, 0, 1)};
    static const unsigned char face[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                              {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                              {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                              {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    const size_t per = (size_t)(n + 1) * (size_t)(n + 2) / 2;
    e->nv = e->ni = 0;
    if (e3_reserve(e, 20 * per, 20 * 3 * (size_t)n * (size_t)n))
        return RND_ENOMEM;
    for (int f = 0; f < 20; f++) {
        const v3 A = ico[face[f][0]], B = ico[face[f][1]], C = ico[face[f][2]];
        /* the sphere's triangles wind clockwise seen from outside
         * (eye3d_gl.c culls with that): swap the face's B and C roles when
         * its listed order is the other way */
        const int flip = vdot(vcross(vsub(B, A), vsub(C, A)), A) > 0;
        const size_t base = e->nv;
        for (int i = 0; i <= n; i++)
            for (int j = 0; j <= n - i; j++) {
                v3 q = vnorm(vadd(vadd(vmul(A, n - i - j), vmul(B, i)), vmul(C, j)));
                e3_vert(e, q, q, E3_SCLERA, 1, 0.16);
            }
/* index of grid point (i, j) of this face: rows of n + 1 - i points */
#define E3_IX(i, j) ((unsigned)(base + (size_t)(i) * (size_t)(2 * n + 3 - (i)) / 2 + (size_t)(j)))
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n - i; j++) {
                unsigned t[2][3] = {{E3_IX(i, j), E3_IX(i + 1, j), E3_IX(i, j + 1)},
                                    {E3_IX(i + 1, j), E3_IX(i + 1, j + 1), E3_IX(i, j + 1)}};
                for (int k = 0; k < (j < n - i - 1 ? 2 : 1); k++) {
                    unsigned *q = &e->idx[e->ni];
                    q[0] = t[k][0];
                    q[1] = flip ? t[k][2] : t[k][1];
                    q[2] = flip ? t[k][1] : t[k][2];
                    e->ni += 3;
                }
            }
#undef E3_IX
    }
    return RND_OK;
}
