/* fig_eye.c - the eye figures: eye3d (figure 2.1, the globe and the
 * horizontal recti in 3-D, at a position theta or at a moment of runs),
 * plant-schematic (figure 2.2) and eye3d-animation (eye3d over a run as an
 * animated WebP).  The options are checked in fig_options.c; the drawing
 * is render/eye3d.h, render/schematic.h and render/webp.h.
 *
 * A frame at time t (eye3d with time:, and every frame of the animation,
 * by the same function, so the two give the same pixels at the same t):
 * one eye a run, side by side, each from the run's trajectory at t
 * (linear between the output rows): theta, lm1, lm2, and the bellies
 * coloured by activation a1, a2 (0..1) or tendon force Ft1, Ft2 (0 to the
 * largest force of the runs up to t_max, rounded up to 20 gt), with the
 * run's own r and ltmp (the model's parameters); under them, when inset,
 * the position and velocity traces of the runs up to t_max with a cursor
 * at t. */
#include "out/fig_impl.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "render/eye3d.h"
#include "render/schematic.h"
#include "render/webp.h"
#include "util/util.h"

struct fig_eye_state {
    rnd_eye3d *eye;
    rnd_schem *schem;
    rnd_canvas panel, inset;
};

void fig_eye_release(rctx *r)
{
    if (!r->eye)
        return;
    rnd_eye3d_free(r->eye->eye);
    rnd_schem_free(r->eye->schem);
    rnd_canvas_release(&r->eye->panel);
    rnd_canvas_release(&r->eye->inset);
    free(r->eye);
    r->eye = NULL;
}

/* The renderers on the study's GL context, made once per study. */
static struct fig_eye_state *eye_state(rctx *r, const study_figure *f, int schem)
{
    char why[256];
    if (!r->eye && !(r->eye = calloc(1, sizeof *r->eye))) {
        snprintf(r->err, r->errlen, "figure '%s': out of memory", f->name);
        return NULL;
    }
    rnd_gl *gl = rnd_ctx_gl(r->ctx);
    int rc = 0;
    if (!schem && !r->eye->eye)
        rc = rnd_eye3d_new(gl, &r->eye->eye, why, sizeof why);
    if (schem && !r->eye->schem)
        rc = rnd_schem_new(gl, &r->eye->schem, why, sizeof why);
    if (rc < 0) {
        snprintf(r->err, r->errlen, "figure '%s': %s: %s", f->name, rnd_strerror(rc), why);
        return NULL;
    }
    return r->eye;
}

/* A renderer's failure as the figure's error; RND_ESIZE (over the GL
 * limit) names the option that asked for it, as option errors do. */
static int eye_fail(rctx *r, const study_figure *f, int rc, const char *what, const char *msg)
{
    const char *key = strstr(msg, "sample") ? "samples" : strstr(msg, "height") ? "height" : "width";
    const study_opt *o = study_figure_opt(f, key);
    if (rc == RND_ESIZE && o)
        study_errorf(r->err, r->errlen, r->s->path, o->line, o->col, o->path, "figure '%s': %s: over the GL limit: %s",
                     f->name, what, msg);
    else if (rc == RND_ESIZE)
        study_errorf(r->err, r->errlen, r->s->path, f->line, f->col, NULL,
                     "figure '%s': %s: over the GL limit: %s", f->name, what, msg);
    else
        snprintf(r->err, r->errlen, "figure '%s': %s: %s: %s", f->name, what, rnd_strerror(rc), msg);
    return rc == RND_ENOMEM ? FIG_ENOMEM : rc == RND_ESIZE || rc == RND_EINVAL ? FIG_EOPTION : FIG_ERENDER;
}

/* Copy src into dst at (x0, y0) (src fits). */
static void blit(rnd_canvas *dst, const rnd_canvas *src, int x0, int y0)
{
    for (int y = 0; y < src->h; y++)
        memcpy(rnd_canvas_at(dst, x0, y0 + y), rnd_canvas_at(src, 0, y), (size_t)src->w * 3);
}

static void fill_white(rnd_canvas *c) { memset(c->pixels, 255, (size_t)c->stride * (size_t)c->h); }

/* Row of trajectory t at time x, linear between the output rows (clamped
 * to the run). */
