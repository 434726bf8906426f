/* unit_jobkey.c - job keys (jobkey.h): the same job gives the same key
 * whatever the study's name or the job's place in the sweep; any changed
 * setting (one ulp of any parameter of either model, any input field, the
 * time and solver settings, the models) gives another; the streaming hash
 * equals the one-shot hash however the bytes are cut. */
#include "job/jobkey.h"
#include "run/shard.h"
#include "study/study.h"

#include "check.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static study *load(const char *text)
{
    study *s = NULL;
    char err[512] = "";
    int rc = study_load_string("inline.yaml", text, strlen(text), 0, &s, err, sizeof err);
    CHECK(rc == STUDY_OK, "study_load_string: %s", err);
    return s;
}

/* The key of c after one change, finalized again (derived values follow). */
static uint64_t key_after(const sim_config *base, void (*edit)(sim_config *, void *), void *arg)
{
    sim_config c = *base;
    edit(&c, arg);
    return key_job(&c);
}

typedef struct prm_edit {
    int model;
    size_t offset;
} prm_edit;

static void bump_prm(sim_config *c, void *arg)
{
    const prm_edit *e = arg;
    double *v = (double *)((char *)&c->prm[e->model] + e->offset);
    *v = isnan(*v) ? 0.5 : nextafter(*v, INFINITY); /* Bg_reduced unset is NaN */
}

static void bump_double(sim_config *c, void *arg)
{
    double *v = (double *)((char *)c + (size_t)arg);
    *v = isnan(*v) ? 0.5 : nextafter(*v, INFINITY);
}

static void negate_zero(sim_config *c, void *arg)
{
    (void)arg;
    c->input.pulse_onset = -c->input.pulse_onset; /* 0.0 -> -0.0 */
}

static void flip_matched(sim_config *c, void *arg)
{
    (void)arg;
    c->input.matched = !c->input.matched;
}

static void flip_initial(sim_config *c, void *arg)
{
    (void)arg;
    c->input.initial = c->input.initial == INP_INITIAL_THESIS ? INP_INITIAL_EQUILIBRIUM
                                                              : INP_INITIAL_THESIS;
}

static void one_model(sim_config *c, void *arg)
{
    (void)arg;
    c->models = SIM_MASK(SIM_COMPLETE);
}

static void set_fault(sim_config *c, void *arg)
{
    (void)arg;
    c->fault = 1;
}

static void flip_bg_set(sim_config *c, void *arg)
{
    (void)arg;
    c->prm[SIM_REDUCED].bg_reduced_set = !c->prm[SIM_REDUCED].bg_reduced_set;
}

static void test_hash(void)
{
    unsigned char buf[1000];
    for (size_t i = 0; i < sizeof buf; i++)
        buf[i] = (unsigned char)(i * 131 + 7);
    uint64_t whole = key_hash(KEY_SEED, buf, sizeof buf);
    int same = 1;
    for (size_t cut = 1; cut < 40; cut++) { /* every cut, including mid-word */
        key_state st;
        key_init(&st, KEY_SEED);
        for (size_t p = 0; p < sizeof buf; p += cut)
            key_add(&st, buf + p, p + cut <= sizeof buf ? cut : sizeof buf - p);
        same &= key_final(&st) == whole;
    }
    CHECK(same, "streaming hash equals the one-shot hash for every piece size 1..39");
    /* any single flipped bit changes the hash */
    int all = 1;
    for (size_t i = 0; i < sizeof buf; i++)
        for (int b = 0; b < 8; b++) {
            buf[i] ^= (unsigned char)(1u << b);
            all &= key_hash(KEY_SEED, buf, sizeof buf) != whole;
            buf[i] ^= (unsigned char)(1u << b);
        }
    CHECK(all, "every single-bit flip of 1000 bytes changes the hash");
    CHECK(key_hash(KEY_SEED, buf, 999) != whole, "a truncated buffer hashes differently");
    char hex[17];
    uint64_t back = 0;
    CHECK(key_parse(key_hex(whole, hex), &back) == 0 && back == whole, "hex round trip");
    CHECK(strlen(hex) == 16, "16 hex digits");
    CHECK(key_parse("0123456789abcdeg", &back) < 0, "a non-hex digit is refused");
    CHECK(key_parse("0123456789abcde", &back) < 0, "15 digits are refused");
}

