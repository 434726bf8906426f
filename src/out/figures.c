/* figures.c - the figure kinds' table and dispatch (figures.h is the
 * manual, fig_impl.h the table's rows): validation before the jobs, drawing
 * after them. */
#include "out/figures.h"
#include "out/fig_impl.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const fig_kind *fig_kind_find(const char *name)
{
    for (size_t k = 0; k < fig_nkinds; k++)
        if (!strcmp(name, fig_kinds[k].name))
            return &fig_kinds[k];
    return NULL;
}

int fig_validate(const study *s, char *err, size_t errlen)
{
    fig_spec sp;
    for (size_t i = 0; i < s->nfigures; i++) {
        int rc = fig_parse_spec(s, &s->figures[i], &sp, err, errlen);
        if (rc < 0)
            return rc;
    }
    return 0;
}

int fig_needs_trajectories(const study *s)
{
    for (size_t i = 0; i < s->nfigures; i++) {
        const fig_kind *k = fig_kind_find(s->figures[i].kind);
        if (k && k->needs_trajectories)
            return 1;
    }
    return 0;
}

int fig_render_study_ctx(rnd_ctx *ctx, const study *s, const fig_run *runs, size_t nruns,
                         const char *figdir, char *err, size_t errlen)
{
    char dummy[8];
    if (!err || !errlen) {
        err = dummy;
        errlen = sizeof dummy;
    }
    err[0] = 0;
    rctx r = {ctx, s, runs, nruns, NULL, NULL, figdir, err, errlen, {0}, NULL, NULL};
    int first = 0;
    r.traj = calloc(nruns + 1, sizeof *r.traj);
    r.own = calloc(nruns + 1, sizeof *r.own);
    if (!r.traj || !r.own) {
        snprintf(err, errlen, "figures of %s: out of memory", s->name);
        first = FIG_ENOMEM;
        goto done;
    }
    /* the kept trajectories; the draw functions simulate the others again,
     * once, when a figure needs them */
    for (size_t i = 0; i < nruns; i++)
        r.traj[i] = runs[i].traj;
    /* every figure by its row, going on after a failure */
    for (size_t i = 0; i < s->nfigures; i++) {
        const study_figure *f = &s->figures[i];
        fig_spec sp;
        char msg[1024] = "";
        char *keep = r.err;
        size_t keeplen = r.errlen;
        /* later failures must not overwrite the first message */
        if (first) {
            r.err = msg;
            r.errlen = sizeof msg;
        }
        int rc = fig_parse_spec(s, f, &sp, r.err, r.errlen);
        if (rc == 0)
            rc = sp.kind->draw(&r, f, &sp);
        r.err = keep;
        r.errlen = keeplen;
        if (rc < 0 && !first)
            first = rc;
    }
done:
    for (size_t i = 0; r.own && i < nruns; i++)
        trj_free(r.own[i]);
    free(r.own);
    free(r.traj);
    fig_eye_release(&r);
    rnd_canvas_release(&r.canvas);
    return first;
}

int fig_render_study(const study *s, const fig_run *runs, size_t nruns, const char *figdir,
                     char *err, size_t errlen)
{
    rnd_ctx *ctx = NULL;
    char why[256];
    if (!s->nfigures)
        return 0;
    if (rnd_ctx_new(&ctx, why, sizeof why) < 0) {
        if (err && errlen)
            snprintf(err, errlen, "figures of %s: %s", s->name, why);
        return FIG_ERENDER;
    }
    int rc = fig_render_study_ctx(ctx, s, runs, nruns, figdir, err, errlen);
    rnd_ctx_free(ctx);
    return rc;
}

/* ---- the kinds ------------------------------------------------------------ */

#define FIG_ROW(name, options, traj, check, draw) {name, options, traj, check, draw},
const fig_kind fig_kinds[] = {FIG_KINDS(FIG_ROW)};
#undef FIG_ROW
const size_t fig_nkinds = sizeof fig_kinds / sizeof fig_kinds[0];

const char *fig_kind_name(size_t i) { return i < fig_nkinds ? fig_kinds[i].name : NULL; }