static void traj_at(const trj_traj *t, double x, double out[TRJ_NCOL])
{
    size_t lo = 0, hi = t->n - 1;
    if (x <= trj_row(t, 0)[TRJ_T]) {
        memcpy(out, trj_row(t, 0), sizeof(double) * TRJ_NCOL);
        return;
    }
    if (x >= trj_row(t, hi)[TRJ_T]) {
        memcpy(out, trj_row(t, hi), sizeof(double) * TRJ_NCOL);
        return;
    }
    while (hi - lo > 1) { /* bisection: the grid may not be exactly uniform */
        size_t mid = (lo + hi) / 2;
        if (trj_row(t, mid)[TRJ_T] <= x)
            lo = mid;
        else
            hi = mid;
    }
    const double *a = trj_row(t, lo), *b = trj_row(t, hi);
    double w = (x - a[TRJ_T]) / (b[TRJ_T] - a[TRJ_T]);
    for (int c = 0; c < TRJ_NCOL; c++)
        out[c] = a[c] + w * (b[c] - a[c]);
    out[TRJ_T] = x;
}

/* ---- a frame at time t ---------------------------------------------------------- */

/* What every frame of one figure shares. */
typedef struct eye_scene {
    size_t n;                 /* runs, 1..4 */
    size_t idx[4];            /* into r->runs */
    const trj_traj *traj[4];
    int pw, ph, ih;           /* eye panel and inset size; canvas n pw x (ph + ih) */
    double tmax;              /* right end of the inset's time axes */
    double fmax;              /* force colour bar's top, gt */
    double ft[4][TRJ_NCOL];   /* scratch: the runs' state at t */
} eye_scene;

/* The runs of the figure (select, model or run) and the layout. */
static int scene_setup(rctx *r, const study_figure *f, const fig_spec *sp, eye_scene *sc, int pw0, int ph0)
{
    size_t n = 0, *idx = fig_selected_ok(r, sp, &n);
    if (!idx)
        return FIG_ENOMEM;
    memset(sc, 0, sizeof *sc);
    for (size_t i = 0; i < n && sc->n < 4; i++) {
        const fig_run *u = &r->runs[idx[i]];
        if (sp->eye.job >= 0 && u->job != &r->s->jobs[sp->eye.job])
            continue;
        const trj_traj *t = fig_run_traj(r, idx[i]);
        if (!t || t->n < 2)
            continue;
        sc->idx[sc->n] = idx[i];
        sc->traj[sc->n++] = t;
    }
    free(idx);
    if (!sc->n) {
        snprintf(r->err, r->errlen, "figure '%s': none of its runs succeeded: nothing to draw", f->name);
        return FIG_ESIM;
    }
    /* the inset takes a quarter of the height under the eyes */
    int w = !isnan(sp->width) ? (int)sp->width : pw0 * (int)sc->n;
    int h = !isnan(sp->height) ? (int)sp->height : (sp->eye.inset ? ph0 * 4 / 3 : ph0);
    sc->ih = sp->eye.inset ? h / 4 : 0;
    sc->pw = w / (int)sc->n;
    sc->ph = h - sc->ih;
    if (sc->pw < 64 || sc->ph < 64) {
        const study_opt *o = study_figure_opt(f, sc->pw < 64 ? "width" : "height");
        study_errorf(r->err, r->errlen, r->s->path, o ? o->line : f->line, o ? o->col : f->col, o ? o->path : NULL,
                     "figure '%s': %d x %d leaves %d x %d pixels an eye (%zu side by side%s): at least 64 x 64",
                     f->name, w, h, sc->pw, sc->ph, sc->n, sp->eye.inset ? ", a quarter of the height the inset" : "");
        return FIG_EOPTION;
    }
    sc->tmax = -INFINITY;
    sc->fmax = 0;
    for (size_t i = 0; i < sc->n; i++) {
        const trj_traj *t = sc->traj[i];
        double te = fig_run_tmax(sp, t);
        sc->tmax = fmax(sc->tmax, te);
        for (size_t k = 0; k < t->n && trj_row(t, k)[TRJ_T] <= te; k++)
            sc->fmax = fmax(sc->fmax, fmax(trj_row(t, k)[TRJ_FT1], trj_row(t, k)[TRJ_FT2]));
    }
    sc->fmax = fmax(20.0, 20.0 * ceil(sc->fmax / 20.0)); /* ticks of 5, 10 or 20 gt */
    return 0;
}

