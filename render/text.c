/* text.c - FreeType glyphs, a shelf-packed coverage atlas and its texture. */
#include "text.h"

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_OUTLINE_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define TXT_DEFAULT_REGULAR "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#define TXT_DEFAULT_BOLD "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf"

#define TXT_ATLAS_W 1024
#define TXT_ATLAS_H0 256
#define TXT_ATLAS_HMAX 4096
#define TXT_PHASES 4 /* horizontal sub-pixel positions per pixel */

typedef struct txt_glyph {
    uint64_t key; /* 0: empty slot */
    int ax, ay;   /* atlas position of the bitmap */
    int w, h;     /* bitmap size (0 for no ink) */
    int left, top;
    double adv; /* linear advance, pixels */
} txt_glyph;

struct rnd_font {
    FT_Library lib;
    FT_Face face[RND_FACE_COUNT];
    int own_face[RND_FACE_COUNT]; /* bold may alias regular */
    FT_F26Dot6 cur_size[RND_FACE_COUNT];

    txt_glyph *tab; /* open addressing, power-of-two capacity */
    size_t cap, used;

    unsigned char *atlas; /* TXT_ATLAS_W x atlas_h coverage, row 0 first */
    int atlas_h;
    int shelf_x, shelf_y, shelf_h;
    int dirty_y0, dirty_y1; /* rows [y0, y1) changed since the last sync */
    int tex_h;              /* height of the GL texture (0: none yet) */
    unsigned tex;
};

/* ---- life ------------------------------------------------------------------ */

int rnd_font_new(const char *regular_path, const char *bold_path, rnd_font **out)
{
    if (!out)
        return RND_EINVAL;
    *out = NULL;
    int rc = RND_ENOMEM;
    rnd_font *f = calloc(1, sizeof *f);
    if (!f)
        return RND_ENOMEM;
    if (FT_Init_FreeType(&f->lib) != 0) {
        f->lib = NULL;
        rc = RND_EFONT;
        goto fail;
    }
    if (FT_New_Face(f->lib, regular_path ? regular_path : TXT_DEFAULT_REGULAR, 0,
                    &f->face[RND_FACE_REGULAR]) != 0) {
        f->face[RND_FACE_REGULAR] = NULL;
        rc = RND_EFONT;
        goto fail;
    }
    f->own_face[RND_FACE_REGULAR] = 1;
    /* a missing bold face is cosmetic: fall back to regular */
    if (FT_New_Face(f->lib, bold_path ? bold_path : TXT_DEFAULT_BOLD, 0, &f->face[RND_FACE_BOLD]) == 0) {
        f->own_face[RND_FACE_BOLD] = 1;
    } else {
        f->face[RND_FACE_BOLD] = f->face[RND_FACE_REGULAR];
    }
    f->cap = 1024;
    f->tab = calloc(f->cap, sizeof *f->tab);
    f->atlas_h = TXT_ATLAS_H0;
    f->atlas = calloc((size_t)TXT_ATLAS_W * (size_t)f->atlas_h, 1);
    if (!f->tab || !f->atlas)
        goto fail;
    f->dirty_y0 = f->atlas_h;
    f->dirty_y1 = 0;
    *out = f;
    return RND_OK;
fail:
    rnd_font_free(f);
    return rc;
}

void rnd_font_free(rnd_font *f)
{
    if (!f)
        return;
    for (int i = 0; i < RND_FACE_COUNT; i++)
        if (f->own_face[i])
            FT_Done_Face(f->face[i]);
    if (f->lib)
        FT_Done_FreeType(f->lib);
    free(f->tab);
    free(f->atlas);
    free(f);
}

void rnd_font_release_gl(rnd_font *f, const rnd_glapi *gl)
{
    if (!f || !gl || !f->tex)
        return;
    GLuint t = f->tex;
    gl->DeleteTextures(1, &t);
    f->tex = 0;
    f->tex_h = 0;
}

static void txt_atlas_reset(rnd_font *f)
{
    memset(f->tab, 0, f->cap * sizeof *f->tab);
    f->used = 0;
    f->shelf_x = f->shelf_y = f->shelf_h = 0;
    f->dirty_y0 = f->atlas_h;
    f->dirty_y1 = 0;
}

