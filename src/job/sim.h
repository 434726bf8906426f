/* sim.h - one job: the configuration of a simulation and its results.
 *
 * A sim_config is everything a job needs: the parameters of each model (they
 * start equal; a study may override one model only), the neural input, the
 * time grid, the solver tolerances and which models to run.  sim_run() runs
 * one model of it and fills a sim_result (metrics, solver statistics, status)
 * and, when asked, a trajectory.
 *
 * Every setting can be reached by a dotted path (sim_set()), which is how
 * the command line, the study files and the sweeps name them:
 *   params.KEY            both models        (KEY of spec section 2)
 *   params.complete.KEY   complete model only
 *   params.reduced.KEY    reduced model only
 *   params[.MODEL].derive_tendon | derive_passive   true or false: derive the
 *                         tied constants (kte, ltc | kme, lmc) in
 *                         sim_config_finalize() (see plant/params.h)
 *   input.amplitude | input.pulse_width ("matched" allowed) | input.pulse_onset |
 *   input.pulse_ag | input.pulse_ant | input.step_ag | input.step_ant |
 *   input.initial ("thesis" | "equilibrium") | input.width_error (s) |
 *   input.height_error (relative; see input.h) | input.start (deg; see input.h)
 *   time.end | time.dt
 *   solver.rtol | solver.atol
 *
 * Return codes: 0 ok, > 0 a failed run that is reported as a row (SIM_FAIL*),
 * < 0 a bad configuration (SIM_E*). */
#ifndef SIM_SIM_H
#define SIM_SIM_H

#include <stdio.h>

#include "plant/input.h"
#include "plant/params.h"
#include "plant/traj.h"
#include "solve/metrics.h"

/* The models a job runs, in the order of their indices: X(ID, name), where
 * SIM_<ID> is the index, name the word the study files, the CSVs and the
 * figures use (sim_model_names), and mdl_<name> the row of plant/model.h
 * that integrates it.  A new model is a row here and its model_<name>.c. */
#define SIM_MODELS(X) X(COMPLETE, complete) X(REDUCED, reduced)

#define SIM_MODEL_ID(id, name) SIM_##id,
enum { SIM_MODELS(SIM_MODEL_ID) SIM_NMODELS };
#undef SIM_MODEL_ID
#define SIM_MASK(m) (1u << (m))
#define SIM_ALL_MODELS ((1u << SIM_NMODELS) - 1u)

enum {
    SIM_OK = 0,
    SIM_FAILSOLVER = 1,  /* the integrator gave up */
    SIM_FAILEQUIL = 2,   /* no step levels / equilibrium found */
    SIM_FAILMATCH = 3,   /* no matched pulse width found */
    SIM_ENOMEM = -1,
    SIM_EPATH = -2,      /* unknown setting path */
    SIM_EVALUE = -3      /* bad value for a setting */
};

typedef struct sim_config {
    prm_values prm[SIM_NMODELS]; /* finalized by sim_config_finalize() */
    inp_config input;
    double t_end; /* s */
    double dt;    /* output grid, s */
    double rtol, atol;
    unsigned models; /* SIM_MASK(m) of the models to run; default SIM_ALL_MODELS */
    int fault;       /* test-only fault switch, see sim.c */
    int dense_lin;   /* tests and bench only: SUNDIALS's dense LU (integrate.h) */
    int plain_vec;   /* tests and bench only: the library's vector kernels (integrate.h) */
} sim_config;

/* The metric columns of a result, in the order of the CSV (spec section
 * 8): the one list the sim_metrics fields, the CSV header and values and
 * the figures' metric names (sim_metric_table) are made from.  Rows as in
 * solve/metrics.h's MET_VALUES, X(name, type, source, unit, axis label,
 * display factor), with source
 *   IN     a setting echoed (kept in a failed run's row),
 *   RUN    read off the solution (met_values; empty in a failed row),
 *   COUNT  the solver's counts (itg_stats; empty in a failed row),
 *   TIME   CPU seconds (the simulate CSV only, not summary.csv).
 * A NULL axis label: not a figure metric. */
#define SIM_METRICS(X)                                                                  \
    X(amplitude_target, double, IN, "deg", NULL, 1)                                     \
    X(pulse_width, double, IN, "s", "Pulse width (ms)", 1000)                            \
    MET_VALUES(X)                                                                        \
    X(steps, long, COUNT, "1", NULL, 1)                                                  \
    X(rhs_calls, long, COUNT, "1", NULL, 1)                                              \
    X(jac_evals, long, COUNT, "1", NULL, 1)                                              \
    X(cpu_seconds, double, TIME, "s", NULL, 1)

