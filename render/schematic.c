/* schematic.c - figure 2.2, the eye plant as a mechanical diagram, drawn
 * with the pen (schematic_pen.c). */
#include "schematic.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- figure 2.2 ------------------------------------------------------------------------ */

#define SC_INK 0x1E2328u
#define SC_VALUE 0x4A5560u
#define SC_GLOBE_FILL 0xF1F4F8u
#define SC_CE_FILL 0xFBE3CBu
#define SC_BLOCK_FILL 0xFFF6ECu
#define SC_MASS_FILL 0x8C9BAAu
#define SC_FLUID 0xD6E4F0u
#define SC_FORCE 0xC0392Bu
#define SC_BG 0xFFFFFFu
#define SC_MAX_LABELS 64
#define SC_DESIGN_H 720.0 /* design units: 1600 x 720, y 0 at the top */

typedef struct sc_label {
    char sym[24];
    double box[4];
} sc_label;

struct rnd_schem {
    rnd_schem_pen *pen;
    rnd_gl *gl;
    double s, ox, oy; /* design units (1600 x 900) to pixels */
    double lw, thin;  /* stroke widths, pixels */
    const rnd_schem_in *in;
    sc_label lab[SC_MAX_LABELS];
    int nlab, valid;
    double gx, gy, gr;
    char errmsg[320];
};

void rnd_schem_defaults(rnd_schem_in *in)
{
    if (!in)
        return;
    memset(in, 0, sizeof *in);
    in->w = 1600;
    in->h = 720;
}

int rnd_schem_new(rnd_gl *gl, rnd_schem **out, char *errmsg, size_t errlen)
{
    if (!out)
        return RND_EINVAL;
    *out = NULL;
    rnd_schem *s = calloc(1, sizeof *s);
    if (!s)
        return RND_ENOMEM;
    int rc = rnd_schem_pen_new(gl, &s->pen, errmsg, errlen);
    if (rc) {
        free(s);
        return rc;
    }
    s->gl = gl;
    *out = s;
    return RND_OK;
}

void rnd_schem_free(rnd_schem *s)
{
    if (!s)
        return;
    rnd_schem_pen_free(s->pen);
    free(s);
}

const char *rnd_schem_errmsg(const rnd_schem *s) { return s ? s->errmsg : ""; }

/* design units to pixels */
static double SX(const rnd_schem *s, double u) { return s->ox + s->s * u; }
static double SY(const rnd_schem *s, double u) { return s->oy + s->s * u; }

static void sc_line(rnd_schem *s, double x0, double y0, double x1, double y1, double w)
{
    rnd_schem_pen_line(s->pen, SX(s, x0), SY(s, y0), SX(s, x1), SY(s, y1), w, SC_INK);
}

static void sc_rect(rnd_schem *s, double x0, double y0, double x1, double y1, rnd_color fill, double w)
{
    const double q[8] = {SX(s, x0), SY(s, y0), SX(s, x1), SY(s, y0), SX(s, x1), SY(s, y1), SX(s, x0), SY(s, y1)};
    rnd_schem_pen_fill(s->pen, q, 4, fill);
    rnd_schem_pen_polyline(s->pen, q, 4, 1, w, SC_INK);
}

/* The value entry for symbol, or NULL. */
static const rnd_schem_value *sc_value(const rnd_schem *s, const char *sym)
{
    for (size_t i = 0; i < s->in->n_values; i++)
        if (!strcmp(s->in->values[i].symbol, sym))
            return &s->in->values[i];
    return NULL;
}

/* A symbol's label at design (x, y) with flags; the value of valkey (NULL:
 * of sym itself), when given, at design height vy: below the label when vy
 * is the label's own y and the label hangs down (TOP), else as its own
 * line at vy (TOP-anchored when vy > y, BOTTOM-anchored above), so a value
 * never lands on the element the label names.  A value of another symbol
 * (F_max beside F_act) is written "F_max = 100 gt".  The box (label and
 * value) is recorded for rnd_schem_label_box. */
