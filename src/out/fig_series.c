/* fig_series.c - the kinds that draw runs against time or each other:
 * trajectory, velocity, phase, overlay, force, activation, four-panel and
 * glissade. */
#include "out/fig_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Trajectory columns by name, with labels. */
static const char *const col_labels[TRJ_NCOL] = {
    "t - Time (s)", "θ - Position (deg)", "Velocity (deg/s)", "Agonist muscle length (cm)",
    "Agonist muscle velocity (cm/s)", "Antagonist muscle length (cm)",
    "Antagonist muscle velocity (cm/s)", "Agonist tendon force (gt)",
    "Antagonist tendon force (gt)", "Agonist activation", "Antagonist activation",
    "Agonist innervation", "Antagonist innervation", "Agonist active force (gt)",
    "Antagonist active force (gt)", "Agonist passive force (gt)", "Antagonist passive force (gt)"};

/* One quantity against another, every selected run overlaid. */
static int draw_xy(rctx *r, const study_figure *f, const fig_spec *sp, int xc, int yc,
                   const char *title)
{
    size_t n;
    size_t *idx = fig_selected_ok(r, sp, &n);
    rnd_fig *fig = idx ? fig_new(sp, 1, 1, 1200, 900) : NULL;
    if (!fig)
        return fig_draw_done(r, f, fig, idx, FIG_ENOMEM);
    rnd_panel *p = rnd_fig_panel(fig, 0, 0);
    rnd_panel_set_xlabel(p, col_labels[xc]);
    rnd_panel_set_ylabel(p, col_labels[yc]);
    fig_overlay_lines(r, sp, idx, n, p, xc, yc, RND_DASH_SOLID, NULL, 1);
    return fig_draw_done(r, f, fig, idx, fig_write_png(r, f, fig, f->title ? f->title : title));
}

int fig_draw_trajectory(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_xy(r, f, sp, TRJ_T, TRJ_THETA, "Eye position");
}

int fig_draw_velocity(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_xy(r, f, sp, TRJ_T, TRJ_DTHETA, "Eye velocity");
}

int fig_draw_phase(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_xy(r, f, sp, TRJ_THETA, TRJ_DTHETA, "Phase portrait");
}

int fig_draw_overlay(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_xy(r, f, sp, TRJ_T, sp->ycol, col_labels[sp->ycol]);
}

/* Both muscles of run t into p, agonist blue, antagonist vermillion: the
 * tendon forces (force; the antagonist dashed) with labels lab[0], lab[1],
 * or innervation (thin, dashed) and activation, labels n1, a1, n2, a2. */
static void muscle_lines(rnd_panel *p, const trj_traj *t, int force, const char *const *lab)
{
    static const int fcols[] = {TRJ_FT1, TRJ_FT2}, acols[] = {TRJ_N1, TRJ_A1, TRJ_N2, TRJ_A2};
    int nl = force ? 2 : 4;
    for (int i = 0; i < nl; i++) {
        int col = force ? fcols[i] : acols[i], antagonist = force ? i : i >= 2;
        rnd_series *se = rnd_panel_line(p, &t->data[TRJ_T], &t->data[col], t->n, TRJ_NCOL, lab[i]);
        rnd_series_set_color(se, antagonist ? RND_VERMILLION : RND_BLUE);
        if (!force && i % 2 == 0) /* innervation */
            rnd_series_set_width(se, 1.5);
        if (force ? antagonist : i % 2 == 0)
            rnd_series_set_dash(se, RND_DASH_DASHED);
    }
    if (!force)
        rnd_panel_set_yrange(p, -0.05, 1.1);
}

/* One run: both muscles in one panel, coloured by muscle. */
static void muscles_one(rctx *r, const fig_spec *sp, const size_t *idx, size_t n, rnd_panel *p,
                        int force)
{
    static const char *const flab[] = {"agonist", "antagonist"};
    static const char *const alab[] = {"agonist innervation n1", "agonist activation a1",
                                       "antagonist innervation n2", "antagonist activation a2"};
    const trj_traj *t = n ? fig_run_traj(r, idx[0]) : NULL;
    rnd_panel_set_xlabel(p, col_labels[TRJ_T]);
    rnd_panel_set_ylabel(p, force ? "Tendon force (gt)" : "Innervation n, activation a");
    if (!t)
        return;
    muscle_lines(p, t, force, force ? flab : alab);
    rnd_panel_set_xrange(p, 0, fig_run_tmax(sp, t));
    rnd_panel_set_legend(p, RND_LEGEND_UPPER_RIGHT);
}

