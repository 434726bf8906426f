/* outputs.c - summary.csv, study.json, the manifest, the two-phase commit
 * and the sweeps of a run directory (see outputs.h). */
#include "run/outputs.h"

#include "job/jobkey.h"
#include "run/gen.h"
#include "run/run_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef SAC_VERSION
#define SAC_VERSION "unknown"
#endif

/* OUTDIR/<generation>/trajectories/<id>-<model>.csv. */
static int traj_path(char *buf, size_t len, const run_ctx *c, const char *g, size_t job, int m)
{
    int k = snprintf(buf, len, "%s/%s/trajectories/%s-%s.csv", c->r->outdir, g,
                     c->s->jobs[job].id, sim_model_names[m]);
    return k < 0 || (size_t)k >= len ? -1 : 0;
}

/* ---- summary.csv and study.json ------------------------------------------------ */

int run_write_summary(FILE *f, const study *s, const run_results *r)
{
    fputs("job", f);
    for (size_t k = 0; k < s->nswept; k++) {
        fputc(',', f);
        ut_csv_field(f, s->swept_paths[k]);
    }
    fprintf(f, ",model,status,message,%s\n", sim_csv_metrics_header(0));
    for (size_t i = 0; i < s->njobs && i < r->njobs; i++) {
        const run_job *j = &r->jobs[i];
        if (!j->done)
            continue;
        for (int m = 0; m < SIM_NMODELS; m++) {
            if (!(s->models & SIM_MASK(m)))
                continue;
            char row[2048];
            fputs(s->jobs[i].id, f);
            for (size_t k = 0; k < s->nswept; k++) {
                fputc(',', f);
                ut_csv_field(f, s->jobs[i].swept_text[k]);
            }
            fprintf(f, ",%s,%s,", sim_model_names[m], run_status_name(j->res[m].status));
            ut_csv_field(f, j->res[m].message);
            if (sim_csv_metrics(&j->res[m], 0, row, sizeof row) < 0)
                row[0] = '\0';
            fprintf(f, ",%s\n", row);
        }
    }
    return ferror(f) ? -1 : 0;
}

static void json_str(FILE *f, const char *s)
{
    if (!s) {
        fputs("null", f);
        return;
    }
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        switch (*p) {
        case '"': fputs("\\\"", f); break;
        case '\\': fputs("\\\\", f); break;
        case '\n': fputs("\\n", f); break;
        case '\r': fputs("\\r", f); break;
        case '\t': fputs("\\t", f); break;
        default:
            if (*p < 0x20)
                fprintf(f, "\\u%04x", *p);
            else
                fputc(*p, f);
        }
    }
    fputc('"', f);
}

/* The shortest of %.15g / %.17g that reads back exactly; NaN, Inf as null. */
static void json_num(FILE *f, double v)
{
    if (!isfinite(v)) {
        fputs("null", f);
        return;
    }
    char b[40];
    snprintf(b, sizeof b, "%.15g", v);
    if (strtod(b, NULL) != v)
        snprintf(b, sizeof b, "%.17g", v);
    fputs(b, f);
}

static void json_key(FILE *f, const char *k, int *first)
{
    if (!*first)
        fputc(',', f);
    *first = 0;
    json_str(f, k);
    fputc(':', f);
}