static void sc_label_at(rnd_schem *s, const char *sym, double x, double y, int flags, const char *valkey,
                        double vy)
{
    double box[4], vb[4];
    const double fs = 30.0 * s->s, vfs = 21.0 * s->s;
    const rnd_schem_value *v = sc_value(s, valkey ? valkey : sym);
    char txt[256];
    if (v)
        snprintf(txt, sizeof txt, "%s%s%s%s%s", valkey ? valkey : "", valkey ? " = " : "", v->value,
                 v->unit[0] ? " " : "", v->unit);
    int h = flags & 3;
    if (v && vy == y && (flags & 12) == RND_SCHEM_BOTTOM) {
        /* stacked upward: the value next to the element, the label above */
        rnd_schem_pen_text(s->pen, txt, SX(s, x), SY(s, y), vfs, h | RND_SCHEM_BOTTOM, SC_VALUE, vb);
        rnd_schem_pen_text(s->pen, sym, SX(s, x), vb[1] - 1.0 * s->s, fs, h | RND_SCHEM_BOTTOM | RND_SCHEM_MATH,
                           SC_INK, box);
    } else {
        rnd_schem_pen_text(s->pen, sym, SX(s, x), SY(s, y), fs, flags | RND_SCHEM_MATH, SC_INK, box);
        if (v) {
            int below = vy == y || vy > y;
            double py = vy == y ? box[3] + 2.0 * s->s : SY(s, vy);
            rnd_schem_pen_text(s->pen, txt, SX(s, x), py, vfs, h | (below ? RND_SCHEM_TOP : RND_SCHEM_BOTTOM),
                               SC_VALUE, vb);
        }
    }
    if (v) {
        box[0] = fmin(box[0], vb[0]);
        box[1] = fmin(box[1], vb[1]);
        box[2] = fmax(box[2], vb[2]);
        box[3] = fmax(box[3], vb[3]);
    }
    if (s->nlab < SC_MAX_LABELS) {
        sc_label *l = &s->lab[s->nlab++];
        snprintf(l->sym, sizeof l->sym, "%s", sym);
        memcpy(l->box, box, sizeof l->box);
    }
}

/* A zig-zag spring from x0 to x1 at height y (design units): straight leads
 * of a sixth of the length at each end, n half-waves of amplitude amp. */
static void sc_spring(rnd_schem *s, double x0, double x1, double y, double amp, int n)
{
    double q[2 * 40];
    size_t m = 0;
    double lead = (x1 - x0) / 6.0, a = x0 + lead, b = x1 - lead;
    q[m++] = SX(s, x0);
    q[m++] = SY(s, y);
    q[m++] = SX(s, a);
    q[m++] = SY(s, y);
    for (int i = 0; i < n; i++) {
        q[m++] = SX(s, a + (b - a) * (i + 0.5) / n);
        q[m++] = SY(s, y + (i % 2 ? amp : -amp));
    }
    q[m++] = SX(s, b);
    q[m++] = SY(s, y);
    q[m++] = SX(s, x1);
    q[m++] = SY(s, y);
    rnd_schem_pen_polyline(s->pen, q, m / 2, 0, s->lw, SC_INK);
}

/* A dashpot from x0 to x1 at y: a cylinder (open toward x1) of half height
 * hh with fluid in it, and a piston on a rod from x1.  flip: the cylinder
 * at x1's end instead. */
static void sc_dashpot(rnd_schem *s, double x0, double x1, double y, double hh, int flip)
{
    double L = x1 - x0, c0 = x0 + 0.22 * L, c1 = x0 + 0.62 * L, pis = x0 + 0.50 * L;
    if (flip) {
        c0 = x1 - 0.22 * L;
        c1 = x1 - 0.62 * L;
        pis = x1 - 0.50 * L;
    }
    double lo = fmin(c0, c1), hi = fmax(c0, c1);
    const double fl[8] = {SX(s, lo), SY(s, y - hh), SX(s, hi), SY(s, y - hh),
                          SX(s, hi), SY(s, y + hh), SX(s, lo), SY(s, y + hh)};
    rnd_schem_pen_fill(s->pen, fl, 4, SC_FLUID);
    const double cup[8] = {SX(s, c1), SY(s, y - hh), SX(s, c0), SY(s, y - hh),
                           SX(s, c0), SY(s, y + hh), SX(s, c1), SY(s, y + hh)};
    rnd_schem_pen_polyline(s->pen, cup, 4, 0, s->lw, SC_INK);
    sc_line(s, flip ? x1 : x0, y, c0, y, s->lw);
    sc_line(s, pis, y - 0.72 * hh, pis, y + 0.72 * hh, s->lw * 1.6);
    sc_line(s, pis, y, flip ? x0 : x1, y, s->lw);
}

