/* study.h - declarative study files: parse, validate, expand into jobs.
 *
 * A study file (YAML, read with libfyaml) says what to simulate: base
 * settings for every job and, optionally, a sweep that expands into many
 * jobs.  study_load() reads a file, checks every key and value, expands the
 * sweep and finalizes every job's sim_config, so that when it returns 0
 * nothing is left to reject: the runner may create out/<name>/ only then.
 *
 * ---- the format ------------------------------------------------------------
 *
 *   name: amplitude-sweep          required; [a-z0-9-]+ (first a-z or 0-9),
 *                                  at most 64 characters; out/<name>/
 *   title: "10 vs 25 deg saccades" required; one line, at most 256 bytes
 *   description: "free text"       optional; any text
 *   notes: |                       optional; text for the report: Markdown-ish
 *     First paragraph ...          paragraphs, a blank line between; tabs and
 *                                  line breaks but no other control characters,
 *     Second paragraph ...         at most STUDY_MAX_NOTES_BYTES (64 KiB)
 *   models: [complete, reduced]    optional, default both; non-empty, no repeats
 *   max_jobs: 10000                optional, integer in [1, STUDY_JOBS_HARD_LIMIT];
 *                                  a larger expansion is an error unless forced
 *   time:   {end: 0.2, dt: 0.0001}       optional: time.end, time.dt (s)
 *   solver: {rtol: 1e-8, atol: 1e-9}     optional
 *   params:                        optional: parameters of spec section 2
 *     Bpm: 0.06                    both models          (path params.Bpm)
 *     complete: {M: 0.5}           the complete model   (params.complete.M)
 *     reduced: {Bg_reduced: 0.2}   the reduced model    (params.reduced.Bg_reduced)
 *     derive_tendon: true          true | false (default): kte, ltc from ks, ktl,
 *                                  Ftc, lts by spec section 2's relations;
 *                                  derive_passive: kme, lmc from kpm, kml, Fmc,
 *                                  lms (plant/params.h); a derived constant set
 *                                  too is refused at its line
 *   input:                         optional: amplitude, pulse_width (a number or
 *                                  matched), pulse_onset, pulse_ag, pulse_ant,
 *                                  step_ag, step_ant, initial (thesis|equilibrium),
 *                                  width_error (s), height_error (relative): the
 *                                  input.* paths of sim_set(), as time: and solver:
 *   sweep:                         optional; if present, grid and/or zip
 *     grid:                        cartesian product, first key slowest
 *       input.amplitude: [10, 25]
 *     zip:                         advance together; all the same length
 *       params.M:   {from: 0.25, to: 1.5, steps: 6}
 *       params.Bpm: {from: 0.01, to: 0.10, steps: 6, scale: log}
 *   fit:                           optional: fit recordings instead of sweeping
 *                                  (issue 14; see "the fit section" below)
 *   outputs:                       optional
 *     trajectories: true           default false
 *     figures:                     a non-empty list of mappings; each needs
 *       - {kind: four-panel, name: fig-6-1, select: {input.amplitude: 10}}
 *                                  kind and name ([A-Za-z0-9_.-]+, unique); title
 *                                  optional; every other key is kept loosely
 *                                  typed (study_opt) for the figure module.
 *
 * Optional sections (time, solver, params, params.complete, params.reduced,
 * input, outputs) may be empty or null.  sweep, grid and zip may not: a sweep
 * that sweeps nothing is a mistake.
 *
 * Values.  A number is a plain (unquoted) decimal YAML 1.2 number: 10, -2.5,
 * 1e-8, .5, and the special values .inf, -.inf, .nan, which the range checks
 * then reject with the key named (so does 1e999, read as inf).  A quoted "10"
 * is a string, not a number; 0x10 and 1_000 are not numbers either.  Words
 * (matched, thesis, equilibrium) may be plain or quoted.  Booleans: true,
 * false (also True/TRUE/False/FALSE).  YAML aliases (*x) and tags (!!str) are
 * refused; anchors are allowed and ignored.  One YAML document per file, in
 * UTF-8 of printable characters (YAML 1.2, 5.1): other bytes are refused
 * before libfyaml sees them.
 *
 * Sweep entries.  The key is any path that sim_set() accepts (see sim.h:
 * params.KEY, params.complete.KEY, input.amplitude, time.dt, ...).  The value
 * is either a non-empty list of values (numbers, or words where the path
 * admits them), or a range {from, to, steps, scale}: steps an integer >= 1
 * (1 means just `from`), scale linear (default) or log (needs from, to > 0).
 * Linear values are from + i (to - from) / (steps - 1), log values are
 * exp(log from + i (log to - log from) / (steps - 1)); in both the first value
 * is exactly `from` and the last exactly `to`.  A path may appear once in the
 * sweep (grid and zip together); it may also be set in the base sections, in
 * which case the sweep overrides it.
 *
 * Jobs.  No sweep: one job.  Otherwise njobs = (product of the grid lengths)
 * x (the zip length); the job index runs with the zip fastest, then the grid
 * keys from last to first (the first grid key slowest).  Each job's sim_config
 * is: sim_config_defaults(); the base settings (time, solver, params for both
 * models, then the per-model params, then input; models); the job's swept
 * values (params.KEY paths first, then the others, so that a per-model path
 * wins over a both-model one); sim_config_finalize().  A job whose finalize
 * fails makes the whole study invalid (STUDY_EVALUE), reported at the sweep
 * value (or base setting) the message names, with the job number.
 *
 * ---- the fit section (issue 14) -------------------------------------------
 *
 * A study with fit: fits the models to the saccades of an eye-tracker
 * recording instead of running forward jobs (no sweep: a sweep and a fit
 * together are an error).  The base settings (params, input, solver, models)
 * are the starting point and the fixed settings of every fit.
 *
 *   fit:
 *     recording:                   required
 *       file: ../data/rec.csv      required; relative to the study file's folder
 *       time: n                    the time column, or
 *       rate: 1000                 Hz, for a file without one (exactly one of them)
 *       time_unit: ms              s (default) or ms
 *       x: x                       required: the horizontal position column
 *       y: y                       optional columns: vertical position,
 *       validity: val                validity flag (valid_value: 0 default),
 *       target: xT                   target position
 *       unit: deg                  deg (default) or px; px needs
 *       screen: {width_px: 1920, width_cm: 47.4, height_px: 1080, distance_cm: 55}
 *     labels: {column: lab, saccade: 2}   optional: saccades from the labels,
 *                                  else the velocity detector
 *     detect: {threshold: 30, min_duration: 0.01, min_amplitude: 0.5,
 *              merge_gap: 0.01, half_width: 0.004, margin_before: 0.02,
 *              margin_after: 0.08}  optional, each > 0 (s, deg, deg/s);
 *                                  absent keys: the detector's defaults
 *     free:                        optional; default the four controller
 *       input.pulse_ag: [0.05, 1.5]  settings with default bounds; KEY: null
 *       input.pulse_width: null      (default bounds) or [LO, HI], LO < HI;
 *                                  input.pulse_ag above 1 only when its HI says
 *     shared: [params.Fmax, params.tau_act]   optional: a subject fit, these
 *                                  params.* settings common to every saccade
 *                                  (a list of keys, or a mapping as free:)
 *     max_iter: 100                optional, of the solver
 *
 * Keys of free: and shared: must be settings (sim.h paths; not input.initial,
 * input.start, time.*, solver.*), each at most once over both.  Bounds are
 * checked through sim_set() (HI of input.pulse_ag may exceed 1, up to 5).
 * The recording itself is read when the study runs, before anything is
 * written: a bad file is an error naming it and the row.
 *
 * ---- errors ----------------------------------------------------------------
 *
 * Every message is one line, without a newline:
 *     FILE:LINE:COL: key 'KEY': MESSAGE
 * LINE and COL are 1-based; KEY is the dotted path of the offending entry
 * (sweep.zip.params.Bpm, outputs.figures[0].kind, list items as KEY[i],
 * counted from 0).  Unknown keys carry the nearest valid names ("did you mean
 * 'a' or 'b'?").  Syntax errors reported by libfyaml come out as
 *     FILE:LINE:COL: syntax error: MESSAGE
 * (libfyaml itself prints nothing).  Errors that have no position:
 *     FILE: cannot read: REASON     FILE: larger than N bytes     FILE: out of memory
 *
 * Return codes (by sign, as everywhere): 0 ok, < 0 error, STUDY_E*.
 * The parser never aborts on out-of-memory: it reports STUDY_ENOMEM.
 */