static void json_job(FILE *f, const study *s, const run_results *r, size_t i)
{
    const study_job *sj = &s->jobs[i];
    const sim_config *cfg = &sj->cfg;
    const run_job *j = &r->jobs[i];
    int first = 1;
    fputs("    {", f);
    json_key(f, "id", &first);
    json_str(f, sj->id);
    json_key(f, "swept", &first);
    fputc('{', f);
    for (size_t k = 0; k < s->nswept; k++) {
        int kf = k == 0;
        json_key(f, s->swept_paths[k], &kf);
        if (isnan(sj->swept_value[k]))
            json_str(f, sj->swept_text[k]);
        else
            json_num(f, sj->swept_value[k]);
    }
    fputc('}', f);
    json_key(f, "time", &first);
    fputs("{\"end\":", f);
    json_num(f, cfg->t_end);
    fputs(",\"dt\":", f);
    json_num(f, cfg->dt);
    fputc('}', f);
    json_key(f, "solver", &first);
    fputs("{\"rtol\":", f);
    json_num(f, cfg->rtol);
    fputs(",\"atol\":", f);
    json_num(f, cfg->atol);
    fputc('}', f);
    const inp_config *in = &cfg->input;
    json_key(f, "input", &first);
    fputs("{\"amplitude\":", f);
    json_num(f, in->amplitude);
    fputs(",\"pulse_width\":", f);
    if (in->matched)
        json_str(f, "matched");
    else
        json_num(f, in->pulse_width);
    fputs(",\"pulse_onset\":", f);
    json_num(f, in->pulse_onset);
    fputs(",\"pulse_ag\":", f);
    json_num(f, in->pulse_ag);
    fputs(",\"pulse_ant\":", f);
    json_num(f, in->pulse_ant);
    fputs(",\"step_ag\":", f); /* null: solved per model (see models.*.step_ag) */
    json_num(f, in->step_ag);
    fputs(",\"step_ant\":", f);
    json_num(f, in->step_ant);
    fputs(",\"initial\":", f);
    json_str(f, in->initial == INP_INITIAL_EQUILIBRIUM ? "equilibrium" : "thesis");
    fputc('}', f);
    json_key(f, "done", &first);
    fputs(j->done ? "true" : "false", f);
    json_key(f, "wall_seconds", &first);
    json_num(f, j->wall_seconds);
    json_key(f, "models", &first);
    fputc('{', f);
    int mf = 1;
    size_t nt;
    const prm_info *t = prm_table(&nt);
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(s->models & SIM_MASK(m)))
            continue;
        const sim_result *res = &j->res[m];
        json_key(f, sim_model_names[m], &mf);
        fputs("{\"status\":", f);
        json_str(f, j->done ? run_status_name(res->status) : "not-run");
        fputs(",\"message\":", f);
        json_str(f, res->message);
        fputs(",\"cpu_seconds\":", f);
        json_num(f, j->done ? res->m.cpu_seconds : (double)NAN);
        fputs(",\"pulse_width\":", f);
        json_num(f, j->done && res->status == SIM_OK ? res->m.pulse_width : (double)NAN);
        fputs(",\"step_ag\":", f);
        json_num(f, j->done ? res->step_ag : (double)NAN);
        fputs(",\"step_ant\":", f);
        json_num(f, j->done ? res->step_ant : (double)NAN);
        fputs(",\"params\":{", f);
        const prm_values *p = &cfg->prm[m];
        for (size_t k = 0; k < nt; k++) {
            int pf = k == 0;
            json_key(f, t[k].key, &pf);
            json_num(f, prm_get(p, &t[k]));
        }
        fputs("},\"derived\":{\"G\":", f);
        json_num(f, p->G);
        fputs(",\"Bg_reduced_effective\":", f);
        json_num(f, p->Bg_red_eff);
        fputs(",\"ltmp\":", f);
        json_num(f, p->ltmp);
        fputs("}}", f);
    }
    fputs("}}", f);
}

void run_json_provenance(FILE *f, const char *engine, const char *started)
{
    char host[256];
    run_host_name(host, sizeof host);
    fputs(",\n  \"engine_version\": ", f);
    json_str(f, engine);
    fputs(",\n  \"git_commit\": ", f);
    json_str(f, run_git_commit());
    fputs(",\n  \"started\": ", f);
    json_str(f, started);
    fputs(",\n  \"host\": ", f);
    json_str(f, host);
}