/* Tendon forces or innervation and activation: one run in one panel, or
 * every selected run overlaid in a panel per muscle. */
static int draw_muscles(rctx *r, const study_figure *f, const fig_spec *sp, int force)
{
    size_t n;
    size_t *idx = fig_selected_ok(r, sp, &n);
    int two = n > 1;
    rnd_fig *fig = idx ? fig_new(sp, 1, two ? 2 : 1, two ? 1800 : 1200, two ? 750 : 900) : NULL;
    if (!fig)
        return fig_draw_done(r, f, fig, idx, FIG_ENOMEM);
    rnd_panel *p = rnd_fig_panel(fig, 0, 0), *q = two ? rnd_fig_panel(fig, 0, 1) : NULL;
    const char *title = f->title ? f->title
                        : force  ? "Tendon forces"
                                 : "Innervation and activation";
    if (!two) {
        muscles_one(r, sp, idx, n, p, force);
        return fig_draw_done(r, f, fig, idx, fig_write_png(r, f, fig, title));
    }
    rnd_panel_set_title(p, force ? "Agonist (Ft1)" : "Agonist: a1 solid, n1 dashed");
    rnd_panel_set_title(q, force ? "Antagonist (Ft2)" : "Antagonist: a2 solid, n2 dashed");
    rnd_panel_set_xlabel(p, col_labels[TRJ_T]);
    rnd_panel_set_xlabel(q, col_labels[TRJ_T]);
    rnd_panel_set_ylabel(p, force ? "Tendon force (gt)" : "Activation, innervation");
    rnd_panel_set_ylabel(q, force ? "Tendon force (gt)" : "Activation, innervation");
    fig_overlay_lines(r, sp, idx, n, p, TRJ_T, force ? TRJ_FT1 : TRJ_A1, RND_DASH_SOLID, NULL, 1);
    fig_overlay_lines(r, sp, idx, n, q, TRJ_T, force ? TRJ_FT2 : TRJ_A2, RND_DASH_SOLID, NULL, 1);
    if (!force) {
        fig_overlay_lines(r, sp, idx, n, p, TRJ_T, TRJ_N1, RND_DASH_DOTTED, NULL, 0);
        fig_overlay_lines(r, sp, idx, n, q, TRJ_T, TRJ_N2, RND_DASH_DOTTED, NULL, 0);
    }
    return fig_draw_done(r, f, fig, idx, fig_write_png(r, f, fig, title));
}

int fig_draw_force(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_muscles(r, f, sp, 1);
}

int fig_draw_activation(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_muscles(r, f, sp, 0);
}

