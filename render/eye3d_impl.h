/* eye3d_impl.h - what the files of figure 2.1 share; not for callers.
 *
 * eye3d.h is the manual; this is the inside, as plot_impl.h is for the
 * plotter: the figure's dimensions and colours, the vector and matrix
 * types, the vertex format, the renderer's state and the functions one
 * part calls in another.  The small vector helpers are static inline, so
 * splitting the files costs no calls.
 *
 * The parts, in the order a render uses them:
 *   eye3d.c       the inputs (defaults, checks), the camera and its fit to
 *                 the canvas, the render entry point, and the 2-D layer
 *                 over the scene: axis names, muscle labels, colour bar;
 *   eye3d_mesh.c  the geometry in the head frame: the muscles' paths
 *                 (origin, tangent point, wrapped arc), their bands, the
 *                 axes' rods, the annulus of Zinn and the globe's sphere;
 *   eye3d_gl.c    the GL side: shaders, buffers, the sphere's upload, the
 *                 frame's uniforms and draw calls; creating and freeing. */
#ifndef RND_EYE3D_IMPL_H
#define RND_EYE3D_IMPL_H

#include <math.h>
#include <stddef.h>

#include "eye3d.h"
#include "gl.h"
#include "schematic.h"

/* ---- the figure's dimensions (cm) and colours ------------------------------------------ */

#define E3_DEG (M_PI / 180.0)
#define E3_INSERT_DEG 55.0 /* insertion, from the front pole */
#define E3_RING 0.35       /* annulus radius, cm */
#define E3_W_GLOBE 0.9     /* band width at the globe, cm */
#define E3_W_ORIGIN 0.3
#define E3_T_BELLY 0.3 /* thickness */
#define E3_T_ORIGIN 0.12
#define E3_T_TENDON 0.07
#define E3_IRIS 0.6 /* cm, radii on the sphere of the default radius E3_R0, */
#define E3_PUPIL 0.2 /* in proportion on any other (the same angles) */
#define E3_R0 1.24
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

/* ---- small linear algebra ------------------------------------------------------------- */

typedef struct v3 {
    double x, y, z;
} v3;

static inline v3 V(double x, double y, double z) { return (v3){x, y, z}; }
static inline v3 vadd(v3 a, v3 b) { return V(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline v3 vsub(v3 a, v3 b) { return V(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline v3 vmul(v3 a, double s) { return V(a.x * s, a.y * s, a.z * s); }
static inline double vdot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline v3 vcross(v3 a, v3 b) { return V(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
static inline double vlen(v3 a) { return sqrt(vdot(a, a)); }
static inline v3 vnorm(v3 a)
{
    double l = vlen(a);
    return l > 1e-12 ? vmul(a, 1.0 / l) : V(0, 0, 1);
}

/* 4x4 row-major m[r][c]; uploaded transposed (GL takes columns) */
typedef struct m4 {
    double m[4][4];
} m4;

/* ---- the renderer ----------------------------------------------------------------------- */

typedef struct e3_vtx {
    float p[3], n[3];
    unsigned char c[4];
    float m[2]; /* kind (1: globe), specular strength */
} e3_vtx;

/* A program and its uniforms (-1: one it does not have) */
typedef struct e3_prog {
    GLuint id;
    GLint u_mvp, u_scale, u_campos, u_l1, u_l2, u_eye, u_sclera, u_iris, u_pupil, u_cos;
} e3_prog;

struct rnd_eye3d {
    rnd_gl *gl;
    const rnd_glapi *api;
    rnd_schem_pen *pen;
    e3_prog prog[3]; /* [0] the globe's, [1] the plain one, [2] the globe's
                      * without the iris (eye3d_gl.c) */
    GLuint vao[2], vbo[2], ibo[2];
    GLuint clear_prog, clear_vao, clear_vbo; /* the clear of e->rects */
    float *cq;                               /* its corners, 12 a rectangle */
    size_t cqcap;
    size_t nsphere;       /* indices of the sphere mesh */
    float *sp;            /* their unit positions, 3 a vertex */
    unsigned *sidx;       /* the mesh's indices as made */
    unsigned *sorder;     /* this frame's order: the iris's triangles first */
    double *bx, *pxy;     /* this frame's bands (bands.h) and projected vertices */
    size_t bxcap, pxycap;
    int (*rects)[4];      /* the rectangles read back (eye3d.c e3_rects) */
    size_t rcap;
    int nrects;
    double inscribed;     /* the unit sphere mesh's inscribed radius (its
                           * nearest face plane to the centre) */
    size_t vcap, icap;    /* bytes of the dynamic buffers */
    e3_vtx *v;
    size_t nv, capv;
    unsigned *idx;
    size_t ni, capi;
    int oom;
    m4 vp;        /* head frame to clip (with the pixel fit) */
    int w, h, valid;
    double radius; /* the globe's, cm, of the frame being drawn */
    rnd_eye3d_info info;
    char errmsg[320];
};

/* e->errmsg from fmt (eye3d.c). */
void e3_fail(rnd_eye3d *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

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

/* ---- the parts' entry points -------------------------------------------------------- */

/* eye3d_mesh.c.  The path of a globe of radius r whose muscle's origin is
 * d behind the centre, the eye turned rot toward the back of this side;
 * the origin d whose path at primary position is ltmp long (-1 outside
 * the lengths *lo..*hi an origin can give); the point, outward normal and
 * curvature weight at arc length s of a path. */
void e3_path_make(double r, double d, double rot, e3_path *p);
double e3_solve_origin(double r, double ltmp, double *lo, double *hi);
void e3_path_at(const e3_path *p, double r, double s, double *x, double *y, double *nx, double *ny, double *k);
/* Builders into e's vertex and index arrays; out of memory is sticky in
 * e->oom (they then do nothing): a muscle's band (sigma +1 medial, -1
 * lateral; belly lm long), a rod or cone from a to b, the annulus at x = -d;
 * and the unit sphere alone in the arrays (emptied first; RND_ENOMEM). */
void e3_muscle(rnd_eye3d *e, double r, const e3_path *p, double sigma, double lm, rnd_color belly);
void e3_tube(rnd_eye3d *e, v3 a, v3 b, double rad_a, double rad_b, rnd_color col, int nseg);
void e3_annulus(rnd_eye3d *e, double d);
int e3_sphere_mesh(rnd_eye3d *e);

/* eye3d.c: p (head frame, cm) through e->vp into canvas pixels *x, *y;
 * 0 when p is not in front of the camera (*x, *y then mean nothing). */
int e3_win(const rnd_eye3d *e, v3 p, double *x, double *y);

/* eye3d_gl.c: clear e->rects of the bound target (eye3d.c e3_rects, made
 * first) and draw the sphere and e's arrays with e->vp (the arrays' index
 * list loses the triangles the globe hides); the camera at campos looking
 * along f, sx and uy its right and up (the lights are fixed to them), psi
 * the eye's rotation about z.  RND_EGL, RND_ENOMEM (e->errmsg, e->valid
 * cleared). */
int e3_gl_draw(rnd_eye3d *e, const rnd_eye3d_in *in, v3 campos, v3 f, v3 sx, v3 uy, double psi);

#endif
