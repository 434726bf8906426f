/* eye3d.c - figure 2.1: the globe and the horizontal recti in 3-D; the
 * inputs, the camera, the render and the labels over it (the parts:
 * eye3d_impl.h). */
#include "eye3d_impl.h"

#include "bands.h"
#include "grow.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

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

void e3_fail(rnd_eye3d *e, const char *fmt, ...)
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

int e3_win(const rnd_eye3d *e, v3 p, double *x, double *y)
{
    double c[4];
    int front = e3_clip(&e->vp, p, c);
    /* clip -> NDC -> canvas pixels (NDC y -1 is canvas row 0: gl.h) */
    *x = (c[0] / c[3] + 1.0) * 0.5 * e->w;
    *y = (c[1] / c[3] + 1.0) * 0.5 * e->h;
    return front;
}

int rnd_eye3d_project(const rnd_eye3d *e, const double xyz[3], double *px, double *py)
{
    double x, y;
    if (!e || !e->valid || !xyz || !e3_win(e, V(xyz[0], xyz[1], xyz[2]), &x, &y))
        return RND_EINVAL;
    if (px)
        *px = x;
    if (py)
        *py = y;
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

/* The rectangles a frame can draw into, row band by row band (bands.h),
 * into e->rects: from e->vp, the arrays and the pen's queue; the globe
 * inside the projection of a 32-gon around its silhouette circle seen from
 * cam (the sphere's image is that of the disk the circle bounds;
 * perspective keeps the polygon convex, all in front of the camera, so
 * where it meets a band it is spanned by the edges that cross the band:
 * each edge's box is folded), the box of every triangle of the muscles,
 * axes and annulus and of every label's triangle; two pixels more for the
 * samples of edge pixels.  Outside them the target keeps the clear
 * colour, so only they are resolved and read back: with 4x multisampling
 * the resolve costs in proportion to the pixels (llvmpipe averages every
 * sample), and the scene leaves most of its bounding box white.  Bands of
 * 16 rows; neighbours merge while a merge adds fewer than 8000 pixels,
 * about what one more resolve costs (rnd_gl_read_rects).  The whole canvas
 * when a point is behind the camera (not with the fitted camera, but the
 * bound must hold).  Returns RND_OK or RND_ENOMEM. */
#define E3_BAND 16
static int e3_rects(rnd_eye3d *e, v3 cam)
{
    enum { NS = 32 };
    const int nb = (e->h + E3_BAND - 1) / E3_BAND;
    const double m = 2.0;
    double *xr = rnd_grow(e->bx, &e->bxcap, 2 * (size_t)nb, sizeof *xr, 256);
    double *pp = rnd_grow(e->pxy, &e->pxycap, 2 * e->nv, sizeof *pp, 1024);
    int(*rc)[4] = rnd_grow(e->rects, &e->rcap, (size_t)nb, sizeof *rc, 64);
    if (xr)
        e->bx = xr;
    if (pp)
        e->pxy = pp;
    if (rc)
        e->rects = rc;
    if (!xr || !pp || !rc)
        return RND_ENOMEM;
    for (int k = 0; k < nb; k++) {
        xr[2 * k] = HUGE_VAL;
        xr[2 * k + 1] = -HUGE_VAL;
    }
    const double r = e->radius, D = vlen(cam);
    int whole = !(D > r);
    /* the silhouette circle: centre r^2/D toward the camera, radius
     * r sqrt(1 - r^2/D^2); the 32-gon's corners at that over cos(pi/32) */
    const v3 u = vmul(cam, 1.0 / D), o = vmul(u, r * r / D);
    const v3 ea = vnorm(vcross(u, fabs(u.z) < 0.9 ? V(0, 0, 1) : V(1, 0, 0))), eb = vcross(u, ea);
    const double rho = r * sqrt(fmax(0.0, 1.0 - r * r / (D * D))) / cos(M_PI / NS);
    double sx[NS], sy[NS];
    for (int i = 0; i < NS && !whole; i++) {
        double th = 2.0 * M_PI * i / NS;
        if (!e3_win(e, vadd(o, vmul(vadd(vmul(ea, cos(th)), vmul(eb, sin(th))), rho)), &sx[i], &sy[i]))
            whole = 1;
    }
    for (int i = 0; i < NS && !whole; i++) {
        int j = (i + 1) % NS;
        rnd_bands_fold(xr, nb, E3_BAND, m, fmin(sx[i], sx[j]), fmin(sy[i], sy[j]), fmax(sx[i], sx[j]),
                       fmax(sy[i], sy[j]));
    }
    for (size_t i = 0; i < e->nv && !whole; i++) {
        if (!e3_win(e, V(e->v[i].p[0], e->v[i].p[1], e->v[i].p[2]), &pp[2 * i], &pp[2 * i + 1]))
            whole = 1;
    }
    for (size_t i = 0; i + 2 < e->ni && !whole; i += 3) {
        const double *a = &pp[2 * e->idx[i]], *b = &pp[2 * e->idx[i + 1]], *q = &pp[2 * e->idx[i + 2]];
        rnd_bands_fold(xr, nb, E3_BAND, m, fmin(a[0], fmin(b[0], q[0])), fmin(a[1], fmin(b[1], q[1])),
                       fmax(a[0], fmax(b[0], q[0])), fmax(a[1], fmax(b[1], q[1])));
    }
    rnd_schem_pen_bands(e->pen, E3_BAND, nb, m, xr);
    e->nrects = 0;
    if (whole) {
        e->rects[0][0] = e->rects[0][1] = 0;
        e->rects[0][2] = e->w;
        e->rects[0][3] = e->h;
        e->nrects = 1;
        return RND_OK;
    }
    for (int k = 0; k < nb; k++) {
        if (!(xr[2 * k] <= xr[2 * k + 1]))
            continue;
        /* clamped before the casts: a far-off box cannot overflow an int */
        int q[4] = {(int)fmin((double)e->w, fmax(0.0, floor(xr[2 * k]))), k * E3_BAND,
                    (int)fmin((double)e->w, fmax(0.0, ceil(xr[2 * k + 1]))),
                    k * E3_BAND + E3_BAND < e->h ? k * E3_BAND + E3_BAND : e->h};
        if (q[2] <= q[0])
            continue;
        int *p = e->nrects ? e->rects[e->nrects - 1] : NULL;
        if (p && p[3] == q[1]) {
            int x0 = p[0] < q[0] ? p[0] : q[0], x1 = p[2] > q[2] ? p[2] : q[2];
            long merged = (long)(x1 - x0) * (q[3] - p[1]);
            long apart = (long)(p[2] - p[0]) * (p[3] - p[1]) + (long)(q[2] - q[0]) * (q[3] - q[1]);
            if (merged - apart < 8000) {
                p[0] = x0;
                p[2] = x1;
                p[3] = q[3];
                continue;
            }
        }
        memcpy(e->rects[e->nrects++], q, sizeof q);
    }
    return RND_OK;
}

/* The clear colour (white) around e->rects, on the CPU: what the resolve
 * would have given there, byte for byte.  The rectangles are row bands
 * from the top down. */
static void e3_fill_outside(const rnd_eye3d *e, rnd_canvas *c)
{
    int k = 0;
    for (int y = 0; y < c->h; y++) {
        unsigned char *row = rnd_canvas_at(c, 0, y);
        while (k < e->nrects && e->rects[k][3] <= y)
            k++;
        const int *q = k < e->nrects && e->rects[k][1] <= y ? e->rects[k] : NULL;
        if (!q) {
            memset(row, 255, (size_t)c->w * 3);
            continue;
        }
        memset(row, 255, (size_t)q[0] * 3);
        memset(row + (size_t)q[2] * 3, 255, (size_t)(c->w - q[2]) * 3);
    }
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
    e->radius = r;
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

    /* the camera's axes: the lights are fixed to them (e3_gl_draw), the
     * globe's silhouette is measured along sx */
    v3 f = vnorm(vsub(target, campos)), up = fabs(f.z) > 0.999 ? V(1, 0, 0) : V(0, 0, 1);
    v3 sx = vnorm(vcross(f, up)), uy = vcross(sx, f);
    /* what the labels and tests need (from the projection alone: the
     * labels are queued before anything is drawn, so that the area to read
     * back is known first) */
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
    if ((rc = e3_rects(e, campos)) != RND_OK) {
        e3_fail(e, "read-back bands: out of memory");
        e->valid = 0;
        return rc;
    }
    if ((rc = e3_gl_draw(e, in, campos, f, sx, uy, psi)) != RND_OK)
        return rc;
    if ((rc = rnd_schem_pen_flush(e->pen, in->w, in->h)) != RND_OK) {
        e3_fail(e, "labels: %s", rnd_schem_pen_errmsg(e->pen));
        e->valid = 0;
        return rc;
    }
    if ((rc = rnd_gl_read_rects(e->gl, out, (const int(*)[4])e->rects, e->nrects)) != RND_OK) {
        e3_fail(e, "rnd_gl_read_rects: %s", rnd_gl_errmsg(e->gl));
        e->valid = 0;
        return rc;
    }
    e3_fill_outside(e, out);
    e->info.read_rects = e->nrects;
    e->info.read_px = 0;
    for (int i = 0; i < e->nrects; i++)
        e->info.read_px += (long)(e->rects[i][2] - e->rects[i][0]) * (e->rects[i][3] - e->rects[i][1]);
    return RND_OK;
}