/* The inset: position and velocity of the runs with a cursor at t, into
 * st->inset (sc->n pw x ih). */
static int draw_inset(rctx *r, const study_figure *f, const eye_scene *sc, double t)
{
    struct fig_eye_state *st = r->eye;
    rnd_fig *fig = rnd_fig_new(1, 2);
    int rc = FIG_ENOMEM;
    if (!fig)
        return rc;
    rnd_fig_set_size(fig, sc->pw * (int)sc->n, sc->ih);
    const char *titles[] = {"Position", "Velocity"}, *yl[] = {"θ (°)", "dθ/dt (°/s)"};
    const int cols[] = {TRJ_THETA, TRJ_DTHETA};
    for (int k = 0; k < 2; k++) {
        rnd_panel *p = rnd_fig_panel(fig, 0, k);
        rnd_panel_set_title(p, titles[k]);
        rnd_panel_set_xlabel(p, "t (s)");
        rnd_panel_set_ylabel(p, yl[k]);
        for (size_t i = 0; i < sc->n; i++) {
            const trj_traj *tr = sc->traj[i];
            char lab[64];
            fig_model_title(r->runs[sc->idx[i]].model, lab, sizeof lab);
            rnd_series *se = rnd_panel_line(p, &tr->data[TRJ_T], &tr->data[cols[k]], tr->n, TRJ_NCOL,
                                            sc->n > 1 && k == 0 ? lab : NULL);
            fig_model_look(se, r->runs[sc->idx[i]].model, FIG_LOOK_COLOR | FIG_LOOK_DASH, 0);
        }
        rnd_series *cur = rnd_panel_vline(p, t, NULL);
        rnd_series_set_color(cur, RND_GREY);
        rnd_series_set_dash(cur, RND_DASH_SOLID);
        rnd_panel_set_xrange(p, 0, sc->tmax);
        if (sc->n > 1 && k == 0)
            rnd_panel_set_legend(p, RND_LEGEND_LOWER_RIGHT);
    }
    int e = rnd_fig_render(r->ctx, fig, &st->inset);
    rc = e < 0 ? eye_fail(r, f, e, "inset", rnd_ctx_errmsg(r->ctx)) : 0;
    rnd_fig_free(fig);
    return rc;
}

/* The frame at time t into r->canvas. */
static int draw_frame(rctx *r, const study_figure *f, const fig_spec *sp, eye_scene *sc, double t)
{
    struct fig_eye_state *st = r->eye;
    int w = sc->pw * (int)sc->n, h = sc->ph + sc->ih, rc;
    if (rnd_canvas_alloc(&r->canvas, w, h) < 0)
        return FIG_ENOMEM;
    fill_white(&r->canvas);
    for (size_t i = 0; i < sc->n; i++) {
        const fig_run *u = &r->runs[sc->idx[i]];
        const prm_values *p = &u->job->cfg.prm[u->model];
        double *x = sc->ft[i];
        char title[64], note[128];
        traj_at(sc->traj[i], t, x);
        rnd_eye3d_in in;
        rnd_eye3d_defaults(&in);
        in.w = sc->pw;
        in.h = sc->ph;
        in.theta = x[TRJ_THETA];
        in.cam_az = sp->eye.az;
        in.cam_el = sp->eye.el;
        in.r = p->r;
        in.ltmp = p->ltmp;
        in.lmp = p->lmp;
        in.lm1 = x[TRJ_LM1];
        in.lm2 = x[TRJ_LM2];
        in.samples = sp->eye.samples;
        if (sp->eye.color != FIG_EYE_COLOR_NONE) {
            int force = sp->eye.color == FIG_EYE_COLOR_FORCE;
            in.coloring = RND_EYE3D_COLOR_SCALAR;
            in.value1 = x[force ? TRJ_FT1 : TRJ_A1];
            in.value2 = x[force ? TRJ_FT2 : TRJ_A2];
            in.vmin = 0;
            in.vmax = force ? sc->fmax : 1;
            in.cbar_label = force ? "force (gt)" : "activation";
        }
        fig_model_title(u->model, title, sizeof title);
        snprintf(title + strlen(title), sizeof title - strlen(title), " model");
        snprintf(note, sizeof note, "t = %.1f ms   θ = %.2f°", 1000 * t, x[TRJ_THETA]);
        in.title = title;
        in.note = note;
        if ((rc = rnd_eye3d_render(st->eye, &in, &st->panel)) < 0)
            return eye_fail(r, f, rc, "eye3d", rnd_eye3d_errmsg(st->eye));
        blit(&r->canvas, &st->panel, (int)i * sc->pw, 0);
    }
    if (sc->ih) {
        if ((rc = draw_inset(r, f, sc, t)) < 0)
            return rc;
        blit(&r->canvas, &st->inset, 0, sc->ph);
    }
    return 0;
}