#ifndef STUDY_STUDY_H
#define STUDY_STUDY_H

#include <stddef.h>
#include <stdio.h>

#include "job/sim.h"
#include "sens/morris.h"
#include "sens/sobol.h"

enum {
    STUDY_OK = 0,
    STUDY_EIO = -1,     /* the file cannot be read */
    STUDY_ESYNTAX = -2, /* not valid YAML (or aliases, tags, several documents) */
    STUDY_ESCHEMA = -3, /* unknown, missing or duplicate key, wrong type, empty list */
    STUDY_EVALUE = -4,  /* a value out of range, or a job that fails sim_config_finalize() */
    STUDY_ELIMIT = -5,  /* more jobs than max_jobs (unless forced), or a hard limit */
    STUDY_ENOMEM = -6   /* out of memory */
};

#define STUDY_DEFAULT_MAX_JOBS 10000L
/* Even a forced study may not expand further (each job holds a sim_config,
 * about 0.7 kB: a million jobs take 0.7 GB).  The fuzz build lowers it
 * (-DSTUDY_JOBS_HARD_LIMIT=20000L) so that each input stays fast. */
#ifndef STUDY_JOBS_HARD_LIMIT
#define STUDY_JOBS_HARD_LIMIT 1000000L
#endif
/* study_load() refuses larger files. */
#define STUDY_MAX_FILE_BYTES (4L << 20)
/* The most text a study's notes may hold. */
#define STUDY_MAX_NOTES_BYTES (64L << 10)