/* A fixed origin: a wall at x from y0 to y1, hatched on the side dir
 * (-1 left, +1 right). */
static void sc_wall(rnd_schem *s, double x, double y0, double y1, int dir)
{
    sc_line(s, x, y0, x, y1, s->lw * 1.4);
    for (double y = y0 + 6; y <= y1 + 1e-9; y += 14)
        sc_line(s, x, y, x + dir * 13, y - 13, s->thin);
}

/* A dimension line from x0 to x1 at y with extension lines up to yref0
 * (at x0) and yref1 (at x1), and the label below. */
static void sc_dimension(rnd_schem *s, double x0, double x1, double y, double yref0, double yref1,
                         const char *sym)
{
    sc_line(s, x0, yref0, x0, y + 10, s->thin);
    sc_line(s, x1, yref1, x1, y + 10, s->thin);
    sc_line(s, x0, y, x1, y, s->thin);
    double al = 16.0 * s->s;
    rnd_schem_pen_arrowhead(s->pen, SX(s, x0), SY(s, y), -1, 0, al, SC_INK);
    rnd_schem_pen_arrowhead(s->pen, SX(s, x1), SY(s, y), 1, 0, al, SC_INK);
    sc_label_at(s, sym, 0.5 * (x0 + x1), y + 10, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, y + 10);
}

/* One muscle and its tendon, from the origin wall to the top of the globe:
 * dir -1 for the agonist (left of the globe), +1 for the antagonist. */
