/* params.c - parameter table, overrides and checks (spec section 2). */
#include "plant/params.h"
#include "util/util.h"

#include "plant/curves.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define E(k, v, u, m, s, r) {#k, offsetof(prm_values, k), v, u, m, s, r}
static const prm_info table[] = {
    E(r, 1.24, "cm", "globe radius", "Table 4.1", PRM_POSITIVE),
    E(Jg, 6e-5, "gt s^2/deg", "globe inertia, 4.17 g cm^2 (eq 2.10)", "Table 4.1", PRM_POSITIVE),
    E(Bg, 0.0158, "gt s/deg", "globe/orbit viscosity", "Table 4.1", PRM_NONNEG),
    E(Kg, 0.79, "gt/deg", "globe/orbit elasticity", "Table 4.1", PRM_NONNEG),
    E(Bpm, 0.06, "gt s/deg", "passive muscle viscosity (0.01-0.10 in the literature)", "Table 4.1", PRM_NONNEG),
    E(M, 0.748, "g", "muscle mass", "Table 4.1", PRM_POSITIVE),
    E(Fmax, 100, "gt", "maximum isometric force", "Table 4.1", PRM_POSITIVE),
    E(lmp, 4.0, "cm", "primary muscle length", "Table 4.1", PRM_POSITIVE),
    E(lopt, 4.65, "cm", "optimal muscle length", "Table 4.1", PRM_POSITIVE),
    E(lms, 3.7, "cm", "muscle slack length", "Table 4.1", PRM_POSITIVE),
    E(lmc, 4.8, "cm", "length where passive elasticity becomes linear", "Table 4.1", PRM_POSITIVE),
    E(kme, 0.0387, "1/deg", "passive muscle exponential shape", "Table 4.1", PRM_POSITIVE),
    E(kpm, 0.9, "gt/deg", "linear passive muscle elasticity", "Table 4.1", PRM_POSITIVE),
    E(kml, 0.126, "gt/deg", "minimum passive muscle elasticity", "Table 4.1", PRM_POSITIVE),
    E(Fmc, 20, "gt", "force where passive elasticity becomes linear", "Table 4.1", PRM_POSITIVE),
    E(w, 0.5, "-", "width of force-length curve", "Table 4.1", PRM_POSITIVE),
    E(Vmax, 5689, "deg/s", "maximum muscle velocity", "Table 4.1", PRM_POSITIVE),
    E(ks, 2.5, "gt/deg", "linear tendon elasticity", "Table 4.1", PRM_POSITIVE),
    E(ktl, 1.5, "gt/deg", "minimum tendon elasticity", "Table 4.1", PRM_POSITIVE),
    E(kte, 0.0333, "1/deg", "tendon exponential shape", "Table 4.1", PRM_POSITIVE),
    E(lts, 0.2, "cm", "tendon slack length", "Table 4.1", PRM_POSITIVE),
    E(ltc, 0.532, "cm", "tendon length where tendon elasticity becomes linear", "Table 4.1", PRM_POSITIVE),
    E(Ftc, 30, "gt", "force where tendon elasticity becomes linear", "Table 4.1", PRM_POSITIVE),
    E(tau_act, 0.009, "s", "activation time constant", "Enderle & Zhou 2010 (convention 1)", PRM_POSITIVE),
    E(tau_deact, 0.0054, "s", "deactivation time constant", "Enderle & Zhou 2010 (convention 1)", PRM_POSITIVE),
    E(a0, 0.17, "-", "tonic activation at primary position", "eq 4.15", PRM_UNIT),
    E(Ft0, 20, "gt", "tendon force at primary position", "eq 4.15", PRM_POSITIVE),
    E(c, 0.01, "-", "reduced model: activation below which the passive branch is used", "eq 5.9 (convention)", PRM_UNIT),
    E(Bg_reduced, NAN, "gt s/deg", "globe viscosity of the reduced model (default Bg + 2 Bpm)", "convention 4", PRM_NONNEG),
};
#undef E

#define NTABLE (sizeof table / sizeof table[0])
/* prm_values.given has a bit per key */
_Static_assert(NTABLE <= 64, "prm_values.given needs a bit per table key");

static const char *const switches[] = {"derive_tendon", "derive_passive"};
#define NSWITCHES (sizeof switches / sizeof switches[0])

const prm_info *prm_table(size_t *n)
{
    if (n)
        *n = NTABLE;
    return table;
}

const prm_info *prm_find(const char *key)
{
    for (size_t i = 0; i < NTABLE; i++)
        if (strcmp(table[i].key, key) == 0)
            return &table[i];
    return NULL;
}

static double *slot(prm_values *p, const prm_info *info)
{
    return (double *)((char *)p + info->offset);
}

double prm_get(const prm_values *p, const prm_info *info)
{
    return *(const double *)((const char *)p + info->offset);
}

void prm_defaults(prm_values *p)
{
    memset(p, 0, sizeof *p);
    for (size_t i = 0; i < NTABLE; i++)
        *slot(p, &table[i]) = table[i].value;
    p->bg_reduced_set = 0;
    p->G = 180.0 / (M_PI * p->r);
    p->Bg_red_eff = p->Bg + 2.0 * p->Bpm;
    p->ltmp = p->lmp + crv_lt(p, p->Ft0);
}

