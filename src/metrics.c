/* metrics.c - saccade metrics (spec section 8). */
#include "metrics.h"

#include <math.h>

#define AT(p, i) ((p)[(i) * s->stride])

/* Time where |v| crosses the threshold between samples i-1 and i. */
static double crossing(const met_series *s, size_t i)
{
    double v0 = fabs(AT(s->dtheta, i - 1)), v1 = fabs(AT(s->dtheta, i));
    double t0 = AT(s->t, i - 1), t1 = AT(s->t, i);
    if (v1 == v0)
        return t1;
    return t0 + (MET_THRESHOLD - v0) / (v1 - v0) * (t1 - t0);
}

static double theta_at(const met_series *s, double t, size_t i)
{
    /* linear between samples i-1 and i */
    double t0 = AT(s->t, i - 1), t1 = AT(s->t, i);
    double w = t1 > t0 ? (t - t0) / (t1 - t0) : 1.0;
    return AT(s->theta, i - 1) + w * (AT(s->theta, i) - AT(s->theta, i - 1));
}

int met_compute(const met_series *s, met_values *m)
{
    size_t n = s->n;
    if (n == 0)
        return -1;
    size_t ipk = 0;
    double vmax = -1.0, thmax = -INFINITY;
    m->peak_force_ag = -INFINITY;
    m->peak_force_ant = -INFINITY;
    m->min_force_ant = INFINITY;
    for (size_t i = 0; i < n; i++) {
        double v = fabs(AT(s->dtheta, i));
        if (v > vmax)
            vmax = v, ipk = i;
        thmax = fmax(thmax, AT(s->theta, i));
        m->peak_force_ag = fmax(m->peak_force_ag, AT(s->ft1, i));
        m->peak_force_ant = fmax(m->peak_force_ant, AT(s->ft2, i));
        m->min_force_ant = fmin(m->min_force_ant, AT(s->ft2, i));
    }
    m->peak_velocity = vmax;
    m->t_peak = AT(s->t, ipk);
    if (ipk > 0 && ipk + 1 < n) {
        double y0 = fabs(AT(s->dtheta, ipk - 1)), y1 = vmax, y2 = fabs(AT(s->dtheta, ipk + 1));
        double den = y0 - 2.0 * y1 + y2;
        if (den < 0.0) {
            double h = AT(s->t, ipk + 1) - AT(s->t, ipk);
            double x = 0.5 * (y0 - y2) / den; /* in [-1/2, 1/2] */
            m->peak_velocity = y1 - 0.25 * (y0 - y2) * x;
            m->t_peak += x * h;
        }
    }
    m->final_position = AT(s->theta, n - 1);
    m->overshoot = fmax(thmax - m->final_position, 0.0);

    m->onset = m->end = m->duration = m->skewness = m->glissade = NAN;
    m->theta_end = NAN;
    m->amplitude = m->final_position - AT(s->theta, 0);
    size_t ion = 0;
    for (size_t i = 0; i < n; i++)
        if (fabs(AT(s->dtheta, i)) > MET_THRESHOLD) {
            ion = i;
            break;
        }
    if (vmax <= MET_THRESHOLD)
        return 0;
    m->onset = ion > 0 ? crossing(s, ion) : AT(s->t, 0);
    for (size_t i = ipk + 1; i < n; i++)
        if (fabs(AT(s->dtheta, i)) < MET_THRESHOLD) {
            m->end = crossing(s, i);
            m->theta_end = theta_at(s, m->end, i);
            break;
        }
    if (isnan(m->end))
        return 0; /* still moving at t_end */
    m->duration = m->end - m->onset;
    m->amplitude = m->theta_end - AT(s->theta, 0);
    m->glissade = m->final_position - m->theta_end;
    m->skewness = m->duration > 0 ? (m->t_peak - m->onset) / m->duration : (double)NAN;
    return 0;
}