static int write_json(FILE *f, const study *s, const run_results *r, const run_options *o)
{
    fputs("{\n  \"name\": ", f);
    json_str(f, s->name);
    fputs(",\n  \"title\": ", f);
    json_str(f, s->title);
    fputs(",\n  \"description\": ", f);
    json_str(f, s->description);
    if (s->notes) { /* the study's notes: for the report, which fills in their numbers */
        fputs(",\n  \"notes\": ", f);
        json_str(f, s->notes);
    }
    fputs(",\n  \"source\": ", f);
    json_str(f, s->path);
    run_json_provenance(f, SAC_VERSION, r->started);
    if (o->gl_backend) {
        fputs(",\n  \"gl_backend\": ", f);
        json_str(f, o->gl_backend);
    }
    fprintf(f, ",\n  \"workers\": %d,\n", r->workers);
    if (o->mpi_ranks > 0)
        fprintf(f, "  \"mpi_ranks\": %d,\n", o->mpi_ranks);
    fputs("  \"job_timeout\": ", f);
    json_num(f, o->job_timeout);
    fputs(",\n  \"wall_seconds\": ", f);
    json_num(f, r->wall_seconds);
    fputs(",\n  \"models\": [", f);
    int first = 1;
    for (int m = 0; m < SIM_NMODELS; m++)
        if (s->models & SIM_MASK(m)) {
            if (!first)
                fputc(',', f);
            first = 0;
            json_str(f, sim_model_names[m]);
        }
    fputs("],\n  \"swept\": [", f);
    for (size_t k = 0; k < s->nswept; k++) {
        if (k)
            fputc(',', f);
        json_str(f, s->swept_paths[k]);
    }
    fprintf(f, "],\n  \"trajectories\": %s,\n  \"njobs\": %zu,\n  \"ok\": %zu,\n  \"failed\": %zu,\n",
            s->trajectories ? "true" : "false", s->njobs, r->nok, r->nfailed);
    fprintf(f, "  \"reused\": %zu,\n", r->nreused);
    if (o->shard.count)
        fprintf(f, "  \"shard\": {\"index\": %d, \"count\": %d, \"jobs\": %zu},\n",
                o->shard.index, o->shard.count, r->nwant);
    fputs("  \"jobs\": [\n", f);
    size_t left = r->nwant;
    for (size_t i = 0; i < s->njobs; i++) {
        if (!shard_owns(&o->shard, i))
            continue; /* a shard's study.json lists its own jobs */
        json_job(f, s, r, i);
        fputs(--left ? ",\n" : "\n", f);
    }
    fputs("  ]\n}\n", f);
    return ferror(f) ? -1 : 0;
}

static int fill_summary(FILE *f, void *ctx)
{
    const run_ctx *c = ctx;
    return run_write_summary(f, c->s, c->r);
}

static int fill_json(FILE *f, void *ctx)
{
    const run_ctx *c = ctx;
    return write_json(f, c->s, c->r, c->o);
}

int outputs_make_dirs(run_ctx *c)
{
    char gerr[4600];
    const char *dir = c->r->outdir;
    if (ut_mkdir_p(dir) != 0) {
        run_set_err(c, RUN_EIO, "cannot create directory '%s': %s", dir, strerror(errno));
        return -1;
    }
    if ((c->out_fd = gen_open_out(dir, gerr, sizeof gerr)) < 0 ||
        gen_check(c->out_fd, dir, gerr, sizeof gerr) != 0) {
        run_set_err(c, RUN_EIO, "%s", gerr);
        return -1;
    }
    if (mkdirat(c->out_fd, ".cache", 0777) != 0 && errno != EEXIST) {
        run_set_err(c, RUN_EIO, "cannot create directory '%s/.cache': %s", dir, strerror(errno));
        return -1;
    }
    return 0;
}

void outputs_sweep_tmps(run_ctx *c)
{
    if (c->out_fd >= 0)
        gen_sweep(c->out_fd, 0, NULL);
}

void outputs_sweep_stale(run_ctx *c)
{
    char cur[GEN_NAMELEN];
    if (c->out_fd >= 0)
        gen_sweep(c->out_fd, 1, gen_current(c->out_fd, cur) ? cur : NULL);
}

/* A cache file whose key no accepted record has (all of them on a fresh
 * run), or a temporary of one. */
static int drop_cache(const char *name, void *ctx)
{
    const run_ctx *c = ctx;
    int kind = gen_cache_name(name);
    if (kind != 1)
        return kind == 2;
    char hex[17];
    uint64_t k;
    memcpy(hex, name, 16);
    hex[16] = '\0';
    return key_parse(hex, &k) != 0 || !c->reused_key ||
           !bsearch(&k, c->reused_key, c->nreused_key, sizeof *c->reused_key, ut_cmp_u64);
}

