/* fig_curves.c - the curves kind: the model's force-length,
 * force-velocity, tendon and passive curves (figures 3.1-3.5). */
#include "out/fig_impl.h"

#include <stdlib.h>
#include <string.h>

#include "plant/curves.h"

#define NCURVE 400
int fig_draw_curves(rctx *r, const study_figure *f, const fig_spec *sp)
{
    const prm_values *p = &r->s->jobs[0].cfg.prm[SIM_COMPLETE];
    double *x = malloc(2 * NCURVE * sizeof *x), *y = x ? x + NCURVE : NULL;
    rnd_fig *fig = NULL;
    int rc = FIG_ENOMEM;
    const char *title = f->title, *xl = "", *yl = "";
    if (!x || !(fig = fig_new(sp, 1, 1, 1200, 900)))
        goto done;
    rnd_panel *pa = rnd_fig_panel(fig, 0, 0);
    for (int i = 0; i < NCURVE; i++) {
        double s = (double)i / (NCURVE - 1);
        if (!strcmp(sp->which, "force-length")) {
            x[i] = 2.0 + 5.5 * s;
            y[i] = crv_fl(p, x[i]);
        } else if (!strcmp(sp->which, "force-velocity")) {
            double v = -1 + 2 * s;
            x[i] = crv_vmuscle(p, v);
            y[i] = crv_fv(v);
        } else if (!strcmp(sp->which, "tendon")) {
            x[i] = 0.15 + 0.5 * s;
            y[i] = crv_ft(p, x[i]);
        } else {
            x[i] = 3.5 + 2.0 * s;
            y[i] = crv_fpe(p, x[i]);
        }
    }
    rnd_series *se = rnd_panel_line(pa, x, y, NCURVE, 1, NULL);
    rnd_series_set_color(se, RND_BLUE);
    if (!strcmp(sp->which, "force-length")) {
        xl = "Muscle length lm (cm)";
        yl = "Normalized force Fl";
        if (!title) title = "Force-length relation (Fig. 3.1)";
        rnd_panel_vline(pa, p->lopt, "lopt");
        rnd_series_set_dash(rnd_panel_vline(pa, p->lmp, "lmp (primary)"), RND_DASH_DOTTED);
        rnd_panel_set_yrange(pa, 0, 1.1);
    } else if (!strcmp(sp->which, "force-velocity")) {
        xl = "Muscle velocity (cm/s), lengthening positive";
        yl = "Normalized force Fv";
        if (!title) title = "Force-velocity relation (Fig. 3.2)";
        rnd_panel_hline(pa, 1, NULL);
        rnd_panel_vline(pa, 0, NULL);
    } else if (!strcmp(sp->which, "tendon")) {
        xl = "Tendon length lt (cm)";
        yl = "Tendon force Ft (gt)";
        if (!title) title = "Series tendon elasticity (Fig. 3.4)";
        rnd_panel_vline(pa, p->lts, "lts (slack)");
        rnd_series_set_dash(rnd_panel_vline(pa, p->ltc, "ltc (linear above)"), RND_DASH_DOTTED);
    } else {
        xl = "Muscle length lm (cm)";
        yl = "Passive force Fpe (gt)";
        if (!title) title = "Passive muscle elasticity (Fig. 3.5)";
        rnd_panel_vline(pa, p->lms, "lms (slack)");
        rnd_series_set_dash(rnd_panel_vline(pa, p->lmc, "lmc (linear above)"), RND_DASH_DOTTED);
    }
    rnd_panel_set_xlabel(pa, xl);
    rnd_panel_set_ylabel(pa, yl);
    rnd_panel_set_legend(pa, RND_LEGEND_UPPER_LEFT);
    rc = fig_write_png(r, f, fig, title);
done:
    return fig_draw_done(r, f, fig, x, rc);
}
