/* text.h - FreeType text for the figures: measure, lay out, glyph atlas.
 *
 * DejaVu Sans, regular and bold, anti-aliased with FreeType's light hinting
 * (vertical only, so stems stay where the outline puts them and glyphs may
 * sit on quarter-pixel positions along the line: even spacing at small
 * sizes).  Text is UTF-8 (degree, theta, superscript two, micro, minus
 * sign...); a byte that is not valid UTF-8 shows as U+FFFD and a character
 * the font lacks as its .notdef box, never as an error.
 *
 * Glyph bitmaps are rasterised once, on first use, into an 8-bit coverage
 * atlas kept in memory and mirrored in a GL texture (GL_R8); drawing code
 * lays text out into quads (rnd_text_layout), uploads what is new
 * (rnd_font_sync) and samples the texture with GL_NEAREST at the texel
 * coordinates given: quads are whole-pixel aligned, so glyphs are copied,
 * not resampled, and stay crisp, also rotated by 90 degrees.
 *
 * Sizes are pixel sizes (the em height); fractional sizes allowed. */
#ifndef RND_TEXT_H
#define RND_TEXT_H

#include <stddef.h>

#include "canvas.h"
#include "gl.h"

typedef struct rnd_font rnd_font;

enum { RND_FACE_REGULAR = 0, RND_FACE_BOLD = 1, RND_FACE_COUNT };

/* Open the faces (NULL paths: DejaVu Sans and DejaVu Sans Bold under
 * /usr/share/fonts/truetype/dejavu/) and store a new font in *out.  A bold
 * face that cannot be opened falls back to the regular one.  Owner: the
 * caller; free with rnd_font_free.  Errors: RND_EINVAL, RND_ENOMEM,
 * RND_EFONT (FreeType cannot open the regular face). */
int rnd_font_new(const char *regular_path, const char *bold_path, rnd_font **out);

/* Free the font and its memory.  Accepts NULL.  The GL texture is not
 * touched: call rnd_font_release_gl first while the context is current, or
 * let the texture die with its context. */
void rnd_font_free(rnd_font *f);

/* Delete the atlas texture (if any) in the current context. */
void rnd_font_release_gl(rnd_font *f, const rnd_glapi *gl);

/* Start of a figure: an atlas that is more than three quarters full is
 * emptied here, between figures, when no laid-out quad refers to it. */
void rnd_font_frame_begin(rnd_font *f);

typedef struct rnd_text_metrics {
    double width;      /* advance of the whole string, pixels */
    double ascent;     /* face ascender above the baseline, pixels (> 0) */
    double descent;    /* face descender below the baseline, pixels (> 0) */
    double ink_top;    /* highest ink above the baseline of this string */
    double ink_bottom; /* lowest ink below the baseline (>= 0 when none) */
} rnd_text_metrics;

/* Measure utf8 at size px in face.  The empty string has width 0 and the
 * face's ascent/descent.  Errors: RND_EINVAL, RND_ENOMEM, RND_EFONT. */
int rnd_text_measure(rnd_font *f, int face, double size, const char *utf8, rnd_text_metrics *m);

/* One glyph as a quad: corners in order (top-left, top-right,
 * bottom-right, bottom-left of the glyph's own bitmap), x, y in canvas
 * pixels (y down) and u, v in atlas texels (not normalised: the atlas may
 * grow while a figure is laid out, so normalise in the shader). */
typedef struct rnd_glyph_quad {
    float x[4], y[4];
    float u[4], v[4];
} rnd_glyph_quad;

/* Receives each glyph quad; return 0 to go on, non-zero to stop (the code
 * is returned by rnd_text_layout). */
typedef int (*rnd_glyph_fn)(void *user, const rnd_glyph_quad *q);

/* Lay out utf8 with its baseline origin at (x, y) in canvas pixels (the
 * origin is rounded to whole pixels).  rot90 = 0: left to right; rot90 = 1:
 * rotated 90 degrees counter-clockwise, reading bottom to top (y-axis
 * labels), so the string runs from (x, y) up to (x, y - width).  Glyphs
 * without ink (spaces) produce no quad.  Errors: RND_EINVAL, RND_ENOMEM
 * (atlas at its 1024 x 4096 limit), RND_EFONT, or what fn returned. */
int rnd_text_layout(rnd_font *f, int face, double size, const char *utf8, double x, double y,
                    int rot90, rnd_glyph_fn fn, void *user);

/* Make the GL texture (current context) hold every glyph laid out so far:
 * created on first use, resized when the atlas grew, otherwise only the
 * rows that changed are uploaded.  *tex gets the texture name.  Errors:
 * RND_EGL (glGetError after the upload). */
int rnd_font_sync(rnd_font *f, const rnd_glapi *gl, unsigned *tex);

#endif