void outputs_sweep_cache(run_ctx *c)
{
    int cfd = c->out_fd >= 0 ? gen_open_sub(c->out_fd, ".cache") : -1;
    if (cfd < 0)
        return;
    gen_sweep_dir(cfd, drop_cache, c);
    close(cfd);
}

typedef struct manifest_fill {
    shard_manifest m;
    const char **ids;
} manifest_fill;

static int fill_manifest(FILE *f, void *ctx)
{
    manifest_fill *mf = ctx;
    return shard_manifest_write(f, &mf->m, mf->ids);
}

/* The test-only hook SACCADE_TEST_COMMIT=K[:TERM]: after the K-th rename
 * of a commit (1-based), the committer is killed with SIGKILL (or sends
 * itself SIGTERM), so that a test can interrupt every step. */
static void commit_step(run_ctx *c)
{
    c->commit_steps++;
    const char *env = getenv("SACCADE_TEST_COMMIT");
    char *end;
    long k = env ? strtol(env, &end, 10) : 0;
    if (k <= 0 || k != c->commit_steps)
        return;
    raise(!strcmp(end, ":TERM") ? SIGTERM : SIGKILL);
}

/* OUTDIR/g/name written whole through ut_out (synced, renamed: one step). */
static int write_one(run_ctx *c, const char *g, const char *name, int (*fill)(FILE *, void *),
                     void *ctx)
{
    char fin[4300];
    ut_out o;
    snprintf(fin, sizeof fin, "%s/%s/%s", c->r->outdir, g, name);
    int rc = -1;
    if (ut_out_open(&o, fin) == 0) {
        errno = 0;
        if ((rc = fill(o.f, ctx)) != 0) {
            int e = errno ? errno : EIO;
            ut_out_abort(&o);
            errno = e;
        } else {
            rc = ut_out_commit(&o);
        }
    }
    if (rc) {
        run_set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(errno ? errno : EIO));
        return -1;
    }
    commit_step(c);
    return 0;
}

/* A shard's manifest.txt, into generation g. */
static int write_manifest(run_ctx *c, const char *g)
{
    manifest_fill mf;
    shard_manifest *m = &mf.m;
    memset(&mf, 0, sizeof mf);
    snprintf(m->study, sizeof m->study, "%s", c->s->name);
    snprintf(m->study_file, sizeof m->study_file, "%s", c->s->path);
    /* absolute as well: merge may run from another directory */
    char *abs = realpath(c->s->path, NULL), cwd[4096];
    int k = abs                   ? snprintf(m->study_abs, sizeof m->study_abs, "%s", abs)
            : c->s->path[0] == '/' ? snprintf(m->study_abs, sizeof m->study_abs, "%s", c->s->path)
            : getcwd(cwd, sizeof cwd)
                ? snprintf(m->study_abs, sizeof m->study_abs, "%s/%s", cwd, c->s->path)
                : -1;
    if (k < 0 || (size_t)k >= sizeof m->study_abs)
        m->study_abs[0] = '\0'; /* none rather than a cut one */
    free(abs);
    snprintf(m->engine, sizeof m->engine, "%s", key_engine_id());
    m->spec = c->o->shard;
    m->njobs_total = c->r->njobs;
    if (c->o->study_hash_set) {
        m->study_hash = c->o->study_hash;
    } else if (shard_file_hash(c->s->path, &m->study_hash) != 0) {
        run_set_err(c, RUN_EIO, "cannot read the study file '%s' for the manifest: %s", c->s->path,
                strerror(errno));
        return -1;
    }
    m->job = calloc(c->r->nwant + 1, sizeof *m->job);
    m->key = calloc(c->r->nwant + 1, sizeof *m->key);
    mf.ids = calloc(c->r->nwant + 1, sizeof *mf.ids);
    int rc = -1;
    if (!m->job || !m->key || !mf.ids) {
        run_set_err(c, RUN_ENOMEM, "out of memory");
        goto out;
    }
    for (size_t i = 0; i < c->r->njobs; i++)
        if (shard_owns(&m->spec, i)) {
            m->job[m->n] = i;
            m->key[m->n] = c->keys[i];
            mf.ids[m->n++] = run_job_id(c, i);
        }
    rc = write_one(c, g, "manifest.txt", fill_manifest, &mf);
out:
    free(m->job);
    free(m->key);
    free(mf.ids);
    return rc;
}

