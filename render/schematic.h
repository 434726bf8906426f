/* schematic.h - 2-D vector drawing with math labels, and figure 2.2.
 *
 * Two layers in one header:
 *
 *   the pen (rnd_schem_pen_*): anti-aliased strokes, discs, filled convex
 *   polygons and text with subscripts, batched in canvas pixels and drawn
 *   with one GL program into whatever target is bound.  Figure 2.2 is drawn
 *   with it, and so are figure 2.1's labels and colour bar (eye3d.h);
 *
 *   the schematic (rnd_schem_render): figure 2.2 of the thesis, "The eye
 *   plant model", as a mechanical diagram.
 *
 * Figure 2.2 as drawn here: the globe in the middle (a circle, its inertia
 * J_g written in it, the rotation θ as a curved arrow, positive toward the
 * agonist: counter-clockwise on the page, since the agonist pulls the top of
 * the globe to the left); the agonist (muscle 1) on the left and the
 * antagonist (muscle 2) on the right, mirror images: from a fixed origin
 * (hatched wall, the annulus of Zinn) the three parallel elements of the
 * muscle, the contractile element (a box holding the force-length block
 * F_l(l_m) and the force-velocity block F_v(v), whose product with a F_max
 * is F_act), the passive elasticity K_pe (zig-zag spring) and the passive
 * viscosity B_pm (dashpot); then the muscle mass M (a block), then the
 * series tendon K_t (spring) to the top of the globe, where the tendon
 * force F_t1 (F_t2) pulls; the muscle lengths l_m1, l_m2 as dimension lines
 * from the origin to the mass.  The orbit's elasticity K_g and viscosity
 * B_g act on the globe's rim at the bottom (linear equivalents of the
 * rotational elements, as the thesis's equation 2.5 writes them), to the
 * left and right.  Nothing is to scale: it is a diagram of the equations
 * (2.1)-(2.3), (2.14) and (4.1)-(4.9).
 *
 * Label markup (pen and schematic): UTF-8 text where '_' starts a
 * subscript, of the next run of ASCII letters and digits ("K_pe", "F_t1")
 * or of a braced group ("x_{max}"); "__" is a literal underscore.
 * Subscripts are drawn at 0.68 of the size, 0.24 of the size below the
 * baseline.  RND_SCHEM_MATH sets the whole label in DejaVu Sans Oblique
 * (the italic of mathematical variables; upright DejaVu Sans when the
 * oblique face is missing).
 *
 * Coordinates: canvas pixels, x right, y DOWN, (0, 0) the top-left corner
 * of the top-left pixel; pixel (i, j) covers [i, i+1) x [j, j+1).  The
 * canvas is the renderer's (canvas.h: RGB, top row first). */
#ifndef RND_SCHEMATIC_H
#define RND_SCHEMATIC_H

#include <stddef.h>

#include "canvas.h"
#include "gl.h"
#include "plot.h" /* rnd_color */

/* ---- the pen ------------------------------------------------------------------ */

typedef struct rnd_schem_pen rnd_schem_pen;

/* Text anchor and style flags for rnd_schem_pen_text: one horizontal, one
 * vertical anchor, optionally MATH.  MIDDLE centres the height of a capital
 * (the ink of "H") on y, which centres labels on lines and boxes. */
enum {
    RND_SCHEM_LEFT = 0,
    RND_SCHEM_CENTER = 1,
    RND_SCHEM_RIGHT = 2,
    RND_SCHEM_BASELINE = 0,
    RND_SCHEM_MIDDLE = 4,
    RND_SCHEM_TOP = 8,     /* the face's ascent at y */
    RND_SCHEM_BOTTOM = 12, /* the face's descent (and subscripts) at y */
    RND_SCHEM_MATH = 16,
    RND_SCHEM_BOLD = 32
};

/* A pen drawing through gl (borrowed: it must outlive the pen), with fonts
 * of its own (DejaVu Sans, Bold and Oblique).  Owner: the caller;
 * rnd_schem_pen_free.  Errors: RND_EINVAL, RND_ENOMEM, RND_EFONT, RND_EGL
 * (shader), with the failed call in errmsg when errmsg is not NULL. */
int rnd_schem_pen_new(rnd_gl *gl, rnd_schem_pen **out, char *errmsg, size_t errlen);

/* Deletes the pen's GL objects (making gl current) and frees it.  Accepts
 * NULL. */
void rnd_schem_pen_free(rnd_schem_pen *p);

/* Start a new batch (a new figure): forgets what was queued and any error
 * recorded while queueing. */
void rnd_schem_pen_begin(rnd_schem_pen *p);

/* Queue drawing.  Errors are sticky, as in plot.h: a call that fails (out
 * of memory, a font error, NaN coordinates) records its code and the
 * following calls do nothing until rnd_schem_pen_flush returns it.
 * Widths are in pixels (0.25 .. 200).  Strokes have round caps and joins;
 * their coverage is computed per pixel from the distance to the segment, so
 * they are anti-aliased with or without multisampling. */
void rnd_schem_pen_line(rnd_schem_pen *p, double x0, double y0, double x1, double y1, double width,
                        rnd_color col);
/* n >= 2 points xy[2 i], xy[2 i + 1]; closed: also from the last to the first. */
void rnd_schem_pen_polyline(rnd_schem_pen *p, const double *xy, size_t n, int closed, double width,
                            rnd_color col);
/* A filled convex polygon (n >= 3, either winding), hard-edged: stroke its
 * outline too when its edges should be smooth. */
