/* input.h - the neural input: a pulse-step on both muscles (spec section 4).
 *
 * inp_config is what a user states (amplitude, pulse width or "matched", the
 * levels; NAN step levels mean "solve them by reciprocal innervation", spec
 * section 7).  inp_pulse is the resolved signal the models read: every level
 * and both edge times known.  n(t) is discontinuous at t1 and t2; the
 * integrator stops at both edges and restarts there (inp_edges()). */
#ifndef INP_INPUT_H
#define INP_INPUT_H

enum { INP_INITIAL_THESIS = 0, INP_INITIAL_EQUILIBRIUM = 1 };

typedef struct inp_config {
    double amplitude;   /* size of the movement, deg (final position - start) */
    /* Where the eye rests before the pulse, deg (input.start; 0: primary
     * position, today's behaviour bit for bit).  Away from 0 the levels before
     * the pulse are the reciprocal-innervation levels that hold start, the
     * model starts at rest there (the equilibrium state, whatever initial
     * says: the printed state of 4.15/5.27 is for primary position only) and
     * the solved step levels hold start + amplitude. */
    double start;
    double pulse_width; /* s; ignored when matched */
    int matched;        /* pulse_width = matched (spec section 7) */
    double pulse_onset; /* t1, s */
    double pulse_ag;    /* agonist pulse height (1.0) */
    double pulse_ant;   /* antagonist pulse height (0.0) */
    double step_ag;     /* NAN: solved so the target is held; both NAN: by  */
    double step_ant;    /* reciprocal innervation; one NAN: the other holds it */
    int initial;        /* INP_INITIAL_THESIS or INP_INITIAL_EQUILIBRIUM */
    /* Deliberate errors of the pulse (figure 6.4), applied after the width is
     * matched and the step levels solved: the width becomes width +
     * width_error, the agonist pulse height pulse_ag (1 + height_error).
     * The height may exceed 1 here: that is the error being modelled. */
    double width_error;  /* s */
    double height_error; /* relative */
} inp_config;

typedef struct inp_pulse {
    double t1, t2;             /* pulse onset and end, s */
    double a0;                 /* level before t1, both muscles ... */
    double pulse_ag, pulse_ant;
    double step_ag, step_ant;
    double tau_act, tau_deact; /* s; tau_act before t2, tau_deact from t2 */
    /* ... plus these offsets, agonist and antagonist (input.start away from
     * 0; zero, as a zero-initialized inp_pulse has them, at primary
     * position).  Offsets rather than levels so that every existing
     * initializer keeps its meaning. */
    double pre_ag, pre_ant;
} inp_pulse;

/* Defaults of the simulate command: 10 deg, 22 ms, heights 1 and 0, step
 * levels solved, thesis initial state, onset 0, start 0. */
void inp_config_defaults(inp_config *c);

/* Neural input of muscle m (0 agonist, 1 antagonist) at time t. */
static inline double inp_n(const inp_pulse *u, int m, double t)
{
    if (t < u->t1)
        return u->a0 + (m == 0 ? u->pre_ag : u->pre_ant);
    if (t < u->t2)
        return m == 0 ? u->pulse_ag : u->pulse_ant;
    return m == 0 ? u->step_ag : u->step_ant;
}

/* Activation time constant at t (the thesis's time rule). */
static inline double inp_tau(const inp_pulse *u, double t)
{
    return t < u->t2 ? u->tau_act : u->tau_deact;
}

/* The discontinuity times of n(t) inside (t0, tend), sorted, into e[0..1];
 * returns how many. */
int inp_edges(const inp_pulse *u, double t0, double tend, double e[2]);

#endif
