/* outputs.c - summary.csv, study.json, the manifest, the two-phase commit
 * and the sweeps of a run directory (see outputs.h). */
#include "run/outputs.h"

#include "job/jobkey.h"
#include "run/run_impl.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef SAC_VERSION
#define SAC_VERSION "unknown"
#endif

/* OUTDIR/trajectories/<id>-<model>.csv, or its temporary name. */
static int traj_path(char *buf, size_t len, const run_ctx *c, size_t job, int m, int tmp)
{
    char fin[4200];
    int k = snprintf(fin, sizeof fin, "%s/trajectories/%s-%s.csv", c->r->outdir, c->s->jobs[job].id,
                     sim_model_names[m]);
    if (k < 0 || (size_t)k >= sizeof fin)
        return -1;
    if (tmp)
        return cache_tmp_path(buf, len, fin, -1);
    return snprintf(buf, len, "%s", fin) >= (int)len ? -1 : 0;
}

/* ---- summary.csv and study.json ------------------------------------------------ */

static void csv_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

int run_write_summary(FILE *f, const study *s, const run_results *r)
{
    fputs("job", f);
    for (size_t k = 0; k < s->nswept; k++) {
        fputc(',', f);
        csv_field(f, s->swept_paths[k]);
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
                csv_field(f, s->jobs[i].swept_text[k]);
            }
            fprintf(f, ",%s,%s,", sim_model_names[m], run_status_name(j->res[m].status));
            csv_field(f, j->res[m].message);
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

static int write_json(FILE *f, const study *s, const run_results *r, const run_options *o)
{
    char host[256] = "unknown";
    if (gethostname(host, sizeof host) != 0)
        snprintf(host, sizeof host, "unknown");
    host[sizeof host - 1] = '\0';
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
    fputs(",\n  \"engine_version\": ", f);
    json_str(f, SAC_VERSION);
    fputs(",\n  \"git_commit\": ", f);
    json_str(f, run_git_commit());
    fputs(",\n  \"started\": ", f);
    json_str(f, r->started);
    fputs(",\n  \"host\": ", f);
    json_str(f, host);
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

int outputs_make_dirs(run_ctx *c)
{
    char d[4200];
    const char *sub[] = {"", "/figures", "/.cache", "/trajectories"};
    for (int i = 0; i < 4; i++) {
        if (i == 3 && !c->s->trajectories)
            break;
        snprintf(d, sizeof d, "%s%s", c->r->outdir, sub[i]);
        if (ut_mkdir_p(d) != 0) {
            run_set_err(c, RUN_EIO, "cannot create directory '%s': %s", d, strerror(errno));
            return -1;
        }
    }
    return 0;
}

/* Phase 1 of one output: written under ut_out's temporary name and synced
 * now, so that a failing disk shows before anything moved; phase 2 is
 * ut_out_commit(), the rename. */
static int stage(run_ctx *c, ut_out *o, const char *fin, int (*fill)(FILE *, void *), void *ctx)
{
    int rc = -1;
    if (ut_out_open(o, fin) == 0) {
        errno = 0;
        rc = fill(o->f, ctx);
        if (rc == 0 && (fflush(o->f) != 0 || (!o->direct && fsync(fileno(o->f)) != 0)))
            rc = -1;
        if (rc) {
            int e = errno ? errno : EIO;
            ut_out_abort(o);
            errno = e;
        }
    }
    if (rc)
        run_set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(errno));
    return rc;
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

/* Remove the files of OUTDIR/sub whose name holds ".tmp." (a killed
 * runner's or worker's leftovers; this run's own at its end), and with
 * cache != 0 also the cache files whose key no accepted record has (all of
 * them on a fresh run). */
static void sweep_dir(run_ctx *c, const char *sub, int cache)
{
    char dir[4200], path[4600];
    snprintf(dir, sizeof dir, "%s%s", c->r->outdir, sub);
    DIR *d = opendir(dir);
    if (!d)
        return; /* not there: nothing to sweep */
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *n = e->d_name;
        int drop = ut_is_temp_name(n);
        if (!drop && cache && n[0] != '.') {
            /* <16 hex>-<model>.csv: kept while a reused record names it */
            char hex[17] = "";
            uint64_t k;
            if (strlen(n) >= 17)
                memcpy(hex, n, 16);
            drop = strlen(n) < 17 || n[16] != '-' || key_parse(hex, &k) != 0 ||
                   !c->reused_key || !bsearch(&k, c->reused_key, c->nreused_key,
                                               sizeof *c->reused_key, ut_cmp_u64);
        }
        if (drop && snprintf(path, sizeof path, "%s/%s", dir, n) < (int)sizeof path)
            unlink(path);
    }
    closedir(d);
}

void outputs_sweep_tmps(run_ctx *c)
{
    sweep_dir(c, "", 0);
    sweep_dir(c, "/trajectories", 0);
    sweep_dir(c, "/.cache", 0);
}

void outputs_sweep_cache(run_ctx *c)
{
    sweep_dir(c, "/.cache", 1);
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

/* OUTDIR/manifest.txt of a shard, staged into o: commit() renames it. */
static int stage_manifest(run_ctx *c, ut_out *o, const char *fin)
{
    manifest_fill mf;
    shard_manifest *m = &mf.m;
    memset(&mf, 0, sizeof mf);
    snprintf(m->study, sizeof m->study, "%s", c->s->name);
    snprintf(m->study_file, sizeof m->study_file, "%s", c->s->path);
    snprintf(m->engine, sizeof m->engine, "%s", key_engine_id());
    m->spec = c->o->shard;
    m->njobs_total = c->s->njobs;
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
    for (size_t i = 0; i < c->s->njobs; i++)
        if (shard_owns(&m->spec, i)) {
            m->job[m->n] = i;
            m->key[m->n] = c->keys[i];
            mf.ids[m->n++] = c->s->jobs[i].id;
        }
    rc = stage(c, o, fin, fill_manifest, &mf);
out:
    free(m->job);
    free(m->key);
    free(mf.ids);
    return rc;
}

/* Does this run put job i's trajectory of model m in place? */
static int traj_wanted(const run_ctx *c, size_t i, int m)
{
    return c->s->trajectories && (c->s->models & SIM_MASK(m)) && shard_owns(&c->o->shard, i) &&
           c->r->jobs[i].res[m].status == SIM_OK;
}

/* After summary.csv is in place: remove the files of trajectories/ this run
 * did not produce (a failed run's, a job no longer in the study), so that
 * the directory holds what a fresh run would write. */
static void remove_stale_trajs(run_ctx *c)
{
    char dir[4200], path[4600];
    snprintf(dir, sizeof dir, "%s/trajectories", c->r->outdir);
    size_t n = 0, cap = 0, bytes = 0, used = 0;
    /* the names this run wrote, sorted: one bsearch per file found */
    for (size_t i = 0; i < c->s->njobs; i++)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (traj_wanted(c, i, m)) {
                cap++;
                bytes += strlen(c->s->jobs[i].id) + strlen(sim_model_names[m]) + 6;
            }
    char **keep = calloc(cap + 1, sizeof *keep);
    char *names = malloc(bytes + 1);
    if (!keep || !names)
        goto out; /* out of memory: the stale files stay, nothing is wrong */
    for (size_t i = 0; i < c->s->njobs; i++)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (traj_wanted(c, i, m)) {
                keep[n] = names + used;
                used += (size_t)snprintf(keep[n], bytes + 1 - used, "%s-%s.csv",
                                         c->s->jobs[i].id, sim_model_names[m]) + 1;
                n++;
            }
    if (n)
        qsort(keep, n, sizeof *keep, ut_cmp_str);
    DIR *d = opendir(dir);
    if (!d)
        goto out;
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *nm = e->d_name;
        size_t len = strlen(nm);
        if (nm[0] == '.' || len < 4 || strcmp(nm + len - 4, ".csv") != 0)
            continue;
        if (n && bsearch(&nm, keep, n, sizeof *keep, ut_cmp_str))
            continue;
        if (snprintf(path, sizeof path, "%s/%s", dir, nm) < (int)sizeof path)
            unlink(path);
    }
    closedir(d);
    if (!c->s->trajectories)
        rmdir(dir); /* as a fresh run without trajectories has none (fails if not empty) */
out:
    free(keep);
    free(names);
}

/* The two-phase commit (outputs.h). */
int outputs_commit(run_ctx *c)
{
    char sum[4200], js[4200], mf[4200], tdir[4200];
    ut_out o_sum = {0}, o_js = {0}, o_mf = {0};
    snprintf(sum, sizeof sum, "%s/summary.csv", c->r->outdir);
    snprintf(js, sizeof js, "%s/study.json", c->r->outdir);
    snprintf(mf, sizeof mf, "%s/manifest.txt", c->r->outdir);
    snprintf(tdir, sizeof tdir, "%s/trajectories", c->r->outdir);
    int shard = c->o->shard.count != 0;

    /* phase 1: everything under its temporary name */
    if (stage(c, &o_sum, sum, fill_summary, c) != 0 || stage(c, &o_js, js, fill_json, c) != 0 ||
        (shard && stage_manifest(c, &o_mf, mf) != 0))
        goto fail;
    for (size_t i = 0; i < c->s->njobs && !c->fatal; i++)
        for (int m = 0; m < SIM_NMODELS && !c->fatal; m++) {
            if (!traj_wanted(c, i, m))
                continue;
            char tmp[4200], fin[4200], src[4300];
            struct stat st;
            traj_path(tmp, sizeof tmp, c, i, m, 1);
            traj_path(fin, sizeof fin, c, i, m, 0);
            /* what would make the rename fail, found before anything moved */
            if (lstat(fin, &st) == 0 && S_ISDIR(st.st_mode)) {
                run_set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(EISDIR));
                break;
            }
            cache_path(src, sizeof src, c->r->outdir, c->keys[i], m);
            int e = cache_link_or_copy(src, tmp);
            if (e)
                run_set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(e));
        }
    if (c->fatal)
        goto fail;

    /* phase 2: the renames, summary.csv last */
    for (size_t i = 0; i < c->s->njobs && !c->fatal; i++)
        for (int m = 0; m < SIM_NMODELS && !c->fatal; m++) {
            if (!traj_wanted(c, i, m))
                continue;
            char tmp[4200], fin[4200];
            traj_path(tmp, sizeof tmp, c, i, m, 1);
            traj_path(fin, sizeof fin, c, i, m, 0);
            if (rename(tmp, fin) != 0)
                run_set_err(c, RUN_EIO, "cannot rename '%s' to '%s': %s", tmp, fin, strerror(errno));
            /* rename() of two links to one file does nothing and leaves tmp */
            unlink(tmp);
        }
    if (c->fatal)
        goto fail;
    if (c->s->trajectories && ut_fsync_path(tdir) != 0) {
        run_set_err(c, RUN_EIO, "cannot sync '%s': %s", tdir, strerror(errno));
        goto fail;
    }
    ut_out *staged[3] = {&o_mf, &o_js, &o_sum};
    const char *fins[3] = {mf, js, sum};
    for (int k = shard ? 0 : 1; k < 3; k++)
        if (ut_out_commit(staged[k]) != 0) {
            run_set_err(c, RUN_EIO, "cannot write '%s': %s", fins[k], strerror(errno));
            goto fail;
        }
    if (ut_fsync_path(c->r->outdir) != 0) {
        run_set_err(c, RUN_EIO, "cannot sync '%s': %s", c->r->outdir, strerror(errno));
        return -1;
    }
    remove_stale_trajs(c);
    return 0;
fail:
    ut_out_abort(&o_sum);
    ut_out_abort(&o_js);
    ut_out_abort(&o_mf);
    outputs_sweep_tmps(c);
    return -1;
}