/* Does this run put job i's trajectory of model m in place? */
static int traj_wanted(const run_ctx *c, size_t i, int m)
{
    return c->traj && (c->s->models & SIM_MASK(m)) && shard_owns(&c->o->shard, i) &&
           c->r->jobs[i].res[m].status == SIM_OK;
}

/* Does this run's set (generation g) have output name k (gen_names[k])?
 * The directories: figures always, trajectories with the study's; a file
 * when phase 1 wrote it (the manifest of a shard, sensitivity.csv unless
 * the analysis refused, a task kind's tables). */
static int name_wanted(const run_ctx *c, const char *g, int k)
{
    const char *n = gen_names[k].name;
    if (!strcmp(n, "trajectories"))
        return c->traj;
    if (gen_names[k].dir)
        return 1;
    char p[GEN_NAMELEN + 32];
    snprintf(p, sizeof p, "%s/%s", g, n);
    return faccessat(c->out_fd, p, F_OK, AT_SYMLINK_NOFOLLOW) == 0;
}

/* A task kind's tables (runner.h, run_tasks.write) into generation g. */
static int write_tasks(run_ctx *c, const char *g)
{
    char path[4300], terr[1024] = "";
    snprintf(path, sizeof path, "%s/%s", c->r->outdir, g);
    if (c->tasks->write(c->tasks->data, c->r, path, terr, sizeof terr) != 0) {
        run_set_err(c, RUN_EIO, "%s", terr[0] ? terr : "cannot write the tables");
        return -1;
    }
    commit_step(c);
    return 0;
}

/* Phase 1: the whole new set in generation g, synced; the figures drawn
 * into it.  Nothing a reader sees has changed. */