static void sc_muscle(rnd_schem *s, int dir, double gx, double top)
{
    const char *n = dir < 0 ? "1" : "2";
    char sym[24];
    /* x positions measured from the globe's centre outward */
#define MX(d) (gx + dir * (d))
    const double wall = 715, rail_o = 680, rail_i = 360, mass_o = 335, mass_i = 265;
    const double yb[3] = {top - 118, top, top + 100}; /* CE, K_pe, B_pm */
    sc_wall(s, MX(wall), yb[0] - 70, yb[2] + 40, dir);
    sc_line(s, MX(wall), top, MX(rail_o), top, s->lw);
    /* the rails the three parallel elements hang between */
    sc_line(s, MX(rail_o), yb[0], MX(rail_o), yb[2], s->lw);
    sc_line(s, MX(rail_i), yb[0], MX(rail_i), yb[2], s->lw);
    sc_line(s, MX(rail_i), top, MX(mass_o), top, s->lw);

    /* contractile element: a box with the force-length and force-velocity
     * blocks, multiplied (with a F_max) into F_act */
    double c0 = MX(rail_o - 16), c1 = MX(rail_i + 16);
    double lo = fmin(c0, c1), hi = fmax(c0, c1);
    sc_line(s, MX(rail_o), yb[0], c0, yb[0], s->lw);
    sc_line(s, c1, yb[0], MX(rail_i), yb[0], s->lw);
    sc_rect(s, lo, yb[0] - 46, hi, yb[0] + 46, SC_CE_FILL, s->lw);
    double bw = 112, gap = (hi - lo - 2 * bw) / 3.0;
    const char *blk[2] = {"F_l(l_m)", "F_v(v)"};
    for (int k = 0; k < 2; k++) {
        /* the force-length block nearer the origin, on both sides */
        int slot = dir < 0 ? k : 1 - k;
        double b0 = lo + gap + slot * (bw + gap);
        sc_rect(s, b0, yb[0] - 27, b0 + bw, yb[0] + 27, SC_BLOCK_FILL, s->thin);
        rnd_schem_pen_text(s->pen, blk[k], SX(s, b0 + 0.5 * bw), SY(s, yb[0]), 24.0 * s->s,
                           RND_SCHEM_CENTER | RND_SCHEM_MIDDLE | RND_SCHEM_MATH, SC_INK, NULL);
    }
    rnd_schem_pen_text(s->pen, "×", SX(s, 0.5 * (lo + hi)), SY(s, yb[0]), 26.0 * s->s,
                       RND_SCHEM_CENTER | RND_SCHEM_MIDDLE, SC_INK, NULL);
    snprintf(sym, sizeof sym, "F_act%s", n);
    sc_label_at(s, sym, 0.5 * (lo + hi), yb[0] - 50, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, "F_max", yb[0] - 50);

    /* passive elasticity and viscosity */
    sc_spring(s, MX(rail_o), MX(rail_i), yb[1], 16, 10);
    sc_label_at(s, "K_pe", 0.5 * (MX(rail_o) + MX(rail_i)), yb[1] - 24, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, NULL,
                yb[1] + 22);
    sc_dashpot(s, fmin(MX(rail_o), MX(rail_i)), fmax(MX(rail_o), MX(rail_i)), yb[2], 22, dir > 0);
    sc_label_at(s, "B_pm", 0.5 * (MX(rail_o) + MX(rail_i)), yb[2] + 30, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL,
                yb[2] + 30);

    /* the muscle mass, then the series tendon to the globe */
    sc_rect(s, fmin(MX(mass_o), MX(mass_i)), top - 36, fmax(MX(mass_o), MX(mass_i)), top + 36, SC_MASS_FILL,
            s->lw);
    rnd_schem_pen_text(s->pen, "M", SX(s, MX(0.5 * (mass_o + mass_i))), SY(s, top), 30.0 * s->s,
                       RND_SCHEM_CENTER | RND_SCHEM_MIDDLE | RND_SCHEM_MATH, 0xFFFFFFu, NULL);
    const rnd_schem_value *mv = sc_value(s, "M");
    if (mv) {
        char txt[200];
        snprintf(txt, sizeof txt, "%s %s", mv->value, mv->unit);
        /* above the block: the extension line of l_m runs down from it */
        rnd_schem_pen_text(s->pen, txt, SX(s, MX(0.5 * (mass_o + mass_i))), SY(s, top - 42), 21.0 * s->s,
                           RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, SC_VALUE, NULL);
    }
    sc_spring(s, MX(mass_i), MX(0), top, 14, 8);
    sc_label_at(s, "K_t", MX(0.5 * (mass_i + 60)), top - 26, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, NULL, top + 22);

    /* the tendon force on the globe, pulling toward the muscle */
    double fa0 = MX(30), fa1 = MX(120);
    rnd_schem_pen_line(s->pen, SX(s, fa0), SY(s, top - 66), SX(s, fa1), SY(s, top - 66), s->lw * 1.3, SC_FORCE);
    rnd_schem_pen_arrowhead(s->pen, SX(s, fa1 + dir * 6), SY(s, top - 66), dir, 0, 20.0 * s->s, SC_FORCE);
    snprintf(sym, sizeof sym, "F_t%s", n);
    sc_label_at(s, sym, 0.5 * (fa0 + fa1), top - 76, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, NULL, top - 76);

    /* the muscle length, from the origin to the mass */
    snprintf(sym, sizeof sym, "l_m%s", n);
    double wy = yb[2] + 40, my = top + 36;
    if (dir < 0)
        sc_dimension(s, MX(wall), MX(mass_o), yb[2] + 120, wy, my, sym);
    else
        sc_dimension(s, MX(mass_o), MX(wall), yb[2] + 120, my, wy, sym);

    /* side heading */
    rnd_schem_pen_text(s->pen, dir < 0 ? "agonist (muscle 1)" : "antagonist (muscle 2)",
                       SX(s, MX(0.5 * (wall + mass_i))), SY(s, yb[0] - 150), 27.0 * s->s,
                       RND_SCHEM_CENTER | RND_SCHEM_BOTTOM | RND_SCHEM_BOLD, SC_INK, NULL);
#undef MX
}