int prm_check(const prm_info *info, double value, char *why, size_t whylen)
{
    if (!isfinite(value)) {
        snprintf(why, whylen, "must be a finite number, got %g", value);
        return PRM_ERANGE;
    }
    switch (info->range) {
    case PRM_POSITIVE:
        if (!(value > 0.0)) {
            snprintf(why, whylen, "must be > 0, got %g", value);
            return PRM_ERANGE;
        }
        break;
    case PRM_NONNEG:
        if (value < 0.0) {
            snprintf(why, whylen, "must be >= 0, got %g", value);
            return PRM_ERANGE;
        }
        break;
    case PRM_UNIT:
        if (value < 0.0 || value > 1.0) {
            snprintf(why, whylen, "must be in [0, 1], got %g", value);
            return PRM_ERANGE;
        }
        break;
    default:
        break;
    }
    return PRM_OK;
}

int prm_set(prm_values *p, const char *key, double value, char *err, size_t errlen)
{
    const prm_info *info = prm_find(key);
    char why[160];
    if (!info) {
        char near[160];
        prm_suggest(key, near, sizeof near);
        if (near[0])
            snprintf(err, errlen, "unknown parameter '%s' (did you mean %s?)", key, near);
        else
            snprintf(err, errlen, "unknown parameter '%s' ('saccade params' lists them)", key);
        return PRM_EUNKNOWN;
    }
    if (prm_check(info, value, why, sizeof why) != PRM_OK) {
        snprintf(err, errlen, "parameter '%s' %s", key, why);
        return PRM_ERANGE;
    }
    *slot(p, info) = value;
    p->given |= 1ull << (info - table);
    if (strcmp(key, "Bg_reduced") == 0)
        p->bg_reduced_set = 1;
    return PRM_OK;
}

const char *const *prm_switches(size_t *n)
{
    *n = NSWITCHES;
    return switches;
}

int prm_switch_find(const char *key)
{
    for (size_t i = 0; i < NSWITCHES; i++)
        if (!strcmp(switches[i], key))
            return (int)i;
    return -1;
}

int prm_set_switch(prm_values *p, const char *key, int on, char *err, size_t errlen)
{
    int i = prm_switch_find(key);
    if (i < 0)
        return prm_set(p, key, 0.0, err, errlen); /* reports the unknown key */
    *(i == 0 ? &p->derive_tendon : &p->derive_passive) = on != 0;
    return PRM_OK;
}

int prm_set_assignment(prm_values *p, const char *assign, char *err, size_t errlen)
{
    const char *eq = strchr(assign, '=');
    char key[64];
    if (!eq || eq == assign || (size_t)(eq - assign) >= sizeof key) {
        snprintf(err, errlen, "--set expects KEY=VALUE, got '%s'", assign);
        return PRM_ENUMBER;
    }
    memcpy(key, assign, (size_t)(eq - assign));
    key[eq - assign] = '\0';
    if (prm_switch_find(key) >= 0) {
        if (strcmp(eq + 1, "true") && strcmp(eq + 1, "false")) {
            snprintf(err, errlen, "'%s' is true or false, got '%s'", key, eq + 1);
            return PRM_ENUMBER;
        }
        return prm_set_switch(p, key, !strcmp(eq + 1, "true"), err, errlen);
    }
    if (!prm_find(key))
        return prm_set(p, key, 0.0, err, errlen); /* reports the unknown key */
    const char *s = eq + 1;
    double v;
    if (!ut_parse_number(s, &v)) { /* the study files' grammar (util.h) */
        snprintf(err, errlen, "parameter '%s' needs a number, got '%s'", key, s);
        return PRM_ENUMBER;
    }
    return prm_set(p, key, v, err, errlen);
}

/* A switch's two tied constants, computed from the others (spec section 2):
 * k = (slope - low)/Fc, l = slack + ln(slope/low)/(k G).  Refused when one
 * of them was set (the message names it first, for the study's line) or
 * when slope <= low, where the exponential branch would not rise to the
 * linear slope (k <= 0). */
static int derive(prm_values *p, const char *name, const char *kkey, const char *lkey,
                  const char *skey, const char *lowkey, double slope, double low, double fc,
                  double slack, char *err, size_t errlen)
{
    const prm_info *ik = prm_find(kkey), *il = prm_find(lkey);
    for (int i = 0; i < 2; i++) {
        const prm_info *d = i ? il : ik;
        if (p->given & (1ull << (d - table))) {
            snprintf(err, errlen,
                     "parameter '%s' is set, but %s derives it (spec section 2): set one of them",
                     d->key, name);
            return PRM_ERANGE;
        }
    }
    double k = (slope - low) / fc;
    if (!(k > 0.0)) {
        snprintf(err, errlen, "%s needs '%s' > '%s' (got %g and %g): it would make %s = %g <= 0", name,
                 skey, lowkey, slope, low, kkey, k);
        return PRM_ERANGE;
    }
    *slot(p, ik) = k;
    *slot(p, il) = slack + log(slope / low) / (k * p->G);
    return PRM_OK;
}