int fig_draw_four(rctx *r, const study_figure *f, const fig_spec *sp)
{
    size_t idx[4];
    size_t n = 0;
    for (size_t i = 0; i < r->nruns && n < 1; i++)
        if ((sp->models & SIM_MASK(r->runs[i].model)) &&
            fig_job_selected(r->s, sp->select, r->runs[i].job))
            idx[n++] = i;
    if (!n) {
        snprintf(r->err, r->errlen, "figure '%s': no run selected", f->name);
        return FIG_EOPTION;
    }
    const fig_run *u = &r->runs[idx[0]];
    const trj_traj *t = u->res->status == SIM_OK ? fig_run_traj(r, idx[0]) : NULL;
    rnd_fig *fig = fig_new(sp, 2, 2, 1600, 1200);
    char title[256];
    if (!fig)
        return FIG_ENOMEM;
    if (f->title)
        snprintf(title, sizeof title, "%s", f->title);
    else {
        char mt[32];
        fig_model_title(u->model, mt, sizeof mt);
        snprintf(title, sizeof title, "%s model simulation - %g deg saccade", mt,
                 u->job->cfg.input.amplitude);
    }
    if (u->res->status != SIM_OK) {
        size_t l = strlen(title);
        snprintf(title + l, sizeof title - l, " (run failed: %s)", u->res->message);
    }
    rnd_panel *p0 = rnd_fig_panel(fig, 0, 0), *p1 = rnd_fig_panel(fig, 0, 1),
              *p2 = rnd_fig_panel(fig, 1, 0), *p3 = rnd_fig_panel(fig, 1, 1);
    rnd_panel_set_title(p0, "Position");
    rnd_panel_set_xlabel(p0, "t - Time (s)");
    rnd_panel_set_ylabel(p0, "θ - Position (deg)");
    rnd_panel_set_title(p1, "Phase portrait");
    rnd_panel_set_xlabel(p1, "θ - Position (deg)");
    rnd_panel_set_ylabel(p1, "Velocity (deg/s)");
    rnd_panel_set_title(p2, "Tendon force");
    rnd_panel_set_xlabel(p2, "t - Time (s)");
    rnd_panel_set_ylabel(p2, "Tendon force (gt)");
    rnd_panel_set_title(p3, "Innervation and activation");
    rnd_panel_set_xlabel(p3, "t - Time (s)");
    rnd_panel_set_ylabel(p3, "n, a (0-1)");
    if (t) {
        const double *T = &t->data[TRJ_T];
        size_t m = t->n;
        double tmax = fig_run_tmax(sp, t);
        rnd_series *se = rnd_panel_line(p0, T, &t->data[TRJ_THETA], m, TRJ_NCOL, NULL);
        rnd_series_set_color(se, RND_BLUE);
        rnd_panel_hline(p0, u->job->cfg.input.amplitude, "target");
        se = rnd_panel_line(p1, &t->data[TRJ_THETA], &t->data[TRJ_DTHETA], m, TRJ_NCOL, NULL);
        rnd_series_set_color(se, RND_BLUE);
        static const char *const flab[] = {"agonist", "antagonist"};
        static const char *const alab[] = {"agonist n1", "agonist a1", "antagonist n2",
                                           "antagonist a2"};
        muscle_lines(p2, t, 1, flab);
        muscle_lines(p3, t, 0, alab);
        rnd_panel_set_xrange(p0, 0, tmax);
        rnd_panel_set_xrange(p2, 0, tmax);
        rnd_panel_set_xrange(p3, 0, tmax);
    }
    int rc = fig_write_png(r, f, fig, title);
    rnd_fig_free(fig);
    return rc;
}