/* A loosely typed option of a figure: a scalar, a list or a mapping, kept as
 * written so that the figure module can validate it and report errors at its
 * position (with study_errorf()). */
enum { STUDY_OPT_SCALAR = 0, STUDY_OPT_LIST = 1, STUDY_OPT_MAP = 2 };
typedef struct study_opt {
    char *key;               /* name in the enclosing mapping; NULL for list items */
    char *path;              /* dotted path for messages: outputs.figures[0].select */
    int type;                /* STUDY_OPT_* */
    char *text;              /* SCALAR: the text as written ("" when empty); else NULL */
    int quoted;              /* SCALAR: written in quotes (so a string, never a number) */
    size_t n;                /* LIST, MAP: number of items */
    struct study_opt *items; /* LIST: the values; MAP: the entries (key set) */
    int line, col;           /* 1-based position of the value */
} study_opt;

typedef struct study_figure {
    char *kind;      /* required, as written */
    char *name;      /* required, [A-Za-z0-9_.-]+, unique in the study */
    char *title;     /* may be NULL */
    int line, col;   /* of the figure's mapping */
    size_t nopts;    /* the other keys, in file order */
    study_opt *opts; /* each with key set */
} study_figure;

/* The designs of a sweep, one for each key under sweep:.  A grid makes
 * each of its axes a digit of the job index; the axes of a point design
 * (zip) advance together, one digit for them all.  The digits come in the
 * order of this enum, the first slowest.
 *
 * Adding a design (the sensitivity designs, Sobol and Morris, will come
 * this way): one value here, before STUDY_NAXIS_KINDS; one row in
 * axis_kinds[] in src/study/sweep.c (its key under sweep:, product or
 * point, its expand function); and the expand function, in sweep.c, which
 * reads the design's mapping and appends its axes with every value. */
typedef enum study_axis_kind {
    STUDY_AXIS_GRID = 0, /* sweep.grid: cartesian product, first key slowest */
    STUDY_AXIS_ZIP = 1,  /* sweep.zip: advance together, all the same length */
    STUDY_AXIS_SOBOL = 2,  /* sweep.sobol: Saltelli's design, job i = design row i */
    STUDY_AXIS_MORRIS = 3, /* sweep.morris: Morris trajectories, job i = design row i */
    STUDY_NAXIS_KINDS
} study_axis_kind;

/* One swept setting (an "axis" of the expansion). */
typedef struct study_axis {
    char *path;           /* sim_set() path, e.g. "input.amplitude" */
    study_axis_kind kind; /* the design it comes from */
    size_t n;             /* number of values, >= 1 */
    double *value;        /* n values; NAN for words */
    char **text;          /* n values as text: numbers with %.10g, words as written */
    int line, col;        /* of the entry's key in the file */
} study_axis;

typedef struct study_job {
    size_t index;        /* 0-based */
    char id[16];         /* 1-based, zero-padded to max(3, digits of njobs): "007" */
    sim_config cfg;      /* finalized */
    char **swept_text;   /* nswept entries, parallel to study.swept_paths (NULL if none) */
    double *swept_value; /* nswept entries; NAN for words (NULL if none) */
} study_job;

/* A fitted setting of a fit study: bounds NAN for the defaults (fit.h). */
typedef struct study_fit_param {
    char *key;      /* a sim.h path */
    double lo, hi;
    int line, col;  /* of the key */
} study_fit_param;