typedef struct sim_metrics {
#define SIM_METRIC_FIELD(name, type, ...) type name;
    SIM_METRICS(SIM_METRIC_FIELD)
#undef SIM_METRIC_FIELD
} sim_metrics;

#define SIM_METRIC_ONE(...) +1
enum { SIM_NMETRICS = 0 SIM_METRICS(SIM_METRIC_ONE) };
#undef SIM_METRIC_ONE

enum { SIM_SRC_IN, SIM_SRC_RUN, SIM_SRC_COUNT, SIM_SRC_TIME };

/* A row of SIM_METRICS for code that walks the columns. */
typedef struct sim_metric_info {
    const char *name;
    const char *unit;  /* SI unit of the value, "1" for a number or a count */
    const char *label; /* a figure's axis label, NULL: not a figure metric */
    double scale;      /* value times scale is in the label's unit */
    int source;        /* SIM_SRC_* */
    size_t offset;     /* in sim_metrics */
    int is_long;       /* the field is a long (a count), else a double */
} sim_metric_info;

/* The SIM_NMETRICS rows, in CSV order. */
extern const sim_metric_info sim_metric_table[SIM_NMETRICS];

/* Column i of m as a double (counts converted exactly); i < SIM_NMETRICS. */
double sim_metric_get(const sim_metrics *m, size_t i);
/* The index of the column called name, or -1. */
int sim_metric_find(const char *name);

typedef struct sim_result {
    int model;      /* SIM_COMPLETE, SIM_REDUCED, ... */
    int status;     /* SIM_OK or SIM_FAIL* */
    char message[160];
    sim_metrics m;
    double step_ag, step_ant; /* the step levels used */
} sim_result;

extern const char *const sim_model_names[SIM_NMODELS];

/* The row of plant/model.h that integrates model m (m < SIM_NMODELS). */
struct mdl_model;
const struct mdl_model *sim_model_row(int m);
/* The index of the model called name (sim_model_names), or -1. */
int sim_model_find(const char *name);
/* A model name or "both" as a mask of models; 0 for any other word. */
unsigned sim_models_parse(const char *word);
/* The model names joined by ", " ("complete, reduced"), for messages. */
const char *sim_model_list(void);
/* The key of a parameter path "params.KEY" or "params.MODEL.KEY", and in
 * *model the model it is for (-1: every model); NULL for another path. */
const char *sim_param_key(const char *path, int *model);

/* Defaults: Table 4.1, 10 deg, 22 ms, t_end 0.2 s, dt 0.1 ms, both models. */
void sim_config_defaults(sim_config *c);

/* Set the setting at path from text (numbers, or the words "matched",
 * "thesis", "equilibrium" where they apply).  err gets a one-line message
 * naming the path.  Does not finalize. */
int sim_set(sim_config *c, const char *path, const char *text, char *err, size_t errlen);
/* The same with a number. */
int sim_set_number(sim_config *c, const char *path, double v, char *err, size_t errlen);
/* Is path a setting?  (For the study parser's "unknown key" messages.) */
int sim_path_valid(const char *path);
/* All the settable paths, for suggestions; *n receives the count. */
const char *const *sim_paths(size_t *n);

/* Cross-checks (dt <= t_end, pulse inside the run, ...) and prm_finalize()
 * of both models.  Returns SIM_EVALUE with a message naming the key. */
int sim_config_finalize(sim_config *c, char *err, size_t errlen);

/* Run one model.  traj, if not NULL, receives the sampled trajectory (it is
 * reset first).  Returns the result's status. */
int sim_run(const sim_config *c, int model, sim_result *res, trj_traj *traj);

/* CSV.  The simulate command's header is "model," followed by the metric
 * columns; summary.csv uses the same metric columns without the timing one
 * (cpu_seconds), so that it does not depend on the machine's load.
 * sim_csv_metrics_header() and sim_csv_metrics() write those columns (no
 * leading or trailing comma, no newline); the latter returns the length or
 * -1 when buf is too small.  Numbers are printed with %.9g, failed runs as
 * empty fields. */
const char *sim_csv_metrics_header(int with_timing);
int sim_csv_metrics(const sim_result *r, int with_timing, char *buf, size_t len);
/* Trajectory CSV rows for one model, with the header line when header != 0.
 * Returns 0, or -1 on a write error (errno set). */
int sim_write_trajectory(FILE *f, const char *model, const trj_traj *t, int header);

#endif