void rnd_schem_pen_fill(rnd_schem_pen *p, const double *xy, size_t n, rnd_color col);
/* A disc of radius r (outline_w 0), or a circle of that radius stroked
 * outline_w wide (outline_w > 0), anti-aliased. */
void rnd_schem_pen_disc(rnd_schem_pen *p, double x, double y, double r, double outline_w, rnd_color col);
/* An arrowhead, a filled triangle whose tip is at (x, y), pointing along
 * (dx, dy) (any length), len long and len * 0.8 wide. */
void rnd_schem_pen_arrowhead(rnd_schem_pen *p, double x, double y, double dx, double dy, double len,
                             rnd_color col);

/* Queue the label markup (see the top) at size px (the em height of the
 * main text) anchored at (x, y) by flags.  box, when not NULL, receives the
 * label's extent {x0, y0, x1, y1} (advance width by ascent/descent, in
 * pixels), also when nothing was drawn.  Returns 0 or the error (also
 * recorded). */
int rnd_schem_pen_text(rnd_schem_pen *p, const char *markup, double x, double y, double size, int flags,
                       rnd_color col, double box[4]);

/* The extent rnd_schem_pen_text would give at (0, 0) with the same flags,
 * without drawing.  Errors: RND_EINVAL, RND_ENOMEM, RND_EFONT. */
int rnd_schem_pen_measure(rnd_schem_pen *p, const char *markup, double size, int flags, double box[4]);

/* Fold what is queued into bands of rows (bands.h): the box of every
 * queued triangle, grown by margin, into xr's nb bands of band rows.
 * Every pixel the next flush can touch lies inside (the strokes' quads
 * include their anti-aliasing fringe).  Returns RND_OK or RND_EINVAL. */
int rnd_schem_pen_bands(const rnd_schem_pen *p, int band, int nb, double margin, double *xr);

/* Draw the batch into the target bound now (rnd_gl_begin[_target] of the
 * pen's gl, w x h: canvas pixels map 1:1 to its rows, gl.h), over what is
 * there (source-over blending, no depth test), then empty it.  Returns the
 * first error recorded since rnd_schem_pen_begin, or RND_EGL. */
int rnd_schem_pen_flush(rnd_schem_pen *p, int w, int h);

/* The last failure in words ("" when none). */
const char *rnd_schem_pen_errmsg(const rnd_schem_pen *p);

/* GL helpers the pen and eye3d.c share: compile vs and fs and link them
 * into *prog (current context), or RND_EGL with the compile/link log in
 * errmsg; and drain glGetError, RND_EGL naming step for the first error. */
int rnd_schem_gl_program(const rnd_glapi *gl, const char *vs, const char *fs, unsigned *prog, char *errmsg,
                         size_t errlen);
int rnd_schem_gl_check(const rnd_glapi *gl, const char *step, char *errmsg, size_t errlen);

/* ---- figure 2.2 ------------------------------------------------------------------ */

/* A parameter value printed beside its element: symbol in the label markup
 * of the drawing ("J_g", "B_g", "K_g", "K_pe", "B_pm", "K_t", "M", and
 * "F_max" for the contractile element), value and unit as the caller wants
 * them shown ("0.79", "gt/°").  A symbol no element carries ("r", "l_mp",
 * ...) is listed in a line under the drawing, in the order given. */
typedef struct rnd_schem_value {
    const char *symbol, *value, *unit;
} rnd_schem_value;

typedef struct rnd_schem_in {
    int w, h;          /* canvas size, 200..16384 (rnd_schem_defaults: 1600 x 720) */
    const char *title; /* bold, centred above; NULL or "": none */
    const rnd_schem_value *values; /* n_values entries, may be NULL; strings copied while drawing */
    size_t n_values;
    int samples; /* 0: no multisampling (the default: the strokes are
                  * anti-aliased without it), else 2, 4, 8 */
} rnd_schem_in;

/* Fill in the defaults: 1600 x 720, no title, no values, samples 0. */
void rnd_schem_defaults(rnd_schem_in *in);

typedef struct rnd_schem rnd_schem;

/* The schematic's drawer on gl (borrowed; owns a pen).  Owner: the caller;
 * rnd_schem_free (accepts NULL).  Errors as rnd_schem_pen_new. */
int rnd_schem_new(rnd_gl *gl, rnd_schem **out, char *errmsg, size_t errlen);
void rnd_schem_free(rnd_schem *s);

/* Draw figure 2.2 as in describes into out (allocated or resized with
 * rnd_canvas_alloc: zeroed or from rnd_canvas_alloc).  The drawing scales
 * with min(w / 1600, h / 720) (h / 780 with a title) and is centred.  Errors: RND_EINVAL (a size
 * out of range, a value entry with a NULL string, samples not 0/2/4/8:
 * rnd_schem_errmsg names the field), RND_ESIZE (larger than GL allows),
 * RND_ENOMEM, RND_EFONT, RND_EGL. */
int rnd_schem_render(rnd_schem *s, const rnd_schem_in *in, rnd_canvas *out);

/* Where the last render put things, for tests: the globe's centre and
 * radius in pixels, and the label boxes of each symbol drawn (the first
 * box of a symbol drawn twice is the agonist's).  RND_EINVAL when nothing
 * was rendered or the symbol was not drawn. */
int rnd_schem_globe(const rnd_schem *s, double *cx, double *cy, double *r);
int rnd_schem_label_box(const rnd_schem *s, const char *symbol, int nth, double box[4]);

const char *rnd_schem_errmsg(const rnd_schem *s);

#endif