/* The fit: section (above).  Detector options NAN where not given. */
typedef struct study_fit {
    char *file;          /* as written */
    char *path;          /* relative to the study file's folder (or as written when absolute) */
    char *time_col;      /* NULL: samples 1/rate apart */
    double rate;         /* Hz, > 0 when time_col is NULL */
    int time_ms;
    char *x_col, *y_col, *valid_col, *target_col; /* y, valid, target may be NULL */
    double valid_value;
    int unit_px;
    double width_px, width_cm, height_px, distance_cm; /* unit px */
    char *label_col;     /* NULL: detect by velocity */
    double label_value;
    double threshold, min_duration, min_amplitude, merge_gap, half_width, margin_before,
        margin_after;
    size_t nfree;        /* 0: the defaults */
    study_fit_param *free;
    size_t nshared;      /* > 0: a subject fit */
    study_fit_param *shared;
    long max_iter;       /* 0: default */
    int line, col;       /* of the fit: section */
} study_fit;
/* ---- global sensitivity (issue 13) -------------------------------------------
 * A sweep whose design is sobol or morris (alone: no grid or zip beside it,
 * so that job i is design row i):
 *
 *   sweep:
 *     sobol:                      or  morris:
 *       N: 512                          trajectories: 50   (r >= 2)
 *       second_order: false             levels: 4          (even, default 4)
 *       scramble: false                 pool: 200          (optional: draw pool,
 *       seed: 1                                             keep the r that spread
 *       params:                                             most, Campolongo 2007)
 *         params.M:   {from: 0.5, to: 1.0}                 seed: 1
 *         params.Bpm: {from: 0.04, to: 0.08, scale: log}   params: {same form}
 *   analysis:                     optional (only with sobol or morris)
 *     metrics: [peak_velocity, duration]   default: every metric read off the
 *                                          solution (SIM_SRC_RUN, in table order)
 *     bootstrap: 1000             resamples for the intervals (0: none)
 *     confidence: 0.95            in (0, 1)
 *     drop_failed: false          true: leave out base rows (trajectories) with
 *                                 a failed run or an undefined metric, counted
 *
 * N: 1..SENS_SOBOL_MAX_N, a power of two recommended (otherwise a warning,
 * study.warning); the number of params D: 1..SENS_SOBOL_MAX_D (20, GSL's
 * Sobol generator has 40 dimensions and the design needs 2D); Morris
 * 1..SENS_MORRIS_MAX_D.  A parameter path is params.KEY, params.MODEL.KEY
 * or input.KEY (a number; not input.initial), each range {from, to, scale}
 * with from < to (scale log: both > 0).  The seed (default 1) is the
 * bootstrap's and, with scramble or morris, the design's: the same file
 * gives the same jobs wherever it is loaded (shards, --resume, MPI), since
 * the design depends on the file alone.  Jobs: N (D + 2), N (2D + 2) with
 * second order, r (D + 1) for Morris; the parameter values are the axes'
 * values (study.axes[0..D), kind STUDY_AXIS_SOBOL/MORRIS), row by row. */
typedef struct study_sens {
    study_axis_kind method;  /* STUDY_AXIS_SOBOL or STUDY_AXIS_MORRIS */
    size_t D;                /* parameters: study.axes[0..D), the same order */
    sens_param *range;       /* D ranges */
    sens_sobol_cfg sobol;    /* method SOBOL */
    sens_morris_cfg morris;  /* method MORRIS */
    sens_sobol_design *sobol_design;   /* method SOBOL, else NULL */
    sens_morris_design *morris_design; /* method MORRIS, else NULL */
    size_t nmetrics;         /* analysis.metrics: indices into sim_metric_table */
    int metric[SIM_NMETRICS];
    sens_opts opts;          /* bootstrap, confidence, drop_failed; seed = the design's */
    int line, col;           /* of the design's key (sweep.sobol / sweep.morris) */
} study_sens;

/* Everything a study points to (strings, axes, jobs, their swept_text and
 * swept_value arrays, figures and options) is owned by the study and lives
 * until study_free(): never free the parts. */
