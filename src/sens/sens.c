/* sens.c - see sens.h and boot.h. */
#include "sens/sens.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

const char *sens_strerror(int code)
{
    switch (code) {
    case SENS_OK: return "ok";
    case SENS_EARG: return "invalid argument";
    case SENS_ENOMEM: return "out of memory";
    case SENS_EDIM:
        return "too many or no parameters (a Sobol design takes 1 to 20: GSL's Sobol "
               "sequence has 40 dimensions and the design needs 2 per parameter)";
    case SENS_EN: return "N must be a positive number of base rows (at most 16777216)";
    case SENS_ENONFINITE: return "from and to must be finite numbers";
    case SENS_ERANGE: return "from must be less than to";
    case SENS_ELOG: return "scale: log needs from > 0 and to > 0 (the range may not reach or cross zero)";
    case SENS_ESCALE: return "scale must be linear or log";
    case SENS_ELEVELS: return "levels must be an even number >= 2";
    case SENS_ETRAJ: return "trajectories must be at least 2";
    case SENS_EPOOL: return "the trajectory pool must be 0 (no selection) or more than the trajectories";
    case SENS_ECONF: return "confidence must be between 0 and 1 (exclusive)";
    case SENS_EFAILED:
        return "some base rows have failed (non-finite) outputs; set analysis.drop_failed: "
               "true to leave them out";
    case SENS_ETOOFEW: return "fewer than 2 usable base rows or trajectories";
    case SENS_ETOOBIG: return "the design is too large";
    default: return "unknown error";
    }
}

int sens_param_check(const sens_param *p)
{
    if (!p)
        return SENS_EARG;
    if (!isfinite(p->from) || !isfinite(p->to))
        return SENS_ENONFINITE;
    if (p->scale != SENS_LINEAR && p->scale != SENS_LOG)
        return SENS_ESCALE;
    if (p->scale == SENS_LOG && (p->from <= 0 || p->to <= 0))
        return SENS_ELOG;
    if (!(p->from < p->to))
        return SENS_ERANGE;
    return SENS_OK;
}

int sens_params_check(const sens_param *p, size_t D, size_t *bad)
{
    for (size_t j = 0; j < D; j++) {
        int rc = sens_param_check(&p[j]);
        if (rc != SENS_OK) {
            if (bad)
                *bad = j;
            return rc;
        }
    }
    return SENS_OK;
}

double sens_param_value(const sens_param *p, double u)
{
    /* the ends exactly: from + (to - from) and exp(log) may be off by an ulp */
    if (u <= 0)
        return p->from;
    if (u >= 1)
        return p->to;
    if (p->scale == SENS_LOG)
        return p->from * exp(u * log(p->to / p->from));
    return p->from + u * (p->to - p->from);
}

int sens_opts_check(const sens_opts *o)
{
    if (!o)
        return SENS_EARG;
    if (!(o->confidence > 0 && o->confidence < 1))
        return SENS_ECONF;
    return SENS_OK;
}

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

unsigned long sens_stream_seed(unsigned long seed, int purpose)
{
    uint64_t h = splitmix64((uint64_t)seed + 0x9e3779b97f4a7c15ULL * (uint64_t)(purpose + 1));
    unsigned long s = (unsigned long)(h >> 32);
    return s ? s : 1;
}
