/* figure.h - the renderer in one include, for code that makes figures.
 *
 * How to use (the full manual is the top of plot.h):
 *
 *     #include "figure.h"
 *
 *     rnd_ctx *ctx;                       // one per process, reused
 *     char why[256];
 *     if (rnd_ctx_new(&ctx, why, sizeof why) < 0) { log(why); ... }
 *
 *     rnd_fig *fig = rnd_fig_new(2, 2);   // 2 x 2 panels, 1600 x 1200
 *     rnd_panel *p = rnd_fig_panel(fig, 0, 0);
 *     rnd_panel_set_title(p, "Position");
 *     rnd_panel_set_xlabel(p, "time (s)");
 *     rnd_panel_set_ylabel(p, "θ (°)");
 *     rnd_panel_line(p, &rows[0].t, &rows[0].theta, n, NCOL, "model");
 *     ...
 *     rnd_png_meta meta = {.title = "...", .study = "saccades"};
 *     int rc = rnd_fig_write_png(ctx, fig, "out/x/fig.png", &meta);
 *     if (rc < 0) log(rnd_strerror(rc), rnd_ctx_errmsg(ctx));
 *     rnd_fig_free(fig);                  // keep the data alive until here
 *     ...
 *     rnd_ctx_free(ctx);
 *
 * Layers, each behind its own header:
 *   canvas.h  the RGB canvas (top row first) and the error codes;
 *   plot.h    figures, panels, series, rendering (rnd_fig_*, rnd_panel_*);
 *   png.h     PNG writing and reading (libpng);
 *   text.h    FreeType text and the glyph atlas (used by plot.c);
 *   gl.h      the off-screen GL context (OSMesa today, in gl_osmesa.c). */
#ifndef RND_FIGURE_H
#define RND_FIGURE_H

#include "canvas.h"
#include "plot.h"
#include "png.h"

#endif
