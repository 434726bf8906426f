/* sim.c - run one model of a job: step levels, initial state, matched pulse
 * width, integration, metrics; and the CSV forms of the results. */
#include "job/sim.h"

#include "plant/equil.h"
#include "solve/integrate.h"
#include "solve/metrics.h"
#include "plant/model.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#define MODEL_ROW(id, name) &mdl_##name,
static const mdl_model *const models[SIM_NMODELS] = {SIM_MODELS(MODEL_ROW)};
#undef MODEL_ROW

const mdl_model *sim_model_row(int m) { return models[m]; }

/* Solver objects are kept for the life of the process: creating them costs
 * about as much as a whole complete-model run.  Workers are single-threaded
 * processes, so one cache per process is enough. */
static itg_work *cache_work;

typedef struct sink_state {
    const mdl_model *m;
    const mdl_ctx *ctx;
    trj_traj *out; /* grid rows go here, when a trajectory is asked for */
    met_acc acc;   /* every step end goes here */
    double y[MDL_MAXN], yp[MDL_MAXN];
    itg_interp interp; /* of the step being searched */
    void *idata;
} sink_state;

static int sink(void *data, double t, const double *y)
{
    sink_state *s = data;
    double *row = trj_push(s->out);
    if (!row)
        return -1;
    s->m->outputs(s->ctx, t, y, row);
    return 0;
}

/* The metric quantities at the state y: theta and dtheta are y[0], y[1]
 * (model.h); the rates are the solver's (yp) when it gives them, else the
 * model's. */
static void probe(const mdl_model *m, const mdl_ctx *ctx, const double *y, const double *yp,
                  double q[MET_NQ])
{
    int f1 = m->ift[0], f2 = m->ift[1];
    q[MET_TH] = y[0];
    q[MET_W] = y[1];
    q[MET_F1] = y[f1];
    q[MET_F2] = y[f2];
    if (yp) {
        q[MET_DW] = yp[1], q[MET_DF1] = yp[f1], q[MET_DF2] = yp[f2];
    } else {
        double r[3];
        m->rates(ctx, y, r);
        q[MET_DW] = r[0], q[MET_DF1] = r[1], q[MET_DF2] = r[2];
    }
}

/* The metric quantities inside the last step, from the solver's interpolant. */
static int probe_at(void *data, double t, double q[MET_NQ])
{
    sink_state *s = data;
    if (s->interp(s->idata, t, s->y, s->yp) != 0)
        return -1;
    probe(s->m, s->ctx, s->y, s->yp, q);
    return 0;
}

static int step(void *data, double t, const double *y, const double *yp, itg_interp interp,
                void *idata)
{
    sink_state *s = data;
    double q[MET_NQ];
    probe(s->m, s->ctx, y, yp, q);
    s->interp = interp;
    s->idata = idata;
    return met_point(&s->acc, t, q, interp ? probe_at : NULL, s);
}

typedef struct run_state {
    const sim_config *c;
    const mdl_model *m;
    prm_values p;
    inp_pulse u;
    double y0[MDL_MAXN];
    itg_stats st;
    met_values met;
    int rc;
    char err[160];
} run_state;

/* Integrate with pulse width width and compute the metrics; the trajectory
 * goes to out when it is not NULL. */
static int integrate(run_state *r, double width, trj_traj *out)
{
    mdl_ctx ctx;
    if (mdl_ctx_init(&ctx, r->m, &r->p, &r->u) != 0) {
        mdl_ctx_release(&ctx, r->m);
        snprintf(r->err, sizeof r->err, "out of memory");
        return r->rc = ITG_ENOMEM;
    }
    itg_opts o = {r->c->t_end, r->c->dt, r->c->rtol, r->c->atol, 0, r->c->dense_lin,
                  r->c->plain_vec};
    if (r->c->fault == 1)
        o.max_steps = 5; /* test-only: a genuine solver failure */
    r->u.t2 = r->u.t1 + width;
    if (out)
        out->n = 0;
    sink_state s = {r->m, &ctx, out, {0}, {0}, {0}, NULL, NULL};
    met_init(&s.acc);
    itg_output io = {out ? sink : NULL, step, &s};
    r->rc = itg_run(cache_work, r->m, &ctx, r->y0, &o, &io, &r->st, r->err, sizeof r->err);
    mdl_ctx_release(&ctx, r->m);
    if (r->rc != ITG_OK)
        return r->rc;
    met_finish(&s.acc, &r->met);
    /* a non-physical result is a failed row, never an ok one */
    if (met_plausible(&s.acc, r->err, sizeof r->err))
        return r->rc = ITG_FAIL;
    return 0;
}

/* Landing error of a pulse width: where the movement ends minus the target. */
static double landing_error(double width, void *data)
{
    run_state *r = data;
    if (integrate(r, width, NULL) != 0)
        return NAN;
    double land = isnan(r->met.theta_end) ? r->met.final_position : r->met.theta_end;
    return land - (r->c->input.start + r->c->input.amplitude);
}

