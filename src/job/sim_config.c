/* sim_config.c - a job's settings: defaults, setting by dotted path, checks. */
#include "job/sim.h"
#include "plant/curves.h"
#include "util/util.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stddef.h>
#include <string.h>

#define MODEL_NAME(id, name) #name,
const char *const sim_model_names[SIM_NMODELS] = {SIM_MODELS(MODEL_NAME)};
#undef MODEL_NAME

/* The metric table (SIM_METRICS) and its lookup live here, with the other
 * tables of names, so that the study parser (and its fuzzer) can check
 * metric names without linking the solvers. */
#define INFO(name, type, src, unit, label, scale)                                      \
    {#name, unit, label, scale, SIM_SRC_##src, offsetof(sim_metrics, name), IS_LONG_##type},
#define IS_LONG_long 1
#define IS_LONG_double 0
const sim_metric_info sim_metric_table[SIM_NMETRICS] = {SIM_METRICS(INFO)};
#undef INFO
#undef IS_LONG_long
#undef IS_LONG_double

int sim_metric_find(const char *name)
{
    for (int i = 0; i < SIM_NMETRICS; i++)
        if (!strcmp(sim_metric_table[i].name, name))
            return i;
    return -1;
}

int sim_model_find(const char *name)
{
    for (int m = 0; m < SIM_NMODELS; m++)
        if (!strcmp(name, sim_model_names[m]))
            return m;
    return -1;
}

unsigned sim_models_parse(const char *word)
{
    int m = sim_model_find(word);
    if (m >= 0)
        return SIM_MASK(m);
    return strcmp(word, "both") ? 0u : SIM_ALL_MODELS;
}

const char *sim_model_list(void)
{
    static char list[SIM_NMODELS * 32];
    if (!list[0])
        for (int m = 0, u = 0; m < SIM_NMODELS; m++)
            u += snprintf(list + u, sizeof list - (size_t)u, "%s%s", m ? ", " : "",
                          sim_model_names[m]);
    return list;
}

void sim_config_defaults(sim_config *c)
{
    memset(c, 0, sizeof *c);
    for (int m = 0; m < SIM_NMODELS; m++)
        prm_defaults(&c->prm[m]);
    inp_config_defaults(&c->input);
    c->t_end = 0.2;
    c->dt = 1e-4;
    /* Halving both moves the 10 deg peak velocity by 5e-6 (complete) and
     * 1.2e-6 (reduced) relative, against the 1e-4 the accuracy goal allows (over the
     * main-sequence study, 1-33 deg: 4.5e-5 and 1.2e-5), and at 10 deg every
     * metric is within 3e-6 relative, 1e-5 deg, 3e-5 gt and 1.1e-6 s (t_peak;
     * the duration 1e-7 s) of a run at rtol 1e-10 (tests/unit_model.c).
     * 1e-6 and 1e-8 took 40 % and 65 % more steps (README, Integration). */
    c->rtol = 1e-5;
    c->atol = 1e-7;
    c->models = SIM_ALL_MODELS;
}

/* Non-parameter settings, with their admissible ranges. */
enum { K_POS, K_NONNEG, K_ANY, K_UNIT };
typedef struct setting {
    const char *path;
    int kind;
} setting;
static const setting settings[] = {
    {"input.amplitude", K_ANY},    {"input.pulse_width", K_POS}, {"input.pulse_onset", K_NONNEG},
    {"input.pulse_ag", K_UNIT},    {"input.pulse_ant", K_UNIT},  {"input.step_ag", K_UNIT},
    {"input.step_ant", K_UNIT},    {"input.initial", K_ANY},     {"input.width_error", K_ANY},
    {"input.height_error", K_ANY},     {"time.end", K_POS},          {"input.start", K_ANY},
    {"time.dt", K_POS},            {"solver.rtol", K_POS},       {"solver.atol", K_POS},
};
#define NSETTINGS (sizeof settings / sizeof settings[0])

static double *setting_slot(sim_config *c, const char *path)
{
    if (!strcmp(path, "input.amplitude")) return &c->input.amplitude;
    if (!strcmp(path, "input.pulse_width")) return &c->input.pulse_width;
    if (!strcmp(path, "input.pulse_onset")) return &c->input.pulse_onset;
    if (!strcmp(path, "input.pulse_ag")) return &c->input.pulse_ag;
    if (!strcmp(path, "input.pulse_ant")) return &c->input.pulse_ant;
    if (!strcmp(path, "input.step_ag")) return &c->input.step_ag;
    if (!strcmp(path, "input.step_ant")) return &c->input.step_ant;
    if (!strcmp(path, "input.width_error")) return &c->input.width_error;
    if (!strcmp(path, "input.height_error")) return &c->input.height_error;
    if (!strcmp(path, "input.start")) return &c->input.start;
    if (!strcmp(path, "time.end")) return &c->t_end;
    if (!strcmp(path, "time.dt")) return &c->dt;
    if (!strcmp(path, "solver.rtol")) return &c->rtol;
    if (!strcmp(path, "solver.atol")) return &c->atol;
    return NULL;
}

const char *sim_param_key(const char *path, int *model)
{
    if (strncmp(path, "params.", 7) != 0)
        return NULL;
    const char *k = path + 7;
    *model = -1;
    for (int m = 0; m < SIM_NMODELS; m++) {
        size_t len = strlen(sim_model_names[m]);
        if (!strncmp(k, sim_model_names[m], len) && k[len] == '.') {
            *model = m;
            return k + len + 1;
        }
    }
    return k;
}

/* params.KEY, params.MODEL.KEY: which models (a mask), and KEY. */
static const char *param_target(const char *path, unsigned *mask)
{
    int m = -1;
    const char *k = sim_param_key(path, &m);
    *mask = m < 0 ? SIM_ALL_MODELS : SIM_MASK(m);
    return k;
}

/* Room for the parameter paths: params.KEY and params.MODEL.KEY per key
 * (and per switch). */
#define MAXKEYS 40
#define PER_KEY (1 + SIM_NMODELS)

const char *const *sim_paths(size_t *n)
{
    /* Built once: a static list of every path, for suggestions. */
    static const char *paths[NSETTINGS + PER_KEY * MAXKEYS];
    static size_t count;
    if (!count) {
        size_t np, ns;
        const prm_info *t = prm_table(&np);
        const char *const *sw = prm_switches(&ns);
        static char names[PER_KEY * MAXKEYS][48];
        for (size_t i = 0; i < NSETTINGS; i++)
            paths[count++] = settings[i].path;
        for (size_t i = 0; i < np + ns && i < MAXKEYS; i++) {
            char(*row)[48] = &names[PER_KEY * i];
            const char *key = i < np ? t[i].key : sw[i - np];
            snprintf(row[0], 48, "params.%s", key);
            for (int m = 0; m < SIM_NMODELS; m++)
                snprintf(row[1 + m], 48, "params.%s.%s", sim_model_names[m], key);
            for (int k = 0; k < PER_KEY; k++)
                paths[count++] = row[k];
        }
    }
    *n = count;
    return paths;
}

int sim_path_valid(const char *path)
{
    unsigned mask;
    const char *key = param_target(path, &mask);
    if (key)
        return prm_find(key) != NULL || prm_switch_find(key) >= 0;
    for (size_t i = 0; i < NSETTINGS; i++)
        if (!strcmp(settings[i].path, path))
            return 1;
    return 0;
}

static int unknown_path(const char *path, char *err, size_t errlen)
{
    size_t n;
    const char *const *paths = sim_paths(&n);
    char near[200];
    prm_suggest_from(path, paths, n, near, sizeof near);
    if (near[0])
        snprintf(err, errlen, "unknown key '%s' (did you mean %s?)", path, near);
    else
        snprintf(err, errlen, "unknown key '%s'", path);
    return SIM_EPATH;
}

int sim_set_number(sim_config *c, const char *path, double v, char *err, size_t errlen)
{
    unsigned mask;
    const char *key = param_target(path, &mask);
    if (key) {
        if (prm_switch_find(key) >= 0) {
            snprintf(err, errlen, "'%s' is true or false, got %g", path, v);
            return SIM_EVALUE;
        }
        if (!prm_find(key))
            return unknown_path(path, err, errlen);
        for (int m = 0; m < SIM_NMODELS; m++) {
            char why[200];
            if ((mask & SIM_MASK(m)) && prm_set(&c->prm[m], key, v, why, sizeof why) != PRM_OK) {
                /* prm_set names the parameter; say which model when only one is meant */
                if (mask == SIM_ALL_MODELS)
                    snprintf(err, errlen, "%s", why);
                else
                    snprintf(err, errlen, "%s (in '%s')", why, path);
                return SIM_EVALUE;
            }
        }
        return SIM_OK;
    }
    const setting *s = NULL;
    for (size_t i = 0; i < NSETTINGS; i++)
        if (!strcmp(settings[i].path, path))
            s = &settings[i];
    if (!s)
        return unknown_path(path, err, errlen);
    if (!strcmp(path, "input.initial")) {
        snprintf(err, errlen, "'%s' must be 'thesis' or 'equilibrium'", path);
        return SIM_EVALUE;
    }
    const char *why = NULL;
    if (!isfinite(v))
        why = "must be a finite number";
    else if (s->kind == K_POS && !(v > 0))
        why = "must be > 0";
    else if (s->kind == K_NONNEG && v < 0)
        why = "must be >= 0";
    else if (s->kind == K_UNIT && (v < 0 || v > 1))
        why = "must be in [0, 1]";
    if (why) {
        snprintf(err, errlen, "'%s' %s, got %g", path, why, v);
        return SIM_EVALUE;
    }
    double *slot = setting_slot(c, path);
    if (!slot) /* input.initial: handled above */
        return unknown_path(path, err, errlen);
    *slot = v;
    if (!strcmp(path, "input.pulse_width"))
        c->input.matched = 0;
    return SIM_OK;
}

int sim_set(sim_config *c, const char *path, const char *text, char *err, size_t errlen)
{
    if (!sim_path_valid(path))
        return unknown_path(path, err, errlen);
    if (!strcmp(path, "input.initial")) {
        if (!strcmp(text, "thesis"))
            c->input.initial = INP_INITIAL_THESIS;
        else if (!strcmp(text, "equilibrium"))
            c->input.initial = INP_INITIAL_EQUILIBRIUM;
        else {
            snprintf(err, errlen, "'%s' must be 'thesis' or 'equilibrium', got '%s'", path, text);
            return SIM_EVALUE;
        }
        return SIM_OK;
    }
    unsigned mask;
    const char *key = param_target(path, &mask);
    if (key && prm_switch_find(key) >= 0) {
        if (strcmp(text, "true") && strcmp(text, "false")) {
            snprintf(err, errlen, "'%s' is true or false, got '%s'", path, text);
            return SIM_EVALUE;
        }
        for (int m = 0; m < SIM_NMODELS; m++)
            if (mask & SIM_MASK(m))
                prm_set_switch(&c->prm[m], key, !strcmp(text, "true"), err, errlen);
        return SIM_OK;
    }
    if (!strcmp(path, "input.pulse_width") && !strcmp(text, "matched")) {
        c->input.matched = 1;
        return SIM_OK;
    }
    double v;
    if (!ut_parse_number(text, &v)) { /* the study files' grammar: no hex, no "inf" */
        snprintf(err, errlen, "'%s' needs a number%s, got '%s'", path,
                 strcmp(path, "input.pulse_width") ? "" : " or 'matched'", text);
        return SIM_EVALUE;
    }
    return sim_set_number(c, path, v, err, errlen);
}

int sim_config_finalize(sim_config *c, char *err, size_t errlen)
{
    /* Every model's parameters are finalized, but only a model that runs
     * can refuse them: params.complete.kte beside derive_tendon is no
     * error in a study of the reduced model alone. */
    for (int m = 0; m < SIM_NMODELS; m++) {
        char why[200];
        if (prm_finalize(&c->prm[m], why, sizeof why) != PRM_OK && (c->models & SIM_MASK(m))) {
            snprintf(err, errlen, "%s (%s model)", why, sim_model_names[m]);
            return SIM_EVALUE;
        }
    }
    /* The reduced model holds the tendon branch as state and cannot cross a
     * jump of lt(Ft) at Ftc: it slides along the knee until the step budget
     * runs out.  ktl, kte, lts, ltc and Ftc are tied (spec section 2: ltc =
     * lts + ln(kte Ftc/ktl + 1)/(kte G) makes the curve continuous); Table
     * 4.1 as printed jumps by 8e-6 cm, one of them varied alone by 0.03 cm
     * and more.  Refused above 1e-3 cm, twice the rounding of ltc's printed
     * digits.  (The complete model does not read ltc.)  With derive_tendon
     * on, prm_finalize() has made it continuous to rounding. */
    if (c->models & SIM_MASK(SIM_REDUCED)) {
        const prm_values *p = &c->prm[SIM_REDUCED];
        double jump = crv_lt_branch(p, p->Ftc, 1) - crv_lt_branch(p, p->Ftc, 0);
        if (!(fabs(jump) <= 1e-3)) {
            snprintf(err, errlen,
                     "the tendon curve lt(Ft) jumps by %.3g cm at Ftc with these ktl, kte, lts, ltc, "
                     "Ftc (reduced model): they are tied by ltc = lts + ln(kte Ftc/ktl + 1)/(kte G) "
                     "(spec section 2; params.derive_tendon: true computes kte and ltc from them); "
                     "the reduced model cannot integrate across a jump above 1e-3 cm",
                     jump);
            return SIM_EVALUE;
        }
    }
    if (c->dt > c->t_end) {
        snprintf(err, errlen, "'time.dt' (%g s) is larger than 'time.end' (%g s)", c->dt, c->t_end);
        return SIM_EVALUE;
    }
    /* Every run keeps its grid rows in memory (TRJ_NCOL doubles each): 2e6
     * rows are 270 MB, per worker. */
    if (c->t_end / c->dt > 2e6) {
        snprintf(err, errlen, "'time.dt' (%g s) gives more than 2e6 output rows for 'time.end' %g s",
                 c->dt, c->t_end);
        return SIM_EVALUE;
    }
    /* The pulse drives muscle 1 (theta > 0 toward the agonist); a saccade the
     * other way is the mirror image of a positive one. */
    if (!(c->input.amplitude >= 0.0 && c->input.amplitude <= 60.0)) {
        snprintf(err, errlen, "'input.amplitude' %g deg is outside [0, 60] (theta > 0 is toward "
                 "the agonist; mirror a saccade the other way)", c->input.amplitude);
        return SIM_EVALUE;
    }
    if (c->input.pulse_onset >= c->t_end) {
        snprintf(err, errlen, "'input.pulse_onset' (%g s) is not before 'time.end' (%g s)",
                 c->input.pulse_onset, c->t_end);
        return SIM_EVALUE;
    }
    if (!c->input.matched && c->input.pulse_onset + c->input.pulse_width > c->t_end) {
        snprintf(err, errlen, "'input.pulse_width' (%g s) runs past 'time.end' (%g s)",
                 c->input.pulse_width, c->t_end);
        return SIM_EVALUE;
    }
    if (!(c->input.height_error > -1.0)) {
        snprintf(err, errlen, "'input.height_error' %g must be > -1 (a pulse height >= 0)",
                 c->input.height_error);
        return SIM_EVALUE;
    }
    if (!c->input.matched && !(c->input.pulse_width + c->input.width_error > 0.0)) {
        snprintf(err, errlen, "'input.width_error' %g s leaves no pulse (width %g s)",
                 c->input.width_error, c->input.pulse_width);
        return SIM_EVALUE;
    }
    if (!c->input.matched &&
        c->input.pulse_onset + c->input.pulse_width + c->input.width_error > c->t_end) {
        snprintf(err, errlen, "'input.width_error' %g s makes the pulse run past 'time.end' (%g s)",
                 c->input.width_error, c->t_end);
        return SIM_EVALUE;
    }
    if (c->rtol >= 1e-2 || c->rtol < 1e-14) {
        snprintf(err, errlen, "'solver.rtol' %g is outside [1e-14, 1e-2)", c->rtol);
        return SIM_EVALUE;
    }
    if (!c->models) {
        snprintf(err, errlen, "no model selected");
        return SIM_EVALUE;
    }
    return SIM_OK;
}