int prm_finalize(prm_values *p, char *err, size_t errlen)
{
    p->G = 180.0 / (M_PI * p->r);
    if (p->derive_tendon &&
        derive(p, "derive_tendon", "kte", "ltc", "ks", "ktl", p->ks, p->ktl, p->Ftc, p->lts, err, errlen))
        return PRM_ERANGE;
    if (p->derive_passive &&
        derive(p, "derive_passive", "kme", "lmc", "kpm", "kml", p->kpm, p->kml, p->Fmc, p->lms, err, errlen))
        return PRM_ERANGE;
    if (!(p->lms < p->lmc)) {
        snprintf(err, errlen, "parameters 'lms' (%g) and 'lmc' (%g): need lms < lmc", p->lms, p->lmc);
        return PRM_ERANGE;
    }
    if (!(p->lts < p->ltc)) {
        snprintf(err, errlen, "parameters 'lts' (%g) and 'ltc' (%g): need lts < ltc", p->lts, p->ltc);
        return PRM_ERANGE;
    }
    p->Bg_red_eff = p->bg_reduced_set ? p->Bg_reduced : p->Bg + 2.0 * p->Bpm;
    p->ltmp = p->lmp + crv_lt(p, p->Ft0);
    return PRM_OK;
}

/* Levenshtein distance, case-insensitive: good enough for a typo. */
static size_t edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    size_t row[64];
    if (la > 63 || lb > 63)
        return 99;
    for (size_t j = 0; j <= lb; j++)
        row[j] = j;
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            int ca = a[i - 1] | 0x20, cb = b[j - 1] | 0x20;
            size_t cost = ca == cb ? 0 : 1;
            size_t best = diag + cost;
            if (row[j] + 1 < best)
                best = row[j] + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

void prm_suggest_from(const char *key, const char *const *names, size_t n, char *out,
                      size_t outlen)
{
    size_t best[3] = {99, 99, 99};
    const char *who[3] = {NULL, NULL, NULL};
    /* a name more than about half the key away is no suggestion */
    size_t limit = strlen(key) / 2 > 3 ? strlen(key) / 2 : 3;
    for (size_t i = 0; i < n; i++) {
        size_t d = edit_distance(key, names[i]);
        if (d > limit)
            continue;
        for (int k = 0; k < 3; k++) {
            if (d < best[k]) {
                for (int m = 2; m > k; m--) {
                    best[m] = best[m - 1];
                    who[m] = who[m - 1];
                }
                best[k] = d;
                who[k] = names[i];
                break;
            }
        }
    }
    out[0] = '\0';
    /* Offer only names that are plausibly what was meant. */
    int shown = 0;
    size_t used = 0;
    for (int k = 0; k < 3 && who[k]; k++) {
        if (k > 0 && best[k] > best[0] + 1)
            break;
        int len = snprintf(out + used, outlen - used, "%s'%s'",
                           shown == 0 ? "" : (k == 2 || !who[k + 1] ? " or " : ", "), who[k]);
        if (len < 0 || (size_t)len >= outlen - used)
            break;
        used += (size_t)len;
        shown++;
    }
}

void prm_suggest(const char *key, char *out, size_t outlen)
{
    const char *names[NTABLE];
    for (size_t i = 0; i < NTABLE; i++)
        names[i] = table[i].key;
    prm_suggest_from(key, names, NTABLE, out, outlen);
}

int prm_residuals(const prm_values *p, prm_residual *out, int nmax)
{
    prm_residual r[6];
    double G = p->G;
    r[0] = (prm_residual){"kte = (ks - ktl)/Ftc", p->kte, (p->ks - p->ktl) / p->Ftc, 0, "1/deg"};
    r[1] = (prm_residual){"ltc = lts + ln(ks/ktl)/(kte G)", p->ltc,
                          p->lts + log(p->ks / p->ktl) / (p->kte * G), 0, "cm"};
    r[2] = (prm_residual){"kme = (kpm - kml)/Fmc", p->kme, (p->kpm - p->kml) / p->Fmc, 0, "1/deg"};
    r[3] = (prm_residual){"lmc = lms + ln(kpm/kml)/(kme G)", p->lmc,
                          p->lms + log(p->kpm / p->kml) / (p->kme * G), 0, "cm"};
    r[4] = (prm_residual){"Fpe(lmp) = 3 gt (thesis text)", 3.0, crv_fpe(p, p->lmp), 0, "gt"};
    r[5] = (prm_residual){"Fact(lmp) = a0 Fmax Fl(lmp) = 17 gt (thesis text)", 17.0,
                          p->a0 * p->Fmax * crv_fl(p, p->lmp), 0, "gt"};
    int n = 0;
    for (int i = 0; i < 6 && n < nmax; i++, n++) {
        out[n] = r[i];
        out[n].residual = r[i].printed - r[i].derived;
    }
    return n;
}