static void test_studies(void)
{
    /* the same jobs in another order, under another name */
    study *a = load("name: keys-a\ntitle: a\ntime: {end: 0.05, dt: 0.0005}\n"
                    "sweep:\n  grid:\n    input.amplitude: [5, 10, 15]\n"
                    "    params.M: [0.5, 1.0]\n");
    study *b = load("name: keys-b\ntitle: b\ntime: {end: 0.05, dt: 0.0005}\n"
                    "sweep:\n  grid:\n    params.M: [1.0, 0.5]\n"
                    "    input.amplitude: [15, 10, 5]\n");
    study *c = load("name: keys-a\ntitle: a\ntime: {end: 0.05, dt: 0.0005}\n"
                    "params: {complete: {M: 0.75}}\n"
                    "sweep:\n  grid:\n    input.amplitude: [5, 10, 15]\n");
    if (!a || !b || !c)
        goto out;
    CHECK(a->njobs == 6 && b->njobs == 6, "6 jobs each");
    int matched = 0, distinct = 1;
    for (size_t i = 0; i < a->njobs; i++) {
        uint64_t ka = key_job(&a->jobs[i].cfg);
        CHECK(ka == key_job(&a->jobs[i].cfg), "job %zu: the key is stable", i);
        for (size_t j = 0; j < b->njobs; j++) {
            const sim_config *x = &a->jobs[i].cfg, *y = &b->jobs[j].cfg;
            int same_job = x->input.amplitude == y->input.amplitude &&
                           x->prm[0].M == y->prm[0].M;
            uint64_t kb = key_job(y);
            if (same_job) {
                matched++;
                CHECK(ka == kb, "job %s of a and %s of b are the same job: same key",
                      a->jobs[i].id, b->jobs[j].id);
            } else {
                CHECK(ka != kb, "jobs %s of a and %s of b differ: different keys", a->jobs[i].id,
                      b->jobs[j].id);
            }
        }
        for (size_t j = 0; j < i; j++)
            distinct &= ka != key_job(&a->jobs[j].cfg);
    }
    CHECK(matched == 6, "every job of a found in b (got %d)", matched);
    CHECK(distinct, "the 6 jobs of a have 6 keys");
    /* a parameter changed for one model only: the jobs differ from a's */
    for (size_t i = 0; i < c->njobs; i++)
        for (size_t j = 0; j < a->njobs; j++)
            CHECK(key_job(&c->jobs[i].cfg) != key_job(&a->jobs[j].cfg),
                  "params.complete.M changed: job %zu has a new key", i);

    /* every setting, one at a time */
    const sim_config *base = &a->jobs[0].cfg;
    uint64_t k0 = key_job(base);
    size_t nt;
    const prm_info *t = prm_table(&nt);
    int prm_ok = 1;
    for (int m = 0; m < SIM_NMODELS; m++)
        for (size_t k = 0; k < nt; k++) {
            prm_edit e = {m, t[k].offset};
            if (key_after(base, bump_prm, &e) == k0) {
                prm_ok = 0;
                fprintf(stderr, "unit_jobkey: %s.%s by one ulp keeps the key\n",
                        sim_model_names[m], t[k].key);
            }
        }
    CHECK(prm_ok, "one ulp of each of the %zu parameters of either model changes the key", nt);
    static const size_t fields[] = {
        offsetof(sim_config, input.amplitude), offsetof(sim_config, input.pulse_width),
        offsetof(sim_config, input.pulse_onset), offsetof(sim_config, input.pulse_ag),
        offsetof(sim_config, input.pulse_ant), offsetof(sim_config, input.step_ag),
        offsetof(sim_config, input.step_ant), offsetof(sim_config, input.width_error),
        offsetof(sim_config, input.height_error), offsetof(sim_config, t_end),
        offsetof(sim_config, dt), offsetof(sim_config, rtol), offsetof(sim_config, atol)};
    static const char *const names[] = {"amplitude", "pulse_width", "pulse_onset", "pulse_ag",
                                        "pulse_ant", "step_ag", "step_ant", "width_error",
                                        "height_error", "t_end", "dt", "rtol", "atol"};
    for (size_t f = 0; f < sizeof fields / sizeof fields[0]; f++)
        CHECK(key_after(base, bump_double, (void *)fields[f]) != k0, "%s changed: new key",
              names[f]);
    CHECK(key_after(base, negate_zero, NULL) != k0, "pulse_onset 0.0 vs -0.0: new key");
    CHECK(key_after(base, flip_matched, NULL) != k0, "matched: new key");
    CHECK(key_after(base, flip_initial, NULL) != k0, "initial: new key");
    CHECK(key_after(base, one_model, NULL) != k0, "models: new key");
    CHECK(key_after(base, flip_bg_set, NULL) != k0, "Bg_reduced given: new key");
    CHECK(key_after(base, set_fault, NULL) == k0, "the test-only fault switch is not hashed");
    /* a model not run does not enter */
    sim_config one = *base;
    one.models = SIM_MASK(SIM_COMPLETE);
    uint64_t k1 = key_job(&one);
    one.prm[SIM_REDUCED].M += 1;
    CHECK(key_job(&one) == k1, "the parameters of a model not run do not enter");
out:
    study_free(a);
    study_free(b);
    study_free(c);
}

