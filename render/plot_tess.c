/* plot_tess.c - screen geometry into triangles: the vertex and index
 * arrays of a render, scissor commands, rectangles, markers, mitred
 * polylines, glyph quads; and the curve thinning and segment clipping the
 * series use before they tessellate.
 *
 * Every vertex carries what the fragment shader (plot_gl.c) needs for its
 * analytic anti-aliasing: the distances across and along a line, to a
 * band's edges, from a marker's centre.  Lines are mitred triangle strips
 * whose consecutive quads share edges, so a dense polyline (2,000 points in
 * 700 pixels) does not blend its fringe over itself at every joint. */
#include "plot.h"
#include "grow.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plot_impl.h"

/* ---- arrays and commands ---------------------------------------------------------- */

/* Room for nv more vertices and ni more indices; records RND_ENOMEM. */
int pl_geo_reserve(rnd_ctx *c, size_t nv, size_t ni)
{
    if (c->rc)
        return c->rc;
    pl_vtx *v = rnd_grow(c->v, &c->capv, c->nv + nv, sizeof *v, 1 << 14);
    if (!v)
        return c->rc = RND_ENOMEM;
    c->v = v;
    unsigned *i = rnd_grow(c->idx, &c->capi, c->ni + ni, sizeof *i, 1 << 15);
    if (!i)
        return c->rc = RND_ENOMEM;
    c->idx = i;
    return RND_OK;
}

/* Following indices use the scissor rectangle r (NULL: none). */
void pl_geo_clip(rnd_ctx *c, const int *r)
{
    int on = r != NULL;
    if (on == c->clip && (!on || memcmp(r, c->clip_r, sizeof c->clip_r) == 0))
        return;
    c->clip = on;
    if (on)
        memcpy(c->clip_r, r, sizeof c->clip_r);
    if (c->nc && c->cmd[c->nc - 1].count == 0)
        c->nc--; /* an empty command: reuse it */
    pl_cmd *cmd = rnd_grow(c->cmd, &c->capc, c->nc + 1, sizeof *cmd, 64);
    if (!cmd) {
        if (!c->rc)
            c->rc = RND_ENOMEM;
        return;
    }
    c->cmd = cmd;
    pl_cmd *k = &c->cmd[c->nc++];
    k->first = c->ni;
    k->count = 0;
    k->clip = on;
    if (on)
        memcpy(k->r, r, sizeof k->r);
}

/* Solid axis-aligned rectangle [x0, x1) x [y0, y1). */
void pl_geo_rect(rnd_ctx *c, double x0, double y0, double x1, double y1, pl_rgba col)
{
    if (x1 <= x0 || y1 <= y0 || pl_geo_reserve(c, 4, 6))
        return;
    size_t b = c->nv;
    pl_geo_vtx(c, x0, y0, 0, 0, 0, col, PL_M_SOLID, 0, 0, 0);
    pl_geo_vtx(c, x1, y0, 0, 0, 0, col, PL_M_SOLID, 0, 0, 0);
    pl_geo_vtx(c, x1, y1, 0, 0, 0, col, PL_M_SOLID, 0, 0, 0);
    pl_geo_vtx(c, x0, y1, 0, 0, 0, col, PL_M_SOLID, 0, 0, 0);
    pl_geo_quad(c, b, b + 1, b + 2, b + 3);
}

void pl_geo_marker(rnd_ctx *c, double x, double y, double r, rnd_marker m, double ow, pl_rgba col)
{
    if (pl_geo_reserve(c, 4, 6))
        return;
    int k = (int)m;
    double e = r + ow + 1.5; /* quad half-size: shape, outline, AA fringe */
    if (m == RND_MARKER_OPEN_CIRCLE)
        k = 1;
    if (m == RND_MARKER_OPEN_SQUARE)
        k = 8;
    if (m != RND_MARKER_OPEN_CIRCLE && m != RND_MARKER_OPEN_SQUARE)
        ow = 0.0;
    size_t b = c->nv;
    pl_geo_vtx(c, x - e, y - e, -e, -e, 0, col, PL_M_MARK, r, k, ow);
    pl_geo_vtx(c, x + e, y - e, e, -e, 0, col, PL_M_MARK, r, k, ow);
    pl_geo_vtx(c, x + e, y + e, e, e, 0, col, PL_M_MARK, r, k, ow);
    pl_geo_vtx(c, x - e, y + e, -e, e, 0, col, PL_M_MARK, r, k, ow);
    pl_geo_quad(c, b, b + 1, b + 2, b + 3);
}

static void line_vtx(rnd_ctx *c, double x, double y, double d, double s, double L, const pl_lstyle *st)
{
    pl_vtx *t = pl_geo_vtx(c, x, y, d, s, L - s, st->col, PL_M_LINE, st->hw, st->period > 0 ? st->on : 0.0,
                           st->period);
    t->q = (float)st->phase;
}