/* ---- eye3d ------------------------------------------------------------------------ */

int fig_draw_eye3d(rctx *r, const study_figure *f, const fig_spec *sp)
{
    char path[4096];
    rnd_png_meta meta = {.title = f->title, .study = r->s->name, .description = r->s->title};
    struct fig_eye_state *st = eye_state(r, f, 0);
    int rc;
    if (!st)
        return FIG_ERENDER;
    snprintf(path, sizeof path, "%s/%s.png", r->figdir, f->name);
    if (!isnan(sp->eye.time)) {
        eye_scene sc;
        if ((rc = scene_setup(r, f, sp, &sc, 1280, 960)) < 0 || (rc = draw_frame(r, f, sp, &sc, sp->eye.time)) < 0)
            return rc;
        return fig_write_file(r, path, NULL, 0, &meta);
    }
    /* figure 2.1: the plant of the study's first job (the complete model's
     * parameters, as curves draws), the eye at theta */
    const prm_values *p = &r->s->jobs[0].cfg.prm[SIM_COMPLETE];
    rnd_eye3d_in in;
    rnd_eye3d_defaults(&in);
    in.w = !isnan(sp->width) ? (int)sp->width : 1280;
    in.h = !isnan(sp->height) ? (int)sp->height : 960;
    in.theta = sp->eye.theta;
    in.cam_az = sp->eye.az;
    in.cam_el = sp->eye.el;
    in.r = p->r;
    in.ltmp = p->ltmp;
    in.lmp = p->lmp;
    in.samples = sp->eye.samples;
    in.title = f->title;
    if ((rc = rnd_eye3d_render(st->eye, &in, &r->canvas)) < 0)
        return eye_fail(r, f, rc, "eye3d", rnd_eye3d_errmsg(st->eye));
    return fig_write_file(r, path, NULL, 0, &meta);
}

/* ---- plant-schematic ------------------------------------------------------------- */

int fig_draw_schematic(rctx *r, const study_figure *f, const fig_spec *sp)
{
    char path[4096], txt[9][32];
    rnd_png_meta meta = {.title = f->title, .study = r->s->name, .description = r->s->title};
    struct fig_eye_state *st = eye_state(r, f, 1);
    const prm_values *p = &r->s->jobs[0].cfg.prm[SIM_COMPLETE];
    if (!st)
        return FIG_ERENDER;
    /* Table 4.1 in the drawing's symbols; the elastic elements are curves,
     * so their range of slopes (minimum .. linear) */
    snprintf(txt[0], sizeof txt[0], "%.3g", p->Jg);
    snprintf(txt[1], sizeof txt[1], "%.3g", p->Bg);
    snprintf(txt[2], sizeof txt[2], "%.3g", p->Kg);
    snprintf(txt[3], sizeof txt[3], "%.3g..%.3g", p->kml, p->kpm);
    snprintf(txt[4], sizeof txt[4], "%.3g", p->Bpm);
    snprintf(txt[5], sizeof txt[5], "%.3g..%.3g", p->ktl, p->ks);
    snprintf(txt[6], sizeof txt[6], "%.3g", p->M);
    snprintf(txt[7], sizeof txt[7], "%.3g", p->Fmax);
    snprintf(txt[8], sizeof txt[8], "%.3g", p->r);
    const rnd_schem_value vals[] = {{"J_g", txt[0], "gt s²/°"}, {"B_g", txt[1], "gt s/°"}, {"K_g", txt[2], "gt/°"},
                                    {"K_pe", txt[3], "gt/°"}, {"B_pm", txt[4], "gt s/°"}, {"K_t", txt[5], "gt/°"},
                                    {"M", txt[6], "g"}, {"F_max", txt[7], "gt"}, {"r", txt[8], "cm"}};
    rnd_schem_in in;
    rnd_schem_defaults(&in);
    if (!isnan(sp->width))
        in.w = (int)sp->width;
    if (!isnan(sp->height))
        in.h = (int)sp->height;
    in.title = f->title;
    if (sp->eye.values) {
        in.values = vals;
        in.n_values = sizeof vals / sizeof vals[0];
    }
    int rc = rnd_schem_render(st->schem, &in, &r->canvas);
    if (rc < 0)
        return eye_fail(r, f, rc, "plant-schematic", rnd_schem_errmsg(st->schem));
    snprintf(path, sizeof path, "%s/%s.png", r->figdir, f->name);
    return fig_write_file(r, path, NULL, 0, &meta);
}