static int write_set(run_ctx *c, const char *g)
{
    char path[4300];
    const char *dir = c->r->outdir;
    if (c->tasks ? write_tasks(c, g) != 0
                 : write_one(c, g, "summary.csv", fill_summary, c) != 0 ||
                       write_one(c, g, "study.json", fill_json, c) != 0)
        return -1;
    if (c->o->shard.count && write_manifest(c, g) != 0)
        return -1;
    for (size_t i = 0; !c->tasks && i < c->s->njobs; i++)
        for (int m = 0; m < SIM_NMODELS; m++) {
            if (!traj_wanted(c, i, m))
                continue;
            char src[4300];
            traj_path(path, sizeof path, c, g, i, m);
            cache_path(src, sizeof src, dir, c->keys[i], m);
            int e = cache_link_or_copy(src, path);
            if (e) {
                run_set_err(c, RUN_EIO, "cannot write '%s': %s", path, strerror(e));
                return -1;
            }
        }
    snprintf(path, sizeof path, "%s/%s/trajectories", dir, g);
    if (c->traj && ut_fsync_path(path) != 0) {
        run_set_err(c, RUN_EIO, "cannot sync '%s': %s", path, strerror(errno));
        return -1;
    }
    /* the figures are part of the set: drawn before the switch, with
     * SIGINT and SIGTERM still live (drawing may take a while) */
    snprintf(path, sizeof path, "%s/%s", dir, g);
    if (c->o->figures) {
        char ferr[512] = "";
        if (c->o->figures(c->s, c->r, path, c->o->figures_data, ferr, sizeof ferr) < 0) {
            run_set_err(c, RUN_EIO, "figures: %s", ferr[0] ? ferr : "failed");
            return -1;
        }
    }
    snprintf(path, sizeof path, "%s/%s/figures", dir, g);
    if (ut_fsync_path(path) != 0) {
        run_set_err(c, RUN_EIO, "cannot sync '%s': %s", path, strerror(errno));
        return -1;
    }
    snprintf(path, sizeof path, "%s/%s", dir, g);
    if (ut_fsync_path(path) != 0) {
        run_set_err(c, RUN_EIO, "cannot sync '%s': %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

/* Is name k, in the output directory fd, a real file or directory (not
 * the engine's link) that this kind of study never writes?  Then it is
 * the user's (a models.csv beside a sweep's outputs): neither adopted as
 * an earlier layout's output nor removed with it. */
static int name_users(const run_ctx *c, int fd, int k)
{
    struct stat st;
    int kind = c->tasks ? GEN_FIT : GEN_SWEEP;
    return !(gen_names[k].kinds & kind) &&
           fstatat(fd, gen_names[k].name, &st, AT_SYMLINK_NOFOLLOW) == 0 && !S_ISLNK(st.st_mode);
}

/* Phase 2, signals held: the names' links (an earlier layout adopted
 * first), the foreign files carried over, the one switch of .current,
 * then the old generation removed. */
static int switch_set(run_ctx *c, const char *g)
{
    char cur[GEN_NAMELEN] = "", gerr[4600];
    const char *dir = c->r->outdir;
    int fd = c->out_fd, have_cur = gen_current(fd, cur), flat = 0;
    struct stat st;
    for (int k = 0; k < GEN_NNAMES; k++)
        flat |= fstatat(fd, gen_names[k].name, &st, AT_SYMLINK_NOFOLLOW) == 0 &&
                !S_ISLNK(st.st_mode) && !name_users(c, fd, k);
    if (!have_cur && flat) {
        /* an earlier version's flat layout: its files become a generation */
        if (gen_create(fd, dir, 0, cur, gerr, sizeof gerr) != 0 ||
            gen_switch(fd, dir, cur, gerr, sizeof gerr) != 0)
            goto fail;
        have_cur = 1;
        commit_step(c);
    }
    for (int k = 0; k < GEN_NNAMES; k++) {
        /* a name this set does not have is adopted (a real file of an
         * earlier layout, to go with its generation), never made */
        if (!name_wanted(c, g, k) && (fstatat(fd, gen_names[k].name, &st, AT_SYMLINK_NOFOLLOW) != 0 ||
                                   S_ISLNK(st.st_mode) || name_users(c, fd, k)))
            continue;
        int rc = gen_link(fd, dir, k, have_cur ? cur : NULL, gerr, sizeof gerr);
        if (rc < 0)
            goto fail;
        if (rc > 0)
            commit_step(c);
    }
    if (have_cur)
        gen_carry(fd, cur, g);
    if (gen_switch(fd, dir, g, gerr, sizeof gerr) != 0)
        goto fail;
    commit_step(c); /* the commit point */
    for (int k = 0; k < GEN_NNAMES; k++)
        if (!name_wanted(c, g, k))
            gen_unlink(fd, k);
    commit_step(c);
    if (have_cur)
        gen_retire(fd, cur, g);
    commit_step(c);
    return 0;
fail:
    run_set_err(c, RUN_EIO, "%s", gerr);
    return -1;
}

/* The commit (outputs.h). */
int outputs_commit(run_ctx *c)
{
    char g[GEN_NAMELEN] = "", gerr[4600];
    int sub = GEN_FIGURES | (c->traj ? GEN_TRAJECTORIES : 0);
    if (gen_create(c->out_fd, c->r->outdir, sub, g, gerr, sizeof gerr) != 0) {
        run_set_err(c, RUN_EIO, "%s", gerr);
        return -1;
    }
    if (write_set(c, g) != 0 || pool_signal())
        goto fail;
    /* SIGINT/SIGTERM held over the switch, so that a run is either all
     * there or not at all; a signal meanwhile is reported after it */
    sigset_t block, old_mask;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    sigprocmask(SIG_BLOCK, &block, &old_mask);
    int rc = switch_set(c, g);
    sigprocmask(SIG_SETMASK, &old_mask, NULL);
    if (rc == 0)
        return 0;
fail:
    gen_remove(c->out_fd, g);
    outputs_sweep_tmps(c);
    return -1;
}
