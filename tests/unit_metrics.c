/* unit_metrics.c - the saccade metrics (src/solve/metrics.c) on solutions known in
 * closed form, fed in coarse uneven steps so that every event lies inside a
 * step and must be found on the "interpolant" (here the exact function);
 * then on the real solvers: the metrics do not depend on the output grid or
 * on whether a trajectory is written, and agree with a 1 us grid. */
#include "check.h"
#include "solve/metrics.h"
#include "job/sim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A solution in closed form: q at t. */
typedef void (*exact_fn)(double t, double *q);

static int exact_eval(void *data, double t, double q[MET_NQ])
{
    ((exact_fn)data)(t, q);
    return 0;
}

/* Feed f from 0 to t_end in steps that cycle through uneven lengths. */
static void feed(exact_fn f, double t_end, met_values *m)
{
    static const double hs[] = {1.7e-3, 0.9e-3, 2.3e-3, 0.4e-3, 1.3e-3};
    met_acc a;
    double q[MET_NQ];
    met_init(&a);
    f(0.0, q);
    met_point(&a, 0.0, q, NULL, NULL);
    double t = 0.0;
    for (int i = 0; t < t_end; i++) {
        t = fmin(t + hs[i % 5], t_end);
        f(t, q);
        CHECK(met_point(&a, t, q, exact_eval, (void *)f) == 0, "met_point at %g", t);
    }
    CHECK(met_finish(&a, m) == 0, "met_finish");
}