/* A polyline through m >= 2 screen points q (x, y pairs), consecutive
 * points distinct, as one mitred triangle strip (two vertices a point).
 * Turns sharper than about 145 degrees break the strip and get a round
 * join instead, since a mitre there would spike far past the corner. */
void pl_geo_polyline(rnd_ctx *c, const double *q, size_t m, const pl_lstyle *st)
{
    /* worst case a point: two vertex pairs and a join disc */
    if (m < 2 || pl_geo_reserve(c, 8 * m + 8, 18 * m + 12))
        return;
    const double h = st->hw + 1.0; /* half extent: line plus AA fringe */
    const double ext = 1.0;        /* ends reach 1 px past the butt for its AA */
    double L = 0.0;
    for (size_t k = 1; k < m; k++)
        L += hypot(q[2 * k] - q[2 * k - 2], q[2 * k + 1] - q[2 * k - 1]);
    double s = 0.0;
    size_t prev = 0; /* first vertex of the previous pair */
    for (size_t k = 0; k < m; k++) {
        double px = q[2 * k], py = q[2 * k + 1];
        double tx0 = 0, ty0 = 0, tx1 = 0, ty1 = 0;
        if (k > 0) {
            double dx = px - q[2 * k - 2], dy = py - q[2 * k - 1], l = hypot(dx, dy);
            tx0 = dx / l;
            ty0 = dy / l;
            s += l;
        }
        if (k + 1 < m) {
            double dx = q[2 * k + 2] - px, dy = q[2 * k + 3] - py, l = hypot(dx, dy);
            tx1 = dx / l;
            ty1 = dy / l;
        }
        size_t b = c->nv;
        if (k == 0 || k + 1 == m) {
            double tx = k == 0 ? tx1 : tx0, ty = k == 0 ? ty1 : ty0;
            double e = k == 0 ? -ext : ext;
            double bx = px + e * tx, by = py + e * ty, sv = k == 0 ? -ext : L + ext;
            line_vtx(c, bx - ty * h, by + tx * h, h, sv, L, st);
            line_vtx(c, bx + ty * h, by - tx * h, -h, sv, L, st);
            if (k > 0)
                pl_geo_quad(c, prev, b, b + 1, prev + 1);
            prev = b;
            continue;
        }
        /* normals (left of travel) and the mitre between them */
        double n0x = -ty0, n0y = tx0, n1x = -ty1, n1y = tx1;
        double mx = n0x + n1x, my = n0y + n1y, ml = hypot(mx, my);
        double dot = ml > 1e-9 ? (mx * n1x + my * n1y) / ml : 0.0;
        if (dot > 0.3) {
            double f = h / dot / ml;
            line_vtx(c, px + mx * f, py + my * f, h, s, L, st);
            line_vtx(c, px - mx * f, py - my * f, -h, s, L, st);
            pl_geo_quad(c, prev, b, b + 1, prev + 1);
            prev = b;
        } else {
            /* end the strip square to the incoming segment, start again
             * square to the outgoing one, fill the corner with a disc */
            line_vtx(c, px + n0x * h, py + n0y * h, h, s, L, st);
            line_vtx(c, px - n0x * h, py - n0y * h, -h, s, L, st);
            pl_geo_quad(c, prev, b, b + 1, prev + 1);
            b = c->nv;
            line_vtx(c, px + n1x * h, py + n1y * h, h, s, L, st);
            line_vtx(c, px - n1x * h, py - n1y * h, -h, s, L, st);
            prev = b;
            if (st->period <= 0.0)
                pl_geo_marker(c, px, py, st->hw, RND_MARKER_CIRCLE, 0.0, st->col);
        }
    }
}

/* A straight line segment as a polyline of two points. */
void pl_geo_segment(rnd_ctx *c, double x0, double y0, double x1, double y1, const pl_lstyle *st)
{
    if (x0 == x1 && y0 == y1)
        return;
    const double q[4] = {x0, y0, x1, y1};
    pl_geo_polyline(c, q, 2, st);
}

/* ---- glyphs ----------------------------------------------------------------- */

int pl_geo_glyph(void *user, const rnd_glyph_quad *q)
{
    pl_textcb *t = user;
    rnd_ctx *c = t->c;
    if (pl_geo_reserve(c, 4, 6))
        return c->rc;
    size_t b = c->nv;
    for (int k = 0; k < 4; k++) {
        pl_geo_vtx(c, (double)q->x[k], (double)q->y[k], (double)q->u[k], (double)q->v[k], 0, t->col, PL_M_GLYPH, 0, 0, 0);
        int xi = (int)q->x[k], yi = (int)q->y[k];
        if (xi < t->box[0])
            t->box[0] = xi;
        if (yi < t->box[1])
            t->box[1] = yi;
        if (xi > t->box[2])
            t->box[2] = xi;
        if (yi > t->box[3])
            t->box[3] = yi;
    }
    pl_geo_quad(c, b, b + 1, b + 2, b + 3);
    return 0;
}

/* ---- thinning and clipping ------------------------------------------------------------ */