void rnd_font_frame_begin(rnd_font *f)
{
    if (f && f->atlas_h == TXT_ATLAS_HMAX && f->shelf_y > TXT_ATLAS_HMAX / 4 * 3)
        txt_atlas_reset(f);
}

/* ---- glyph cache ----------------------------------------------------------- */

static uint64_t txt_key(int face, FT_F26Dot6 size, FT_UInt gid, int phase)
{
    /* +1 keeps every key non-zero: 0 marks an empty slot */
    return ((uint64_t)(uint32_t)size << 32 | (uint64_t)(gid & 0xffffffu) << 8 |
            (uint64_t)face << 4 | (uint64_t)phase) + 1;
}

static size_t txt_hash(uint64_t k)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return (size_t)k;
}

static int txt_grow_table(rnd_font *f)
{
    size_t ncap = f->cap * 2;
    txt_glyph *nt = calloc(ncap, sizeof *nt);
    if (!nt)
        return RND_ENOMEM;
    for (size_t i = 0; i < f->cap; i++) {
        if (!f->tab[i].key)
            continue;
        size_t j = txt_hash(f->tab[i].key) & (ncap - 1);
        while (nt[j].key)
            j = (j + 1) & (ncap - 1);
        nt[j] = f->tab[i];
    }
    free(f->tab);
    f->tab = nt;
    f->cap = ncap;
    return RND_OK;
}

static int txt_set_size(rnd_font *f, int face, FT_F26Dot6 size)
{
    if (f->cur_size[face] == size)
        return RND_OK;
    /* bold may share the regular FT_Face: its size is the face's, not ours */
    if (FT_Set_Char_Size(f->face[face], 0, size, 72, 72) != 0)
        return RND_EFONT;
    for (int i = 0; i < RND_FACE_COUNT; i++)
        if (f->face[i] == f->face[face])
            f->cur_size[i] = size;
    return RND_OK;
}

/* Room for a w x h bitmap; grows the atlas downwards when needed. */
static int txt_place(rnd_font *f, int w, int h, int *x, int *y)
{
    if (w + 1 > TXT_ATLAS_W)
        return RND_EFONT; /* a glyph wider than the atlas: absurd size */
    if (f->shelf_x + w + 1 > TXT_ATLAS_W) {
        f->shelf_y += f->shelf_h;
        f->shelf_x = 0;
        f->shelf_h = 0;
    }
    while (f->shelf_y + h + 1 > f->atlas_h) {
        if (f->atlas_h >= TXT_ATLAS_HMAX)
            return RND_ENOMEM;
        int nh = f->atlas_h * 2;
        unsigned char *na = realloc(f->atlas, (size_t)TXT_ATLAS_W * (size_t)nh);
        if (!na)
            return RND_ENOMEM;
        memset(na + (size_t)TXT_ATLAS_W * (size_t)f->atlas_h, 0,
               (size_t)TXT_ATLAS_W * (size_t)(nh - f->atlas_h));
        f->atlas = na;
        f->atlas_h = nh;
    }
    *x = f->shelf_x;
    *y = f->shelf_y;
    f->shelf_x += w + 1; /* one empty texel between glyphs: no bleeding */
    if (h + 1 > f->shelf_h)
        f->shelf_h = h + 1;
    return RND_OK;
}