static void sc_globe(rnd_schem *s, double gx, double gy, double R)
{
    rnd_schem_pen *p = s->pen;
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, gy), s->s * R, 0, SC_GLOBE_FILL);
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, gy), s->s * R, s->lw * 1.3, SC_INK);
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, gy), 4.5 * s->s, 0, SC_INK);
    /* the tendons' insertion at the top, where both forces act */
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, gy - R), 6.0 * s->s, 0, SC_INK);
    sc_label_at(s, "J_g", gx, gy + 14, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, gy + 14);

    /* θ: counter-clockwise on the page (the agonist pulls the top left),
     * an arc inside the rim from the upper right over the top */
    const int na = 40;
    double q[2 * 41], ra = R - 30, a0 = -20.0, a1 = -160.0; /* degrees, y down: negative is up */
    for (int i = 0; i <= na; i++) {
        double a = (a0 + (a1 - a0) * i / na) * M_PI / 180.0;
        q[2 * i] = SX(s, gx + ra * cos(a));
        q[2 * i + 1] = SY(s, gy + ra * sin(a));
    }
    rnd_schem_pen_polyline(p, q, (size_t)na + 1, 0, s->thin * 1.3, SC_INK);
    double ae = a1 * M_PI / 180.0;
    /* tangent of the arc at its end, in the direction of travel */
    rnd_schem_pen_arrowhead(p, SX(s, gx + ra * cos(ae)), SY(s, gy + ra * sin(ae)), -sin(ae), cos(ae), 18.0 * s->s,
                            SC_INK);
    sc_label_at(s, "θ", gx, gy - ra + 12, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, gy - ra + 12);

    /* the orbit's elasticity and viscosity on the rim at the bottom */
    double by = gy + R;
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, by), 6.0 * s->s, 0, SC_INK);
    sc_spring(s, gx - 240, gx, by, 14, 8);
    sc_wall(s, gx - 240, by - 36, by + 36, -1);
    sc_label_at(s, "K_g", gx - 120, by + 26, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, by + 26);
    sc_dashpot(s, gx, gx + 240, by, 20, 1);
    sc_wall(s, gx + 240, by - 36, by + 36, 1);
    sc_label_at(s, "B_g", gx + 120, by + 30, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, by + 30);
}

/* Values no element carries, in one line under the drawing. */
static void sc_other_values(rnd_schem *s, double y)
{
    static const char *const known[] = {"J_g", "B_g", "K_g", "K_pe", "B_pm", "K_t", "M", "F_max"};
    char line[1024];
    size_t k = 0;
    line[0] = '\0';
    for (size_t i = 0; i < s->in->n_values; i++) {
        const rnd_schem_value *v = &s->in->values[i];
        int is_known = 0;
        for (size_t j = 0; j < sizeof known / sizeof known[0]; j++)
            is_known |= !strcmp(v->symbol, known[j]);
        if (is_known || k + 8 >= sizeof line)
            continue;
        int m = snprintf(line + k, sizeof line - k, "%s%s = %s%s%s", k ? "    " : "", v->symbol, v->value,
                         v->unit[0] ? " " : "", v->unit);
        if (m < 0 || (size_t)m >= sizeof line - k)
            break;
        k += (size_t)m;
    }
    if (k)
        rnd_schem_pen_text(s->pen, line, SX(s, 800), SY(s, y), 22.0 * s->s, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM,
                           SC_VALUE, NULL);
}

