/* plot_text.c - text on a figure: measuring, fitting with an ellipsis and
 * drawing strings through text.h's layout into glyph quads; the panel
 * title and the "no data" note. */
#include "plot.h"

#include <stdio.h>
#include <string.h>

#include "plot_impl.h"

double pl_text_h(rnd_ctx *c, double size)
{
    rnd_text_metrics m;
    if (rnd_text_measure(c->font, RND_FACE_REGULAR, size, "", &m) != RND_OK)
        return size * 1.2;
    return m.ascent + m.descent;
}

double pl_text_w(rnd_ctx *c, int face, double size, const char *s)
{
    rnd_text_metrics m;
    int rc = rnd_text_measure(c->font, face, size, s, &m);
    if (rc) {
        if (!c->rc)
            c->rc = rc;
        return 0.0;
    }
    return m.width;
}

/* s cut with an ellipsis to fit maxw pixels, into buf. */
const char *pl_text_fit(rnd_ctx *c, int face, double size, const char *s, double maxw, char *buf,
                        size_t len)
{
    if (pl_text_w(c, face, size, s) <= maxw)
        return s;
    size_t n = strlen(s);
    if (n + 4 > len)
        n = len - 4;
    while (n > 0) {
        /* back to the previous UTF-8 character boundary */
        do
            n--;
        while (n > 0 && ((unsigned char)s[n] & 0xc0) == 0x80);
        memcpy(buf, s, n);
        memcpy(buf + n, "…", 4);
        if (pl_text_w(c, face, size, buf) <= maxw)
            return buf;
    }
    snprintf(buf, len, "…");
    return buf;
}

/* Draw text; returns its ink box in box (may be NULL). */
void pl_draw_text(rnd_ctx *c, int face, double size, const char *s, double x, double y, int rot,
                  rnd_color col, int *box)
{
    pl_textcb t = {c, pl_col(col, 1.0), {1 << 30, 1 << 30, -(1 << 30), -(1 << 30)}};
    if (c->rc)
        return;
    int rc = rnd_text_layout(c->font, face, size, s, x, y, rot, pl_geo_glyph, &t);
    if (rc && !c->rc) {
        c->rc = rc;
        pl_ctx_fail(c, "rnd_text_layout(\"%.40s\"): %s", s, rnd_strerror(rc));
    }
    if (box) {
        if (t.box[0] > t.box[2]) {
            memset(box, 0, 4 * sizeof *box);
        } else {
            memcpy(box, t.box, sizeof t.box);
        }
    }
}

void pl_panel_texts(rnd_ctx *c, const pl_style *st, pl_panel *pp)
{
    const rnd_panel *p = pp->p;
    char buf[512];
    double pw = pp->x1 - pp->x0, ph = pp->y1 - pp->y0;
    if (p->title) {
        rnd_text_metrics tm = {0};
        rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_title, "", &tm);
        const char *t = pl_text_fit(c, RND_FACE_REGULAR, st->fs_title, p->title, pp->cx1 - pp->cx0 - 2 * st->pad_out,
                                    buf, sizeof buf);
        double w = pl_text_w(c, RND_FACE_REGULAR, st->fs_title, t);
        double x = pp->x0 + 0.5 * (pw - w);
        /* centred on the plot, but kept inside the cell */
        if (x + w > pp->cx1 - st->pad_out)
            x = pp->cx1 - st->pad_out - w;
        if (x < pp->cx0 + st->pad_out)
            x = pp->cx0 + st->pad_out;
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_title, t, x, pp->cy0 + st->pad_out + tm.ascent, 0, PL_COL_TEXT,
                     pp->out.title);
    }
    if (!pp->has_data) {
        rnd_text_metrics nm = {0};
        rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_note, "no data", &nm);
        double nx = pp->x0 + 0.5 * (pw - nm.width), ny = pp->y0 + 0.5 * (ph + nm.ink_top);
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_note, "no data", nx, ny, 0, PL_COL_NOTE, NULL);
        /* the legend should not hide the note either */
        pl_ink_push(c, 0, nx, ny - 0.5 * nm.ink_top, nx + nm.width, ny - 0.5 * nm.ink_top);
        pl_ink_push(c, 0, nx, ny - nm.ink_top, nx + nm.width, ny);
    }
}
