/* params.h - the plant's parameters (model-spec section 2).
 *
 * A prm_values holds every parameter as a named double, in the units of the
 * spec (cm, s, deg, gt).  prm_defaults() fills Table 4.1 and the pinned
 * conventions; prm_set() overrides one key by name and checks its value;
 * prm_finalize() computes the derived quantities (G, the reduced model's globe
 * viscosity when it was not given, the path length at primary position) and
 * must be called after the last prm_set() and before the values are used.
 *
 * Two switches, off by default (Table 4.1 as printed is the default, the
 * spec is the authority), make prm_finalize() compute tied constants from
 * the others by spec section 2's derived relations, so that a user who
 * varies ktl, Ftc or ks (kml, Fmc, kpm) keeps the curve continuous:
 *   derive_tendon    kte = (ks - ktl)/Ftc,  ltc = lts + ln(ks/ktl)/(kte G)
 *   derive_passive   kme = (kpm - kml)/Fmc, lmc = lms + ln(kpm/kml)/(kme G)
 * A derived constant then cannot also be set: prm_finalize() refuses it
 * (its message names the constant, in quotes, first).  The switches are
 * not prm_table() keys: prm_set_switch() sets them ("true" or "false" in
 * prm_set_assignment()).
 *
 * Return codes: 0 ok, < 0 error (PRM_E*); a failing call writes a one-line
 * message into the caller's buffer.
 * No function here allocates. */
#ifndef PRM_PARAMS_H
#define PRM_PARAMS_H

#include <stddef.h>

typedef struct prm_values {
    /* Table 4.1 */
    double r, Jg, Bg, Kg, Bpm, M, Fmax, lmp, lopt, lms, lmc, kme, kpm, kml, Fmc,
        w, Vmax, ks, ktl, kte, lts, ltc, Ftc;
    /* conventions (spec section 9) */
    double tau_act, tau_deact, a0, Ft0, c, Bg_reduced;
    /* derived by prm_finalize(): not keys, never set directly */
    double G;          /* deg per cm of muscle path: 180 / (pi r) */
    double Bg_red_eff; /* Bg_reduced if set, else Bg + 2 Bpm */
    double ltmp;       /* muscle-tendon path at primary position: lmp + lt(Ft0) */
    int bg_reduced_set; /* was Bg_reduced given explicitly? */
    int derive_tendon, derive_passive; /* the switches (see above) */
    unsigned long long given; /* bit i: prm_table()[i] was set by prm_set() */
} prm_values;

enum {
    PRM_OK = 0,
    PRM_EUNKNOWN = -1, /* no such key */
    PRM_ENUMBER = -2,  /* value is not a number */
    PRM_ERANGE = -3    /* value outside the key's admissible range */
};

/* Kinds of admissible range, used by prm_check(). */
enum { PRM_POSITIVE, PRM_NONNEG, PRM_UNIT, PRM_ANY };

typedef struct prm_info {
    const char *key;
    size_t offset;     /* of the double in prm_values */
    double value;      /* default */
    const char *unit;
    const char *meaning;
    const char *source;
    int range;         /* PRM_POSITIVE, ... */
} prm_info;

/* The table of keys, in the order of spec section 2.  *n receives its length. */
const prm_info *prm_table(size_t *n);
/* Entry for a key, or NULL. */
const prm_info *prm_find(const char *key);

void prm_defaults(prm_values *p);
double prm_get(const prm_values *p, const prm_info *info);

/* Check that value is admissible for key: finite and in the key's range.
 * On failure writes a one-line reason (without the key) into why. */
int prm_check(const prm_info *info, double value, char *why, size_t whylen);

/* Set key to value after prm_check().  On failure writes a one-line message
 * naming the key into err (for PRM_EUNKNOWN: with the nearest valid names). */
int prm_set(prm_values *p, const char *key, double value, char *err, size_t errlen);

/* The switches' names ("derive_tendon", "derive_passive"); *n receives
 * their count.  prm_switch_find() gives a name's index, or -1. */
const char *const *prm_switches(size_t *n);
int prm_switch_find(const char *key);
/* Turn switch key on (on != 0) or off; PRM_EUNKNOWN for another key. */
int prm_set_switch(prm_values *p, const char *key, int on, char *err, size_t errlen);

/* Parse "KEY=VALUE" (the --set syntax) and prm_set() it; a switch takes
 * VALUE true or false. */
int prm_set_assignment(prm_values *p, const char *assign, char *err, size_t errlen);

/* Cross-parameter checks (for example lms < lmc) and the derived values.
 * Returns PRM_ERANGE with a message naming the keys when they conflict. */
int prm_finalize(prm_values *p, char *err, size_t errlen);

/* Up to three keys nearest to key by edit distance, as "'a', 'b' or 'c'",
 * into out (empty when none is close). */
void prm_suggest(const char *key, char *out, size_t outlen);
/* The same over any list of names (used by the study parser for its keys). */
void prm_suggest_from(const char *key, const char *const *names, size_t n, char *out,
                      size_t outlen);

/* The derived relations of spec section 2, as residuals (printed value minus
 * the value the relation gives).  Fills up to nmax entries, returns how many. */
typedef struct prm_residual {
    const char *relation;
    double printed, derived, residual;
    const char *unit;
} prm_residual;
int prm_residuals(const prm_values *p, prm_residual *out, int nmax);

#endif