int fig_draw_glissade(rctx *r, const study_figure *f, const fig_spec *sp)
{
    size_t *idx = malloc((r->nruns + 1) * 2 * sizeof *idx);
    rnd_fig *fig = NULL;
    fig_sbuf csv = {0};
    int rc = FIG_ENOMEM;
    if (!idx)
        goto done;
    /* the runs of each panel (width errors, height errors; the run with
     * neither in both) and the CSV of their metrics */
    static const char *const cols[] = {"peak_velocity", "amplitude", "final_position",
                                       "glissade", "overshoot"};
    enum { NCOLS = sizeof cols / sizeof cols[0] };
    size_t *wi = idx, *hi = idx + r->nruns + 1, nw = 0, nh = 0;
    fig_sb_printf(&csv, "model,kind,error");
    for (int c = 0; c < NCOLS; c++)
        fig_sb_printf(&csv, ",%s", cols[c]);
    fig_sb_printf(&csv, "\n");
    for (size_t i = 0; i < r->nruns; i++) {
        const fig_run *u = &r->runs[i];
        if (!(sp->models & SIM_MASK(u->model)) || !fig_job_selected(r->s, sp->select, u->job))
            continue;
        double we = u->job->cfg.input.width_error, he = u->job->cfg.input.height_error;
        for (int kind = 0; kind < 2; kind++) {
            if (kind == 0 ? he != 0 : we != 0)
                continue;
            if (kind == 0) wi[nw++] = i; else hi[nh++] = i;
            fig_sb_printf(&csv, "%s,%s,%.6g", sim_model_names[u->model],
                          kind ? "height_pct" : "width_ms", kind ? he * 100 : we * 1000);
            for (int c = 0; c < NCOLS; c++) {
                int col = sim_metric_find(cols[c]);
                fig_sb_printf(&csv, ",");
                if (u->res->status == SIM_OK && col >= 0)
                    fig_sb_num(&csv, sim_metric_get(&u->res->m, (size_t)col));
            }
            fig_sb_printf(&csv, "\n");
        }
    }
    if ((rc = fig_write_csv(r, f, &csv)) < 0)
        goto done;
    /* the two panels, each run's legend entry its error and peak velocity */
    rc = FIG_ENOMEM;
    if (!(fig = fig_new(sp, 1, 2, 1800, 800)))
        goto done;
    for (int kind = 0; kind < 2; kind++) {
        rnd_panel *p = rnd_fig_panel(fig, 0, kind);
        size_t *ix = kind ? hi : wi, n = kind ? nh : nw;
        rnd_panel_set_title(p, kind ? "Pulse-height errors" : "Pulse-width errors");
        rnd_panel_set_xlabel(p, "t - Time (s)");
        rnd_panel_set_ylabel(p, "θ - Position (deg)");
        rnd_panel_set_legend_title(p, kind ? "height error (%), peak vel. (deg/s)"
                                           : "width error (ms), peak vel. (deg/s)");
        double tmax = -INFINITY;
        /* legend in the order of the errors */
        for (size_t q = 1; q < n; q++)
            for (size_t z = q; z > 0; z--) {
                const study_job *ja = r->runs[ix[z - 1]].job, *jb = r->runs[ix[z]].job;
                double ea = kind ? ja->cfg.input.height_error : ja->cfg.input.width_error;
                double eb = kind ? jb->cfg.input.height_error : jb->cfg.input.width_error;
                if (ea <= eb)
                    break;
                size_t tmp = ix[z - 1];
                ix[z - 1] = ix[z];
                ix[z] = tmp;
            }
        for (size_t q = 0; q < n; q++) {
            const fig_run *u = &r->runs[ix[q]];
            if (u->res->status != SIM_OK)
                continue;
            const trj_traj *t = fig_run_traj(r, ix[q]);
            if (!t)
                continue;
            double e = kind ? u->job->cfg.input.height_error * 100
                            : u->job->cfg.input.width_error * 1000;
            char lab[96];
            snprintf(lab, sizeof lab, "%+g, %.0f%s%s", e, u->res->m.peak_velocity,
                     fig_model_count(sp->models) > 1 ? " " : "",
                     fig_model_count(sp->models) > 1 ? sim_model_names[u->model] : "");
            rnd_series *se = rnd_panel_line(p, &t->data[TRJ_T], &t->data[TRJ_THETA], t->n,
                                            TRJ_NCOL, lab);
            /* order of the error -> colour: errors sorted by value in the legend */
            double lo = INFINITY, hh = -INFINITY;
            for (size_t z = 0; z < n; z++) {
                const study_job *j = r->runs[ix[z]].job;
                double ez = kind ? j->cfg.input.height_error : j->cfg.input.width_error;
                lo = fmin(lo, ez);
                hh = fmax(hh, ez);
            }
            double ee = kind ? u->job->cfg.input.height_error : u->job->cfg.input.width_error;
            double shade = hh > lo ? 0.85 * (ee - lo) / (hh - lo) : 0;
            rnd_series_set_color(se, e == 0 ? RND_BLACK : rnd_colormap(shade));
            if (e == 0)
                rnd_series_set_width(se, 3);
            fig_model_look(se, u->model, FIG_LOOK_DASH, 0);
            tmax = fmax(tmax, fig_run_tmax(sp, t));
        }
        if (isfinite(tmax))
            rnd_panel_set_xrange(p, 0, tmax);
        rnd_panel_set_legend(p, RND_LEGEND_LOWER_RIGHT);
    }
    rc = fig_write_png(r, f, fig,
                       f->title ? f->title
                                : "Glissadic overshoot due to pulse width and height errors");
done:
    rc = fig_draw_done(r, f, fig, csv.p, rc);
    free(idx);
    return rc;
}