static int txt_glyph_get(rnd_font *f, int face, FT_F26Dot6 size, FT_UInt gid, int phase,
                         const txt_glyph **out)
{
    uint64_t key = txt_key(face, size, gid, phase);
    size_t i = txt_hash(key) & (f->cap - 1);
    while (f->tab[i].key) {
        if (f->tab[i].key == key) {
            *out = &f->tab[i];
            return RND_OK;
        }
        i = (i + 1) & (f->cap - 1);
    }
    int rc = txt_set_size(f, face, size);
    if (rc)
        return rc;
    FT_Face fc = f->face[face];
    if (FT_Load_Glyph(fc, gid, FT_LOAD_TARGET_LIGHT) != 0)
        return RND_EFONT;
    FT_GlyphSlot slot = fc->glyph;
    if (slot->format == FT_GLYPH_FORMAT_OUTLINE && phase)
        FT_Outline_Translate(&slot->outline, (FT_Pos)(phase * 64 / TXT_PHASES), 0);
    if (FT_Render_Glyph(slot, FT_RENDER_MODE_NORMAL) != 0)
        return RND_EFONT;
    FT_Bitmap *bm = &slot->bitmap;
    if (bm->pixel_mode != FT_PIXEL_MODE_GRAY && bm->rows && bm->width)
        return RND_EFONT;

    txt_glyph g = {0};
    g.key = key;
    g.w = (int)bm->width;
    g.h = (int)bm->rows;
    g.left = slot->bitmap_left;
    g.top = slot->bitmap_top;
    g.adv = (double)slot->linearHoriAdvance / 65536.0;
    if (g.w > 0 && g.h > 0) {
        if ((rc = txt_place(f, g.w, g.h, &g.ax, &g.ay)) != RND_OK)
            return rc;
        for (int r = 0; r < g.h; r++) {
            const unsigned char *src = bm->buffer + (ptrdiff_t)r * bm->pitch;
            memcpy(f->atlas + (size_t)(g.ay + r) * TXT_ATLAS_W + (size_t)g.ax, src, (size_t)g.w);
        }
        if (g.ay < f->dirty_y0)
            f->dirty_y0 = g.ay;
        if (g.ay + g.h > f->dirty_y1)
            f->dirty_y1 = g.ay + g.h;
    } else {
        g.w = g.h = 0;
    }

    /* keep the load factor under one half */
    if ((f->used + 1) * 2 > f->cap) {
        if ((rc = txt_grow_table(f)) != RND_OK)
            return rc;
    }
    i = txt_hash(key) & (f->cap - 1);
    while (f->tab[i].key)
        i = (i + 1) & (f->cap - 1);
    f->tab[i] = g;
    f->used++;
    *out = &f->tab[i];
    return RND_OK;
}

/* ---- UTF-8 ----------------------------------------------------------------- */

/* Decode one code point at *s and advance; malformed input gives U+FFFD. */
static uint32_t txt_utf8(const unsigned char **s)
{
    const unsigned char *p = *s;
    uint32_t c = p[0];
    int n;
    uint32_t min;
    if (c < 0x80) {
        *s = p + 1;
        return c;
    } else if ((c & 0xe0) == 0xc0) {
        n = 1, c &= 0x1f, min = 0x80;
    } else if ((c & 0xf0) == 0xe0) {
        n = 2, c &= 0x0f, min = 0x800;
    } else if ((c & 0xf8) == 0xf0) {
        n = 3, c &= 0x07, min = 0x10000;
    } else {
        *s = p + 1;
        return 0xfffd;
    }
    for (int i = 1; i <= n; i++) {
        if ((p[i] & 0xc0) != 0x80) { /* also stops at the terminating NUL */
            *s = p + i;
            return 0xfffd;
        }
        c = c << 6 | (p[i] & 0x3f);
    }
    *s = p + n + 1;
    if (c < min || c > 0x10ffff || (c >= 0xd800 && c <= 0xdfff))
        return 0xfffd;
    return c;
}

/* ---- layout ---------------------------------------------------------------- */

