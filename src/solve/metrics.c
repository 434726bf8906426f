/* metrics.c - saccade metrics of the continuous solution (spec section 8). */
#include "solve/metrics.h"

#include "plant/equil.h"

#include <math.h>
#include <stdio.h>

/* The event functions, in the order of metrics.h: each is a function of q
 * whose sign change inside a step is an event. */
enum { EV_UP, EV_DOWN, EV_DW, EV_W, EV_DF1, EV_DF2, EV_N };

static double event_fn(int k, const double *q)
{
    switch (k) {
    case EV_UP: return q[MET_W] - MET_THRESHOLD;   /* dtheta through +20 */
    case EV_DOWN: return q[MET_W] + MET_THRESHOLD; /* dtheta through -20 */
    case EV_DW: return q[MET_DW];
    case EV_W: return q[MET_W];
    case EV_DF1: return q[MET_DF1];
    default: return q[MET_DF2];
    }
}

void met_init(met_acc *a)
{
    a->points = 0;
    a->t = 0.0;
    for (int i = 0; i < MET_NQ; i++)
        a->q[i] = 0.0;
    a->theta0 = 0.0;
    a->vmax = -1.0;
    a->t_peak = NAN;
    a->onset = a->end = a->theta_end = NAN;
    a->thmax = a->f1max = a->f2max = -INFINITY;
    a->f2min = INFINITY;
    a->pk_theta = a->pk_mean = NAN;
}

/* A point of the solution as a candidate for every extremum. */
static void take(met_acc *a, double t, const double *q)
{
    double v = fabs(q[MET_W]);
    if (v > a->vmax) {
        a->vmax = v;
        a->t_peak = t;
        a->end = a->theta_end = NAN; /* the end is the first fall after the peak */
        a->pk_theta = q[MET_TH];
        a->pk_mean = NAN; /* measured again after the new peak */
    }
    a->thmax = fmax(a->thmax, q[MET_TH]);
    a->f1max = fmax(a->f1max, q[MET_F1]);
    a->f2max = fmax(a->f2max, q[MET_F2]);
    a->f2min = fmin(a->f2min, q[MET_F2]);
}

/* One event function on the step (t0, t1): the ends use the stored values,
 * so that the bracket Brent sees is the one the sign test saw. */
typedef struct search {
    met_eval eval;
    void *data;
    int k, failed;
    double t0, t1, g0, g1;
    double q[MET_NQ];
} search;

static double search_fn(double t, void *p)
{
    search *s = p;
    if (t == s->t0)
        return s->g0;
    if (t == s->t1)
        return s->g1;
    if (s->eval(s->data, t, s->q) != 0) {
        s->failed = 1;
        return 0.0; /* ends the search; met_point reports the failure */
    }
    return event_fn(s->k, s->q);
}

typedef struct event {
    double t;
    int k, rising; /* for the threshold events: |dtheta| rises through 20 */
    double q[MET_NQ];
} event;