/* Plain bisection, independent of the Brent search under test. */
static double bisect(double (*g)(double), double lo, double hi)
{
    double glo = g(lo);
    for (int i = 0; i < 200 && hi - lo > 1e-15; i++) {
        double mid = 0.5 * (lo + hi), gm = g(mid);
        if ((gm < 0) == (glo < 0))
            lo = mid, glo = gm;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* 1: the step response of an under-damped second-order system,
 * theta = 10 (1 - e^{-at} (cos bt + a/b sin bt)), w = 10 (a^2+b^2)/b e^{-at} sin bt:
 * the velocity peaks at atan(b/a)/b, reverses (a negative lobe of |w| > 20
 * after the first fall: the end is the first fall), theta peaks at pi/b.
 * The forces: Ft1 = 20 + 5 sin 50t (max 25 at pi/100), Ft2 = 20 - 3 sin 50t
 * (min 17 at pi/100, max 23 at 3 pi/100). */
static const double A_ = 50.0, B_ = 150.0;
static double th1(double t) { return 10 * (1 - exp(-A_ * t) * (cos(B_ * t) + A_ / B_ * sin(B_ * t))); }
static double w1(double t) { return 10 * (A_ * A_ + B_ * B_) / B_ * exp(-A_ * t) * sin(B_ * t); }
static void f1(double t, double *q)
{
    q[MET_TH] = th1(t);
    q[MET_W] = w1(t);
    q[MET_DW] = 10 * (A_ * A_ + B_ * B_) / B_ * exp(-A_ * t) * (B_ * cos(B_ * t) - A_ * sin(B_ * t));
    q[MET_F1] = 20 + 5 * sin(50 * t);
    q[MET_F2] = 20 - 3 * sin(50 * t);
    q[MET_DF1] = cos(50 * t);
    q[MET_DF2] = -cos(50 * t);
}
static double w1_up(double t) { return w1(t) - MET_THRESHOLD; }

static void test_damped(void)
{
    met_values m;
    feed(f1, 0.2, &m);
    double tp = atan(B_ / A_) / B_;
    CHECK_NEAR(m.t_peak, tp, 1e-9, "t_peak");
    CHECK_NEAR(m.peak_velocity, w1(tp), 1e-9, "peak velocity");
    double on = bisect(w1_up, 0.0, tp), end = bisect(w1_up, tp, M_PI / B_);
    CHECK_NEAR(m.onset, on, 1e-9, "onset");
    CHECK_NEAR(m.duration, end - on, 1e-9, "duration (end at the first fall)");
    CHECK_NEAR(m.amplitude, th1(end), 1e-9, "amplitude = theta(end)");
    CHECK_NEAR(m.final_position, th1(0.2), 1e-12, "final position");
    CHECK_NEAR(m.overshoot, th1(M_PI / B_) - th1(0.2), 1e-9, "overshoot at pi/b");
    CHECK_NEAR(m.glissade, th1(0.2) - th1(end), 1e-9, "glissade");
    CHECK_NEAR(m.skewness, (tp - on) / (end - on), 1e-7, "skewness");
    CHECK_NEAR(m.peak_force_ag, 25.0, 1e-12, "peak Ft1 inside a step");
    CHECK_NEAR(m.peak_force_ant, 23.0, 1e-12, "peak Ft2");
    CHECK_NEAR(m.min_force_ant, 17.0, 1e-12, "min Ft2");
}

/* 2: two velocity bumps, the second larger: the end is the fall after the
 * second (global) peak, not after the first.  w = g(t; 0.01, 300) + g(t - 0.06;
 * 0.01, 400) with g(t; s, v) = v e^{-(t/s)^2/2}, theta its integral. */
static double gb(double t, double v) { return v * exp(-0.5 * (t / 0.01) * (t / 0.01)); }
static double w2(double t) { return gb(t - 0.04, 300) + gb(t - 0.1, 400); }
static double th2(double t)
{
    double s = 0.01 * sqrt(M_PI / 2);
    return s * (300 * (erf((t - 0.04) / (0.01 * sqrt(2))) - erf(-4 / sqrt(2))) +
                400 * (erf((t - 0.1) / (0.01 * sqrt(2))) - erf(-10 / sqrt(2))));
}
static void f2(double t, double *q)
{
    q[MET_TH] = th2(t);
    q[MET_W] = w2(t);
    q[MET_DW] = -(t - 0.04) / 1e-4 * gb(t - 0.04, 300) - (t - 0.1) / 1e-4 * gb(t - 0.1, 400);
    q[MET_F1] = q[MET_F2] = 20;
    q[MET_DF1] = q[MET_DF2] = 0;
}
static double w2_up(double t) { return w2(t) - MET_THRESHOLD; }

static void test_later_peak(void)
{
    met_values m;
    feed(f2, 0.2, &m);
    CHECK_NEAR(m.t_peak, 0.1, 1e-6, "t_peak at the second bump");
    CHECK_NEAR(m.peak_velocity, w2(0.1) , 1e-6, "the second bump's peak");
    double on = bisect(w2_up, 0.0, 0.04), end = bisect(w2_up, 0.1, 0.2);
    CHECK_NEAR(m.onset, on, 1e-9, "onset before the first bump");
    CHECK_NEAR(m.duration, end - on, 1e-9, "end after the second bump");
    CHECK_NEAR(m.amplitude, th2(end), 1e-9, "amplitude");
}

/* 1 mirrored: a leftward saccade.  |dtheta| crosses 20 where dtheta crosses
 * -20; the spec's overshoot, max(theta) - final, is then theta(0) - final. */
static void f1m(double t, double *q)
{
    f1(t, q);
    q[MET_TH] = -q[MET_TH];
    q[MET_W] = -q[MET_W];
    q[MET_DW] = -q[MET_DW];
}

static void test_leftward(void)
{
    met_values m;
    feed(f1m, 0.2, &m);
    double tp = atan(B_ / A_) / B_;
    double on = bisect(w1_up, 0.0, tp), end = bisect(w1_up, tp, M_PI / B_);
    CHECK_NEAR(m.peak_velocity, w1(tp), 1e-9, "leftward: peak |velocity|");
    CHECK_NEAR(m.t_peak, tp, 1e-9, "leftward: t_peak");
    CHECK_NEAR(m.onset, on, 1e-9, "leftward: onset where dtheta falls through -20");
    CHECK_NEAR(m.duration, end - on, 1e-9, "leftward: end where dtheta rises through -20");
    CHECK_NEAR(m.amplitude, -th1(end), 1e-9, "leftward: amplitude");
    CHECK_NEAR(m.glissade, th1(end) - th1(0.2), 1e-9, "leftward: glissade");
    CHECK_NEAR(m.overshoot, th1(0.2), 1e-9, "leftward: overshoot = theta(0) - final (spec 8)");
}

/* Moving faster than the threshold from the first point: onset there. */
static void f1s(double t, double *q) { f1(t + 0.002, q); }

static void test_moving_at_start(void)
{
    met_values m;
    feed(f1s, 0.2, &m);
    CHECK(w1(0.002) > MET_THRESHOLD, "the shifted case starts above the threshold");
    CHECK_NEAR(m.onset, 0.0, 0.0, "onset at the first point");
}

/* 3: no movement: no onset, NaN duration, amplitude = final - initial. */
static void f3(double t, double *q)
{
    memset(q, 0, MET_NQ * sizeof *q);
    q[MET_TH] = 0.1 * t;
    q[MET_W] = 0.1;
    q[MET_F1] = q[MET_F2] = 20;
}

static int failing_eval(void *data, double t, double q[MET_NQ])
{
    (void)data, (void)t, (void)q;
    return 1;
}

static void test_edges(void)
{
    met_values m;
    feed(f3, 0.2, &m);
    CHECK(isnan(m.onset) && isnan(m.duration) && isnan(m.glissade) && isnan(m.skewness),
          "no movement: onset, duration, glissade, skewness NaN");
    CHECK_NEAR(m.amplitude, 0.02, 1e-15, "no movement: amplitude = final - initial");
    met_acc a;
    met_init(&a);
    CHECK(met_finish(&a, &m) == -1, "no point: met_finish -1");
    double q[MET_NQ];
    f1(0.0, q);
    met_point(&a, 0.0, q, NULL, NULL);
    f1(0.01, q);
    CHECK(met_point(&a, 0.01, q, failing_eval, NULL) == -1,
          "a failing interpolant is reported (a step with events)");
}

/* The real solvers: metrics independent of dt and of the trajectory, and
 * equal to what a 1 us grid shows. */
static void test_solvers(void)
{
    for (int k = 0; k < 2 * SIM_NMODELS; k++) {
        int m = k % SIM_NMODELS;
        sim_config c;
        char err[256];
        sim_config_defaults(&c);
        /* with a 50 % higher pulse the reduced model's agonist force peaks
         * inside a step where a rate formed from the algebraic u (outside the
         * error test) would put the peak 36 us early, 5e-5 gt low */
        if (k >= SIM_NMODELS)
            c.input.height_error = 0.5;
        CHECK(sim_config_finalize(&c, err, sizeof err) == SIM_OK, "finalize: %s", err);
        sim_result r0, r1, r2;
        sim_run(&c, m, &r0, NULL);
        c.dt = 1e-3;
        trj_traj *t = trj_new(1024);
        sim_run(&c, m, &r1, t);
        r0.m.cpu_seconds = r1.m.cpu_seconds = 0;
        CHECK(r0.status == SIM_OK && !memcmp(&r0.m, &r1.m, sizeof r0.m),
              "%s: metrics with no grid = with a 1 ms grid and a trajectory",
              sim_model_names[m]);
        c.dt = 1e-6;
        c.t_end = 0.06; /* the saccade and its forces; 60,001 rows */
        sim_run(&c, m, &r2, t);
        const sim_metrics *s = &r2.m;
        /* Each extremum against the 1 us grid (samples of the same solver
         * polynomials): never below the grid's best sample, and above it by
         * no more than the grid's local slope times dt.  A smooth peak is
         * missed by about q'' (0.5 us)^2 / 2; the reduced model's agonist
         * force peaks just after t2, where u is near zero and Ft'' is huge
         * (spec section 6), and there the grid misses by 1.3e-5 gt. */
        struct { const char *what; int col; double sign, cont; } ex[] = {
            {"peak velocity", TRJ_DTHETA, 1, s->peak_velocity},
            {"peak Ft1", TRJ_FT1, 1, s->peak_force_ag},
            {"peak Ft2", TRJ_FT2, 1, s->peak_force_ant},
            {"min Ft2", TRJ_FT2, -1, -s->min_force_ant},
        };
        for (size_t e = 0; e < sizeof ex / sizeof ex[0]; e++) {
            size_t ib = 0;
            for (size_t i = 1; i < t->n; i++)
                if (ex[e].sign * trj_row(t, i)[ex[e].col] > ex[e].sign * trj_row(t, ib)[ex[e].col])
                    ib = i;
            double g = ex[e].sign * trj_row(t, ib)[ex[e].col], slope = 0;
            if (ib > 0 && ib + 1 < t->n)
                slope = fmax(fabs(trj_row(t, ib)[ex[e].col] - trj_row(t, ib - 1)[ex[e].col]),
                             fabs(trj_row(t, ib + 1)[ex[e].col] - trj_row(t, ib)[ex[e].col]));
            CHECK(ex[e].cont >= g - 1e-9 && ex[e].cont - g <= slope + 1e-9,
                  "%s: %s %.10g vs 1 us grid %.10g (local change per sample %.3g)",
                  sim_model_names[m], ex[e].what, ex[e].cont, g, slope);
        }
        double on = NAN;
        for (size_t i = 1; i < t->n && isnan(on); i++) {
            const double *row = trj_row(t, i), *pr = trj_row(t, i - 1);
            if (fabs(row[TRJ_DTHETA]) > MET_THRESHOLD)
                on = pr[TRJ_T] + (MET_THRESHOLD - fabs(pr[TRJ_DTHETA])) /
                                     (fabs(row[TRJ_DTHETA]) - fabs(pr[TRJ_DTHETA])) * 1e-6;
        }
        double onset = s->t_peak - s->skewness * s->duration;
        CHECK(fabs(onset - on) < 1e-9, "%s: onset %.12g vs grid crossing %.12g",
              sim_model_names[m], onset, on);
        trj_free(t);
    }
}

/* The metric table (sim.h SIM_METRICS) against what the code writes: the
 * CSV headers name its columns in order (summary.csv's without the TIME
 * ones), a real run's CSV row has one field per column and each field is the
 * column's value, and every metric of the solution (MET_VALUES) is a column.
 * The figure names are checked in unit_figures.c. */
static size_t split(const char *line, char out[][64], size_t max)
{
    size_t n = 0;
    const char *p = line;
    for (;;) {
        const char *c = strchr(p, ',');
        size_t l = c ? (size_t)(c - p) : strlen(p);
        if (n < max) {
            snprintf(out[n], 64, "%.*s", (int)l, p);
        }
        n++;
        if (!c)
            return n;
        p = c + 1;
    }
}

static void test_metric_table(void)
{
    char cols[64][64], vals[64][64];
    size_t n = split(sim_csv_metrics_header(1), cols, 64);
    CHECK(n == SIM_NMETRICS, "simulate header: %zu columns, table %d", n, SIM_NMETRICS);
    for (size_t i = 0; i < n && i < SIM_NMETRICS; i++)
        CHECK(!strcmp(cols[i], sim_metric_table[i].name), "column %zu: header %s, table %s", i,
              cols[i], sim_metric_table[i].name);
    size_t k = 0, ntime = 0;
    n = split(sim_csv_metrics_header(0), cols, 64);
    for (size_t i = 0; i < SIM_NMETRICS; i++) {
        const sim_metric_info *c = &sim_metric_table[i];
        CHECK(c->unit && *c->unit, "%s has a unit", c->name);
        CHECK(sim_metric_find(c->name) == (int)i, "sim_metric_find(%s)", c->name);
        if (c->source == SIM_SRC_TIME) {
            ntime++;
            continue;
        }
        CHECK(k < n && !strcmp(cols[k], c->name), "summary header column %zu: %s", k, c->name);
        k++;
    }
    CHECK(n == SIM_NMETRICS - ntime && ntime == 1, "summary header: %zu columns", n);
    CHECK(sim_metric_find("no_such_metric") == -1, "unknown metric");

    /* a real run, row against table */
    sim_config c;
    char err[256], row[2048];
    sim_config_defaults(&c);
    CHECK(sim_config_finalize(&c, err, sizeof err) == SIM_OK, "finalize: %s", err);
    sim_result r;
    CHECK(sim_run(&c, SIM_COMPLETE, &r, NULL) == SIM_OK, "run: %s", r.message);
    CHECK(sim_csv_metrics(&r, 1, row, sizeof row) > 0, "csv row");
    n = split(row, vals, 64);
    CHECK(n == SIM_NMETRICS, "row: %zu fields", n);
    for (size_t i = 0; i < n && i < SIM_NMETRICS; i++) {
        /* printed to 9 significant digits, the CPU time to 6 */
        double v = strtod(vals[i], NULL), x = sim_metric_get(&r.m, i);
        double tol = sim_metric_table[i].source == SIM_SRC_TIME ? 1e-5 : 1e-8;
        CHECK(vals[i][0] && fabs(v - x) <= tol * fabs(x), "%s: CSV %s, value %.12g",
              sim_metric_table[i].name, vals[i], x);
    }
    CHECK(sim_metric_get(&r.m, (size_t)sim_metric_find("steps")) == (double)r.m.steps &&
              r.m.steps > 0, "a count column reads the long field");
    /* a failed run keeps the settings and its time, empties the rest */
    sim_result f = r;
    f.status = SIM_FAILSOLVER;
    CHECK(sim_csv_metrics(&f, 1, row, sizeof row) > 0, "failed row");
    n = split(row, vals, 64);
    for (size_t i = 0; i < n && i < SIM_NMETRICS; i++) {
        int src = sim_metric_table[i].source;
        CHECK((src == SIM_SRC_IN || src == SIM_SRC_TIME) == (vals[i][0] != 0),
              "failed row, %s: '%s'", sim_metric_table[i].name, vals[i]);
    }
    /* every metric of the solution is a column of the table */
#define CHECKV(name, ...) \
    CHECK(sim_metric_find(#name) >= 0 && sim_metric_table[sim_metric_find(#name)].source == \
          SIM_SRC_RUN, "%s is a RUN column", #name);
    MET_VALUES(CHECKV)
#undef CHECKV
}

/* The plausibility check: the smooth saccade of test 1 passes (its mean
 * speed over the 0.5 ms after the peak is within 1 % of the peak), and the
 * same motion with a one-step spike of dtheta (the reduced model's old
 * explicit-substep instability gave 1.2e8 deg/s with the position barely
 * moved) is refused with a message naming the peak. */
static void test_plausible(void)
{
    static const double hs[] = {1.7e-3, 0.9e-3, 2.3e-3, 0.4e-3, 1.3e-3};
    for (int spike = 0; spike < 2; spike++) {
        met_acc a;
        double q[MET_NQ], t = 0.0;
        met_init(&a);
        f1(0.0, q);
        met_point(&a, 0.0, q, NULL, NULL);
        for (int i = 0; t < 0.1; i++) {
            t = fmin(t + hs[i % 5], 0.1);
            f1(t, q);
            if (spike && i == 20)
                q[MET_W] = 1.2e8; /* a step end whose velocity the position does not show */
            /* a new piece there (eval NULL), as after a solver restart */
            met_point(&a, t, q, spike && (i == 20 || i == 21) ? NULL : exact_eval, (void *)f1);
        }
        char msg[256] = "";
        int bad = met_plausible(&a, msg, sizeof msg);
        if (!spike) {
            CHECK(bad == 0, "smooth saccade judged plausible (%s)", msg);
            CHECK(a.pk_mean > 0.99 * a.vmax, "mean speed after the peak %g vs peak %g", a.pk_mean,
                  a.vmax);
        } else {
            CHECK(bad == 1, "a one-step spike of 1.2e8 deg/s is implausible");
            CHECK(strstr(msg, "implausible") && strstr(msg, "1.2e+08"), "message: %s", msg);
        }
    }
}

int main(void)
{
    test_plausible();
    test_metric_table();
    test_damped();
    test_later_peak();
    test_leftward();
    test_moving_at_start();
    test_edges();
    test_solvers();
    return check_done("metrics");
}