static int txt_run(rnd_font *f, int face, double size, const char *utf8, double x, double y,
                   int rot90, rnd_glyph_fn fn, void *user, rnd_text_metrics *m)
{
    if (!f || !utf8 || face < 0 || face >= RND_FACE_COUNT || !(size >= 1.0 && size <= 1000.0))
        return RND_EINVAL;
    FT_F26Dot6 sz = (FT_F26Dot6)lround(size * 64.0);
    int rc = txt_set_size(f, face, sz);
    if (rc)
        return rc;
    FT_Face fc = f->face[face];
    int kern = FT_HAS_KERNING(fc);
    double ox = floor(x + 0.5), oy = floor(y + 0.5);
    double pen = 0.0, top = 0.0, bottom = 0.0;
    FT_UInt prev = 0;
    const unsigned char *s = (const unsigned char *)utf8;
    while (*s) {
        uint32_t cp = txt_utf8(&s);
        FT_UInt gid = FT_Get_Char_Index(fc, cp);
        if (kern && prev && gid) {
            /* the face is at size sz: set above, and glyph loads keep it */
            FT_Vector d;
            if (FT_Get_Kerning(fc, prev, gid, FT_KERNING_UNFITTED, &d) == 0)
                pen += (double)d.x / 64.0;
        }
        double ipen = floor(pen);
        int phase = (int)((pen - ipen) * TXT_PHASES + 0.5);
        if (phase == TXT_PHASES) {
            phase = 0;
            ipen += 1.0;
        }
        const txt_glyph *g;
        if ((rc = txt_glyph_get(f, face, sz, gid, phase, &g)) != RND_OK)
            return rc;
        if (g->w > 0) {
            if (g->top > top)
                top = g->top;
            if (g->h - g->top > bottom)
                bottom = g->h - g->top;
            if (fn) {
                float lx0 = (float)(ipen + g->left), ly0 = (float)-g->top;
                float lx1 = lx0 + (float)g->w, ly1 = ly0 + (float)g->h;
                const float lx[4] = {lx0, lx1, lx1, lx0}, ly[4] = {ly0, ly0, ly1, ly1};
                rnd_glyph_quad q;
                for (int k = 0; k < 4; k++) {
                    if (rot90) {
                        q.x[k] = (float)ox + ly[k];
                        q.y[k] = (float)oy - lx[k];
                    } else {
                        q.x[k] = (float)ox + lx[k];
                        q.y[k] = (float)oy + ly[k];
                    }
                    q.u[k] = (float)g->ax + (lx[k] - lx0);
                    q.v[k] = (float)g->ay + (ly[k] - ly0);
                }
                if ((rc = fn(user, &q)) != 0)
                    return rc;
            }
        }
        pen += g->adv;
        prev = gid;
    }
    if (m) {
        m->width = pen;
        m->ascent = (double)fc->size->metrics.ascender / 64.0;
        m->descent = -(double)fc->size->metrics.descender / 64.0;
        m->ink_top = top;
        m->ink_bottom = bottom;
    }
    return RND_OK;
}

int rnd_text_measure(rnd_font *f, int face, double size, const char *utf8, rnd_text_metrics *m)
{
    if (!m)
        return RND_EINVAL;
    return txt_run(f, face, size, utf8, 0.0, 0.0, 0, NULL, NULL, m);
}

int rnd_text_layout(rnd_font *f, int face, double size, const char *utf8, double x, double y,
                    int rot90, rnd_glyph_fn fn, void *user)
{
    if (!fn)
        return RND_EINVAL;
    return txt_run(f, face, size, utf8, x, y, rot90, fn, user, NULL);
}

/* ---- texture --------------------------------------------------------------- */

int rnd_font_sync(rnd_font *f, const rnd_glapi *gl, unsigned *tex)
{
    if (!f || !gl || !tex)
        return RND_EINVAL;
    gl->ActiveTexture(GL_TEXTURE0);
    if (!f->tex) {
        GLuint t = 0;
        gl->GenTextures(1, &t);
        f->tex = t;
        f->tex_h = 0;
    }
    gl->BindTexture(GL_TEXTURE_2D, f->tex);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (f->tex_h != f->atlas_h) {
        /* new or grown atlas: upload it whole */
        gl->TexImage2D(GL_TEXTURE_2D, 0, GL_R8, TXT_ATLAS_W, f->atlas_h, 0, GL_RED, GL_UNSIGNED_BYTE,
                       f->atlas);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
        f->tex_h = f->atlas_h;
    } else if (f->dirty_y1 > f->dirty_y0) {
        gl->TexSubImage2D(GL_TEXTURE_2D, 0, 0, f->dirty_y0, TXT_ATLAS_W, f->dirty_y1 - f->dirty_y0,
                          GL_RED, GL_UNSIGNED_BYTE, f->atlas + (size_t)f->dirty_y0 * TXT_ATLAS_W);
    }
    /* drain the whole error queue, so that no stale error is blamed later */
    int bad = 0;
    for (int i = 0; i < 16; i++) {
        GLenum e = gl->GetError();
        if (e == GL_NO_ERROR)
            break;
        bad = 1;
    }
    if (bad) {
        f->tex_h = 0; /* upload it whole next time */
        return RND_EGL;
    }
    f->dirty_y0 = f->atlas_h;
    f->dirty_y1 = 0;
    *tex = f->tex;
    return RND_OK;
}