static void test_shards(void)
{
    shard_spec sp;
    char err[256];
    CHECK(shard_parse("2/3", &sp, err, sizeof err) == 0 && sp.index == 2 && sp.count == 3,
          "2/3 parses");
    const char *bad[] = {"0/3", "4/3", "3", "1/0", "a/b", "1/3x", "-1/3", "1/ 3", ""};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(shard_parse(bad[i], &sp, err, sizeof err) < 0, "'%s' refused", bad[i]);
    /* the slices: every job once, sizes within one */
    size_t count[3] = {0, 0, 0};
    int once = 1;
    for (size_t j = 0; j < 100; j++) {
        int owners = 0;
        for (int i = 1; i <= 3; i++) {
            shard_spec s3 = {i, 3};
            if (shard_owns(&s3, j)) {
                owners++;
                count[i - 1]++;
            }
        }
        once &= owners == 1;
    }
    CHECK(once, "each of 100 jobs in exactly one of 3 shards");
    CHECK(count[0] == 34 && count[1] == 33 && count[2] == 33, "balanced: 34, 33, 33");
    shard_spec none = {0, 0};
    CHECK(shard_owns(&none, 12345), "not sharded: every job");
}

/* The engine id names the build: version, commit, source hash. */
static void test_engine_id(void)
{
    const char *id = key_engine_id();
    size_t nv = strlen(SAC_VERSION);
    CHECK(strncmp(id, SAC_VERSION, nv) == 0, "the engine id '%s' starts with the version", id);
    CHECK(strlen(id) < 24, "the engine id '%s' fits the record's engine[24]", id);
    if (id[nv]) { /* built with the commit */
        size_t k = 0;
        while (id[nv + 1 + k] && strchr("0123456789abcdef", id[nv + 1 + k]))
            k++;
        CHECK(id[nv] == '+' && (k == 8 || !strncmp(id + nv + 1, "unknown", 7)),
              "the engine id '%s' is VERSION+<8 hex>", id);
        if (!k)
            k = 7; /* "unknown" */
        const char *h = id + nv + 1 + k;
        CHECK(h[0] == '.' && strlen(h + 1) == 8 && strspn(h + 1, "0123456789abcdef") == 8,
              "the engine id '%s' ends with '.' and the 8-hex source hash", id);
    }
}

int main(void)
{
    test_engine_id();
    test_hash();
    test_studies();
    test_shards();
    return check_done("jobkey");
}