/* ---- eye3d-animation -------------------------------------------------------------- */

static int webp_to_file(void *user, const void *data, size_t len)
{
    return fwrite(data, 1, len, user) == len ? 0 : -1;
}

/* Remove the strip's first n frames and its folder (a failed animation
 * leaves nothing behind). */
static void strip_remove(const char *dir, int n)
{
    char path[4200];
    for (int i = 0; i < n; i++) {
        snprintf(path, sizeof path, "%s/%03d.png", dir, i);
        unlink(path);
    }
    rmdir(dir);
}

int fig_draw_eye3d_anim(rctx *r, const study_figure *f, const fig_spec *sp)
{
    char path[4200], dir[4096], why[256];
    rnd_png_meta meta = {.title = f->title, .study = r->s->name, .description = r->s->title};
    struct fig_eye_state *st = eye_state(r, f, 0);
    rnd_webp *an = NULL;
    eye_scene sc;
    int rc, nstrip = 0;
    if (!st)
        return FIG_ERENDER;
    if ((rc = scene_setup(r, f, sp, &sc, 800, 600)) < 0)
        return rc;
    snprintf(dir, sizeof dir, "%s/%s-frames", r->figdir, f->name);
    if (sp->eye.strip && mkdir(dir, 0777) != 0 && errno != EEXIST) {
        snprintf(r->err, r->errlen, "%s: cannot create: %s", dir, strerror(errno));
        return FIG_EIO;
    }
    if ((rc = rnd_webp_new(sc.pw * (int)sc.n, sc.ph + sc.ih, NULL, &an, why, sizeof why)) < 0) {
        rc = eye_fail(r, f, rc, "WebP", why);
        goto fail;
    }
    for (int i = 0; i < sp->eye.frames; i++) {
        double t = sp->eye.start + sp->eye.duration * i / sp->eye.frames;
        if ((rc = draw_frame(r, f, sp, &sc, t)) < 0)
            goto fail;
        if ((rc = rnd_webp_add(an, &r->canvas, sp->eye.frame_ms)) < 0) {
            rc = eye_fail(r, f, rc, "WebP frame", rnd_webp_errmsg(an));
            goto fail;
        }
        if (sp->eye.strip) {
            snprintf(path, sizeof path, "%s/%03d.png", dir, i);
            if ((rc = fig_write_file(r, path, NULL, 0, &meta)) < 0)
                goto fail;
            nstrip++;
        }
    }
    /* the file only now, written into place whole */
    ut_out o;
    snprintf(path, sizeof path, "%s/%s.webp", r->figdir, f->name);
    if (ut_out_open(&o, path) != 0) {
        snprintf(r->err, r->errlen, "%s: cannot write: %s", path, strerror(errno));
        rc = FIG_EIO;
        goto fail;
    }
    if ((rc = rnd_webp_finish(an, webp_to_file, o.f)) < 0) {
        int e = errno;
        ut_out_abort(&o);
        if (rc == RND_EIO)
            snprintf(r->err, r->errlen, "%s: cannot write: %s", path, strerror(e));
        rc = rc == RND_EIO ? FIG_EIO : eye_fail(r, f, rc, "WebP", rnd_webp_errmsg(an));
        goto fail;
    }
    if (ut_out_commit(&o) != 0) {
        snprintf(r->err, r->errlen, "%s: cannot write: %s", path, strerror(errno));
        rc = FIG_EIO;
        goto fail;
    }
    rnd_webp_free(an);
    return 0;
fail:
    rnd_webp_free(an);
    if (sp->eye.strip)
        strip_remove(dir, nstrip);
    return rc;
}
