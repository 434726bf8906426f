/* input.c - pulse-step neural input (spec section 4). */
#include "plant/input.h"

#include <math.h>

void inp_config_defaults(inp_config *c)
{
    c->amplitude = 10.0;
    c->start = 0.0;
    c->pulse_width = 0.022;
    c->matched = 0;
    c->pulse_onset = 0.0;
    c->pulse_ag = 1.0;
    c->pulse_ant = 0.0;
    c->step_ag = NAN;
    c->step_ant = NAN;
    c->initial = INP_INITIAL_THESIS;
    c->width_error = 0.0;
    c->height_error = 0.0;
}

int inp_edges(const inp_pulse *u, double t0, double tend, double e[2])
{
    int n = 0;
    if (u->t1 > t0 && u->t1 < tend)
        e[n++] = u->t1;
    if (u->t2 > t0 && u->t2 < tend && (n == 0 || u->t2 > e[0]))
        e[n++] = u->t2;
    return n;
}