int rnd_schem_render(rnd_schem *s, const rnd_schem_in *in, rnd_canvas *out)
{
    if (!s)
        return RND_EINVAL;
    s->valid = 0;
    s->nlab = 0;
    s->errmsg[0] = '\0';
    if (!in || !out) {
        snprintf(s->errmsg, sizeof s->errmsg, "rnd_schem_render: NULL %s", in ? "canvas" : "input");
        return RND_EINVAL;
    }
    if (in->w < 200 || in->h < 200 || in->w > 16384 || in->h > 16384) {
        snprintf(s->errmsg, sizeof s->errmsg, "size %dx%d: w and h must be 200..16384", in->w, in->h);
        return RND_EINVAL;
    }
    if (in->samples != 0 && in->samples != 2 && in->samples != 4 && in->samples != 8) {
        snprintf(s->errmsg, sizeof s->errmsg, "samples %d: accepted 0, 2, 4, 8", in->samples);
        return RND_EINVAL;
    }
    if (in->n_values && !in->values) {
        snprintf(s->errmsg, sizeof s->errmsg, "values: NULL with n_values %zu", in->n_values);
        return RND_EINVAL;
    }
    for (size_t i = 0; i < in->n_values; i++)
        if (!in->values[i].symbol || !in->values[i].value || !in->values[i].unit) {
            snprintf(s->errmsg, sizeof s->errmsg, "values[%zu]: NULL symbol, value or unit", i);
            return RND_EINVAL;
        }
    /* the GL target first: a size GL refuses fails before any allocation */
    rnd_gl_target tg = {0, in->samples};
    int rc = rnd_gl_begin_target(s->gl, in->w, in->h, &tg);
    if (rc) {
        snprintf(s->errmsg, sizeof s->errmsg, "rnd_gl_begin_target(%dx%d): %s", in->w, in->h,
                 rnd_gl_errmsg(s->gl));
        return rc;
    }
    if ((rc = rnd_canvas_alloc(out, in->w, in->h)) != RND_OK) {
        snprintf(s->errmsg, sizeof s->errmsg, "rnd_canvas_alloc(%dx%d): %s", in->w, in->h, rnd_strerror(rc));
        return rc;
    }
    s->in = in;
    /* the design, scaled to fit and centred, under the title */
    double title_h = in->title && in->title[0] ? 60.0 : 0.0;
    s->s = fmin(in->w / 1600.0, in->h / (SC_DESIGN_H + title_h));
    s->ox = 0.5 * (in->w - 1600.0 * s->s);
    s->oy = 0.5 * (in->h - (SC_DESIGN_H + title_h) * s->s) + title_h * s->s;
    s->lw = fmax(1.0, 2.6 * s->s);
    s->thin = fmax(0.8, 1.5 * s->s);

    rnd_schem_pen_begin(s->pen);
    const double gx = 800, gy = 455, R = 125;
    sc_globe(s, gx, gy, R);
    sc_muscle(s, -1, gx, gy - R);
    sc_muscle(s, +1, gx, gy - R);
    sc_other_values(s, SC_DESIGN_H - 8);
    if (title_h > 0)
        rnd_schem_pen_text(s->pen, in->title, SX(s, 800), SY(s, -title_h + 12), 32.0 * s->s,
                           RND_SCHEM_CENTER | RND_SCHEM_TOP | RND_SCHEM_BOLD, SC_INK, NULL);
    const rnd_glapi *a = rnd_gl_api(s->gl);
    a->ClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    a->Clear(GL_COLOR_BUFFER_BIT);
    rc = rnd_schem_pen_flush(s->pen, in->w, in->h);
    if (rc) {
        snprintf(s->errmsg, sizeof s->errmsg, "%s", rnd_schem_pen_errmsg(s->pen));
        return rc;
    }
    if ((rc = rnd_gl_read(s->gl, out)) != RND_OK) {
        snprintf(s->errmsg, sizeof s->errmsg, "rnd_gl_read: %s", rnd_gl_errmsg(s->gl));
        return rc;
    }
    s->gx = SX(s, gx);
    s->gy = SY(s, gy);
    s->gr = s->s * R;
    s->valid = 1;
    return RND_OK;
}

int rnd_schem_globe(const rnd_schem *s, double *cx, double *cy, double *r)
{
    if (!s || !s->valid)
        return RND_EINVAL;
    if (cx)
        *cx = s->gx;
    if (cy)
        *cy = s->gy;
    if (r)
        *r = s->gr;
    return RND_OK;
}

int rnd_schem_label_box(const rnd_schem *s, const char *symbol, int nth, double box[4])
{
    if (!s || !s->valid || !symbol || !box)
        return RND_EINVAL;
    for (int i = 0; i < s->nlab; i++)
        if (!strcmp(s->lab[i].sym, symbol) && nth-- == 0) {
            memcpy(box, s->lab[i].box, 4 * sizeof *box);
            return RND_OK;
        }
    return RND_EINVAL;
}