/* Curve simplification, one pass (the "sleeve" idea of Zhao and
 * Saalfeld): from the last kept point A, the directions of rays passing
 * within tol of every point seen since form a cone; a point outside the
 * cone, or one turning back towards A, ends the segment at the point before
 * it.  llvmpipe pays a fixed cost a triangle whatever its size, and
 * a smooth curve sampled every half pixel needs a vertex only every few
 * pixels for a 0.2 px error, so this saves most of the draw time of dense
 * series (and of bands, whose thin slivers also shade whole 4x4 blocks). */
typedef struct pl_cone {
    double ax, ay, lo, hi, ref, dmax;
    int have_ref;
} pl_cone;

static void cone_start(pl_cone *k, double ax, double ay)
{
    k->ax = ax;
    k->ay = ay;
    k->lo = -PL_INF;
    k->hi = PL_INF;
    k->dmax = 0.0;
    k->have_ref = 0;
}

/* Would the segment A -> (x, y) pass within tol of all points added so
 * far?  If so narrow the cone by (x, y) and say 1; else leave it, say 0. */
static int cone_add(pl_cone *k, double x, double y, double tol, int commit)
{
    double dx = x - k->ax, dy = y - k->ay, d = hypot(dx, dy);
    if (d <= tol)
        return 1; /* within tol of A: covered by any segment from A */
    double ang = atan2(dy, dx);
    double delta = k->have_ref ? remainder(ang - k->ref, 2.0 * M_PI) : 0.0;
    if (delta < k->lo || delta > k->hi || d + tol < k->dmax)
        return 0;
    if (commit) {
        if (!k->have_ref) {
            k->ref = ang;
            k->have_ref = 1;
        }
        double half = asin(tol / d);
        k->lo = fmax(k->lo, delta - half);
        k->hi = fmin(k->hi, delta + half);
        k->dmax = fmax(k->dmax, d);
    }
    return 1;
}

/* Simplify the points q[0..n-1] (x, y pairs) in place, keeping both ends;
 * returns how many are left. */
size_t pl_simplify(double *q, size_t n, double tol)
{
    if (n <= 2)
        return n;
    size_t out = 1; /* q[0] is kept; writes at out never pass the reads at i */
    pl_cone k;
    cone_start(&k, q[0], q[1]);
    for (size_t i = 1; i < n; i++) {
        if (cone_add(&k, q[2 * i], q[2 * i + 1], tol, 1))
            continue;
        /* the segment from A ends at i - 1: keep it, restart from there */
        double ax = q[2 * (i - 1)], ay = q[2 * (i - 1) + 1];
        q[2 * out] = ax;
        q[2 * out + 1] = ay;
        out++;
        cone_start(&k, ax, ay);
        cone_add(&k, q[2 * i], q[2 * i + 1], tol, 1);
    }
    q[2 * out] = q[2 * (n - 1)];
    q[2 * out + 1] = q[2 * (n - 1) + 1];
    return out + 1;
}

/* The same for a band's samples (x, top, bottom) triples: a sample is
 * dropped only when both edges can do without it. */
size_t pl_simplify_band(double *q, size_t n, double tol)
{
    if (n <= 2)
        return n;
    size_t out = 1;
    pl_cone kt, kb;
    cone_start(&kt, q[0], q[1]);
    cone_start(&kb, q[0], q[2]);
    for (size_t i = 1; i < n; i++) {
        const double *p = &q[3 * i];
        if (cone_add(&kt, p[0], p[1], tol, 0) && cone_add(&kb, p[0], p[2], tol, 0)) {
            cone_add(&kt, p[0], p[1], tol, 1);
            cone_add(&kb, p[0], p[2], tol, 1);
            continue;
        }
        const double *a = &q[3 * (i - 1)];
        double x = a[0], t = a[1], b = a[2];
        q[3 * out] = x;
        q[3 * out + 1] = t;
        q[3 * out + 2] = b;
        out++;
        cone_start(&kt, x, t);
        cone_start(&kb, x, b);
        cone_add(&kt, p[0], p[1], tol, 1);
        cone_add(&kb, p[0], p[2], tol, 1);
    }
    memmove(&q[3 * out], &q[3 * (n - 1)], 3 * sizeof *q);
    return out + 1;
}

/* Liang-Barsky: the part t in [t0, t1] of segment a->b inside r. */
int pl_clip_seg(const double *r, double ax, double ay, double bx, double by, double *t0, double *t1)
{
    double dx = bx - ax, dy = by - ay;
    double p[4] = {-dx, dx, -dy, dy}, q[4] = {ax - r[0], r[2] - ax, ay - r[1], r[3] - ay};
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0.0) {
            if (q[i] < 0.0)
                return 0;
        } else {
            double t = q[i] / p[i];
            if (p[i] < 0.0) {
                if (t > lo)
                    lo = t;
            } else if (t < hi) {
                hi = t;
            }
        }
    }
    if (lo > hi)
        return 0;
    *t0 = lo;
    *t1 = hi;
    return 1;
}