static int match_width(run_state *r, double *width)
{
    const double lo = 1e-4;
    double hi_max = fmin(r->c->t_end - r->c->input.pulse_onset, 0.25);
    double flo = landing_error(lo, r);
    if (!(flo < 0))
        return SIM_FAILMATCH;
    /* Widen from a main-sequence guess until the eye overshoots. */
    double hi = fmin(0.004 + 0.0018 * r->c->input.amplitude, hi_max), fhi;
    while ((fhi = landing_error(hi, r)) < 0 && hi < hi_max)
        hi = fmin(hi * 1.4, hi_max);
    if (!(fhi >= 0))
        return SIM_FAILMATCH;
    /* 1e-7 s of width moves the landing point by well under 1e-3 deg. */
    return eq_brent(landing_error, r, lo, hi, 1e-7, width) == EQ_OK ? SIM_OK : SIM_FAILMATCH;
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The solution's metrics and the solver's counts, by the SIM_METRICS rows;
 * the settings echoed (IN) are the caller's. */
#define FILL(name, type, src, ...) FILL_##src(name)
#define FILL_IN(name)
#define FILL_RUN(name) m->name = r->met.name;
#define FILL_COUNT(name) m->name = r->st.name;
#define FILL_TIME(name)
static void fill_metrics(sim_metrics *m, const run_state *r, double width)
{
    m->amplitude_target = r->c->input.amplitude;
    m->pulse_width = width;
    SIM_METRICS(FILL)
}
#undef FILL
#undef FILL_IN
#undef FILL_RUN
#undef FILL_COUNT
#undef FILL_TIME

int sim_run(const sim_config *c, int model, sim_result *res, trj_traj *traj)
{
    double t0 = cpu_now();
    static run_state r; /* large; one run at a time per process */
    memset(res, 0, sizeof *res);
    memset(&r, 0, sizeof r);
    res->model = model;
    res->m.amplitude_target = c->input.amplitude;
    res->m.pulse_width = c->input.matched ? (double)NAN : c->input.pulse_width;
    if (!cache_work && !(cache_work = itg_work_new()))
        goto nomem;

    /* the model's parameters and input (spec section 4); the step levels
     * hold the target, so they come from the equilibrium unless given */
    r.c = c;
    r.m = models[model];
    r.p = c->prm[model];
    const prm_values *p = &r.p;
    const inp_config *in = &c->input;
    r.u = (inp_pulse){in->pulse_onset, in->pulse_onset + in->pulse_width, p->a0, in->pulse_ag,
                      in->pulse_ant, in->step_ag, in->step_ant, p->tau_act, p->tau_deact, 0.0, 0.0};
    double hold = in->start + in->amplitude; /* the final position */
    if (in->start != 0.0) { /* the levels before the pulse hold the start */
        double ag, ant;
        if (eq_hold_levels(p, in->start, &ag, &ant) != EQ_OK) {
            res->status = SIM_FAILEQUIL;
            snprintf(res->message, sizeof res->message, "no levels hold the start %g deg",
                     in->start);
            goto done;
        }
        r.u.pre_ag = ag - p->a0;
        r.u.pre_ant = ant - p->a0;
    }
    if (isnan(in->step_ag) && isnan(in->step_ant)) {
        double ag, ant;
        if (eq_hold_levels(p, hold, &ag, &ant) != EQ_OK) {
            res->status = SIM_FAILEQUIL;
            snprintf(res->message, sizeof res->message,
                     "no step levels hold %g deg (reciprocal innervation within [0, 1])",
                     hold);
            goto done;
        }
        r.u.step_ag = ag;
        r.u.step_ant = ant;
    } else if (isnan(in->step_ag) || isnan(in->step_ant)) {
        /* one level given: the other is the one that holds the target with it */
        int which = isnan(in->step_ant) ? 0 : 1;
        double other;
        if (eq_step_other(p, hold, which, which ? in->step_ant : in->step_ag, &other)) {
            res->status = SIM_FAILEQUIL;
            snprintf(res->message, sizeof res->message,
                     "no %s step level in [0, 1] holds %g deg with %s = %g",
                     which ? "agonist" : "antagonist", hold,
                     which ? "step_ant" : "step_ag", which ? in->step_ant : in->step_ag);
            goto done;
        }
        if (which)
            r.u.step_ag = other;
        else
            r.u.step_ant = other;
    }
    res->step_ag = r.u.step_ag;
    res->step_ant = r.u.step_ant;

    /* the initial state, thesis or the resting equilibrium at the start; it
     * reads only the parameters and input, so the model's own state is not
     * made yet */
    mdl_ctx ctx = {p, &r.u, 0.0, NULL};
    if (in->initial == INP_INITIAL_EQUILIBRIUM || in->start != 0.0) {
        eq_state rest;
        if (eq_state_at(p, in->start, p->a0 + r.u.pre_ag, p->a0 + r.u.pre_ant, &rest) != EQ_OK) {
            res->status = SIM_FAILEQUIL;
            snprintf(res->message, sizeof res->message, "no resting state at %g deg", in->start);
            goto done;
        }
        r.m->initial(&ctx, &rest, r.y0);
    } else {
        r.m->initial(&ctx, NULL, r.y0);
    }

    /* the pulse width: as given, or the one that lands on the target */
    double width = in->pulse_width;
    if (in->matched && match_width(&r, &width) != SIM_OK) {
        res->status = SIM_FAILMATCH;
        if (r.rc)
            snprintf(res->message, sizeof res->message, "%s", r.err);
        else
            snprintf(res->message, sizeof res->message,
                     "no pulse width in [0.1 ms, %g s] lands on %g deg",
                     fmin(c->t_end - in->pulse_onset, 0.25), in->amplitude);
        goto done;
    }
    /* deliberate pulse errors (figure 6.4), after matching */
    width += in->width_error;
    r.u.pulse_ag = in->pulse_ag * (1.0 + in->height_error);
    if (!(width > 0.0) || in->pulse_onset + width > c->t_end) {
        res->status = SIM_FAILMATCH;
        snprintf(res->message, sizeof res->message,
                 "pulse width %g s with width_error %g s is outside the run", width - in->width_error,
                 in->width_error);
        goto done;
    }
    /* the run itself; only a successful one has metrics */
    if (integrate(&r, width, traj) != 0) {
        res->status = SIM_FAILSOLVER;
        snprintf(res->message, sizeof res->message, "%s", r.err);
        goto done;
    }
    res->status = SIM_OK;
    fill_metrics(&res->m, &r, width);
done:
    res->m.cpu_seconds = cpu_now() - t0;
    return res->status;
nomem:
    res->status = SIM_FAILSOLVER;
    snprintf(res->message, sizeof res->message, "out of memory");
    goto done;
}

/* ---- CSV ---------------------------------------------------------------- */

double sim_metric_get(const sim_metrics *m, size_t i)
{
    const sim_metric_info *c = &sim_metric_table[i];
    const char *p = (const char *)m + c->offset;
    return c->is_long ? (double)*(const long *)p : *(const double *)p;
}

/* The headers, each column with a leading comma (skipped when returned);
 * summary.csv's has no TIME column. */
#define HDR(name, type, src, ...) "," #name
#define HDR_NT(name, type, src, ...) HDR_NT_##src(name)
#define HDR_NT_IN(name) "," #name
#define HDR_NT_RUN(name) "," #name
#define HDR_NT_COUNT(name) "," #name
#define HDR_NT_TIME(name)
static const char header_timing[] = SIM_METRICS(HDR);
static const char header_plain[] = SIM_METRICS(HDR_NT);

const char *sim_csv_metrics_header(int with_timing)
{
    return (with_timing ? header_timing : header_plain) + 1;
}

/* Append ",%.*g" (or without the comma for the first column); NaN and
 * Inf as an empty field. */
static int put(char *buf, size_t len, size_t *used, int comma, int digits, double v)
{
    int k = isfinite(v) ? snprintf(buf + *used, len - *used, "%s%.*g", comma ? "," : "", digits, v)
                        : snprintf(buf + *used, len - *used, "%s", comma ? "," : "");
    if (k < 0 || (size_t)k >= len - *used)
        return -1;
    *used += (size_t)k;
    return 0;
}

int sim_csv_metrics(const sim_result *r, int with_timing, char *buf, size_t len)
{
    int ok = r->status == SIM_OK;
    size_t used = 0;
    if (len)
        buf[0] = '\0';
    for (size_t i = 0; i < SIM_NMETRICS; i++) {
        int src = sim_metric_table[i].source;
        if (src == SIM_SRC_TIME && !with_timing)
            continue;
        /* a failed run keeps only what was asked for, and its time */
        double x = ok || src == SIM_SRC_IN || src == SIM_SRC_TIME ? sim_metric_get(&r->m, i)
                                                                  : (double)NAN;
        int digits = src == SIM_SRC_COUNT ? 15 : src == SIM_SRC_TIME ? 6 : 9;
        if (put(buf, len, &used, i > 0, digits, x))
            return -1;
    }
    return (int)used;
}

int sim_write_trajectory(FILE *f, const char *model, const trj_traj *t, int header)
{
    if (header) {
        fputs("model", f);
        for (int j = 0; j < TRJ_NCOL; j++)
            fprintf(f, ",%s", trj_columns[j]);
        fputc('\n', f);
    }
    for (size_t i = 0; i < t->n; i++) {
        const double *row = trj_row(t, i);
        fputs(model, f);
        fprintf(f, ",%.9g", row[0]);
        for (int j = 1; j < TRJ_NCOL; j++)
            fprintf(f, ",%.9g", row[j]);
        fputc('\n', f);
    }
    return ferror(f) ? -1 : 0;
}