typedef struct study {
    char *name;        /* [a-z0-9-]+ */
    char *title;
    char *description; /* NULL when absent */
    char *notes;       /* NULL when absent or null: paragraphs for the report, as written */
    char *path;        /* the file name given to study_load() (or the message name) */
    unsigned models;   /* SIM_MASK() bits */
    long max_jobs;
    /* Defaults plus the base settings, before the sweep.  NOT finalized (its
     * derived parameter values are stale): use the jobs' cfg to run. */
    sim_config base;
    size_t nswept;       /* swept settings, in job-expansion order: by kind, in file order */
    char **swept_paths;  /* nswept paths (the same strings as axes[k].path) */
    study_axis *axes;    /* nswept axes */
    size_t ngrid;        /* axes[0..ngrid) are the grid's (kind STUDY_AXIS_GRID) */
    size_t njobs;        /* >= 1 */
    study_job *jobs;
    int trajectories;    /* outputs.trajectories */
    size_t nfigures;
    study_figure *figures;
    study_fit *fit;      /* the fit: section, NULL without one */
    study_sens *sens;    /* a sobol or morris sweep, else NULL */
    char *warning;       /* NULL, or one line the command line prints after loading
                            (a Sobol N that is not a power of two) */
} study;

/* Read, validate and expand the study file at path.  force != 0 lifts the
 * max_jobs limit (not STUDY_JOBS_HARD_LIMIT).  On success *out receives a
 * study the caller owns (free with study_free()) and 0 is returned; on
 * failure *out is NULL, err receives the one-line message (err may be NULL,
 * errlen may be 0) and the STUDY_E* code is returned.  Writes nothing
 * anywhere, prints nothing. */
int study_load(const char *path, int force, study **out, char *err, size_t errlen);

/* The same from memory: text[0..len) need not be NUL-terminated and may hold
 * any bytes (at most STUDY_MAX_FILE_BYTES); name is used in the messages and
 * as study.path. */
int study_load_string(const char *name, const char *text, size_t len, int force, study **out,
                      char *err, size_t errlen);

/* Read the file at path into memory in one pass, as study_load() does (so a
 * FIFO or a process substitution works), at most STUDY_MAX_FILE_BYTES.  On
 * success *text receives a malloc'ed copy of the *len bytes, NUL-terminated
 * (the caller frees it), and 0 is returned.  On failure *text is NULL, err
 * receives "FILE: cannot read: REASON", "FILE: larger than N bytes" or
 * "FILE: out of memory", and STUDY_EIO, STUDY_ELIMIT or STUDY_ENOMEM is
 * returned.  study_read_file() then study_load_string(path, text, len, ...)
 * is study_load(), message for message: the way to hash and parse the same
 * bytes of a file that may not be read twice. */
int study_read_file(const char *path, char **text, size_t *len, char *err, size_t errlen);

/* Frees everything the study owns.  Accepts NULL. */
void study_free(study *s);

/* Static text for a STUDY_E* code. */
const char *study_strerror(int code);

/* List dir/ *.yaml sorted by file name, one line each to out:
 *     NAME  TITLE
 * A file that does not load is listed as "FILE  error: MESSAGE"; one that
 * only exceeds max_jobs as "NAME  TITLE  (N jobs: more than max_jobs M, needs
 * force)".  Each file is read once.  Returns 0 when every file loaded, the number of broken files
 * (> 0) otherwise, STUDY_EIO (errno set) when dir cannot be read, and
 * STUDY_ENOMEM. */
int study_list(const char *dir, FILE *out);

/* ---- for the modules that read the loosely typed options ---------------- */

/* The option named key among items[0..n) (a MAP's items or a figure's opts),
 * or NULL. */
const study_opt *study_opt_find(const study_opt *items, size_t n, const char *key);
/* A figure's option, or NULL. */
const study_opt *study_figure_opt(const study_figure *f, const char *key);
/* Read a SCALAR option as a number with the parser's rules (plain YAML 1.2
 * numbers, .inf, .nan).  Returns 0 and sets *v, or -1 when o is not a number. */
int study_opt_number(const study_opt *o, double *v);
/* Format an error like the parser's: "FILE:LINE:COL: key 'KEY': MESSAGE"
 * (key may be NULL or empty: no key part).  Returns err. */
char *study_errorf(char *err, size_t errlen, const char *file, int line, int col,
                   const char *key, const char *fmt, ...) __attribute__((format(printf, 7, 8)));

/* Test-only fault switch: the n-th allocation of the parser from now on
 * (counting from 0) fails, once; n < 0 switches it off.  Returns how many
 * allocations were still to go before the failure (< 0: none pending).
 * libfyaml's own allocations are not counted. */
long study_test_fail_alloc(long n);

#endif