int met_point(met_acc *a, double t, const double q[MET_NQ], met_eval eval, void *data)
{
    if (a->points == 0) {
        a->theta0 = q[MET_TH];
        if (fabs(q[MET_W]) > MET_THRESHOLD)
            a->onset = t;
    }
    event ev[EV_N];
    int nev = 0;
    if (eval && a->points > 0 && t > a->t) {
        for (int k = 0; k < EV_N; k++) {
            double g0 = event_fn(k, a->q), g1 = event_fn(k, q);
            if (!((g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0)))
                continue;
            search s = {eval, data, k, 0, a->t, t, g0, g1, {0}};
            double root;
            /* 1e-10 s: a crossing time to far below the grid, and an
             * extremum's value to v'' (1e-10 s)^2, nothing. */
            if (eq_brent(search_fn, &s, a->t, t, 1e-10, &root) != EQ_OK || s.failed) {
                if (s.failed)
                    return -1;
                continue; /* no bracket after all: the step-end values still count */
            }
            event *e = &ev[nev++];
            e->t = root;
            e->k = k;
            e->rising = k == EV_UP ? g0 < 0.0 : g0 > 0.0;
            if (root == t) {
                for (int i = 0; i < MET_NQ; i++)
                    e->q[i] = q[i];
            } else if (eval(data, root, e->q) != 0) {
                return -1;
            }
        }
        /* in time order: a new peak resets the end, a fall after it sets it */
        for (int i = 1; i < nev; i++)
            for (int j = i; j > 0 && ev[j].t < ev[j - 1].t; j--) {
                event tmp = ev[j];
                ev[j] = ev[j - 1];
                ev[j - 1] = tmp;
            }
        for (int i = 0; i < nev; i++) {
            event *e = &ev[i];
            take(a, e->t, e->q);
            if (e->k != EV_UP && e->k != EV_DOWN)
                continue;
            if (e->rising) {
                if (isnan(a->onset))
                    a->onset = e->t;
            } else if (isnan(a->end) && a->vmax > MET_THRESHOLD && e->t > a->t_peak) {
                a->end = e->t;
                a->theta_end = e->q[MET_TH];
            }
        }
    }
    take(a, t, q);
    /* the window after the peak closed in this step: theta there from the
     * step's polynomial (or linear between the step's ends) */
    double tw = a->t_peak + MET_PLAUS_WINDOW;
    if (isnan(a->pk_mean) && a->points > 0 && t >= tw && a->t_peak < t) {
        double th, qw[MET_NQ];
        if (eval && tw > a->t && tw < t && eval(data, tw, qw) == 0) {
            th = qw[MET_TH];
        } else {
            double t0 = fmax(a->t, a->t_peak), th0 = t0 == a->t_peak ? a->pk_theta : a->q[MET_TH];
            th = t > t0 ? th0 + (q[MET_TH] - th0) * (tw - t0) / (t - t0) : q[MET_TH];
        }
        a->pk_mean = fabs(th - a->pk_theta) / MET_PLAUS_WINDOW;
    }
    a->points++;
    a->t = t;
    for (int i = 0; i < MET_NQ; i++)
        a->q[i] = q[i];
    return 0;
}

int met_finish(const met_acc *a, met_values *m)
{
    if (a->points == 0)
        return -1;
    m->peak_velocity = a->vmax;
    m->t_peak = a->t_peak;
    m->peak_force_ag = a->f1max;
    m->peak_force_ant = a->f2max;
    m->min_force_ant = a->f2min;
    m->final_position = a->q[MET_TH];
    m->overshoot = fmax(a->thmax - m->final_position, 0.0);
    m->onset = m->end = m->duration = m->skewness = m->glissade = NAN;
    m->theta_end = NAN;
    m->amplitude = m->final_position - a->theta0;
    if (a->vmax <= MET_THRESHOLD)
        return 0;
    m->onset = a->onset;
    if (isnan(a->end))
        return 0; /* still moving at t_end */
    m->end = a->end;
    m->theta_end = a->theta_end;
    m->duration = m->end - m->onset;
    m->amplitude = m->theta_end - a->theta0;
    m->glissade = m->final_position - m->theta_end;
    m->skewness = m->duration > 0 ? (m->t_peak - m->onset) / m->duration : (double)NAN;
    return 0;
}

int met_plausible(const met_acc *a, char *msg, size_t len)
{
    if (!(a->vmax > MET_THRESHOLD) || isnan(a->pk_mean))
        return 0;
    if (a->pk_mean >= MET_PLAUS_RATIO * a->vmax)
        return 0;
    snprintf(msg, len,
             "implausible solution: peak velocity %.6g deg/s at t = %.6g s, but the eye moved "
             "at %.6g deg/s on average over the next %g ms (a solver artefact)",
             a->vmax, a->t_peak, a->pk_mean, MET_PLAUS_WINDOW * 1e3);
    return 1;
}
