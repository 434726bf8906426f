/* cache.c - the results cache: .results records and .cache/ files (see
 * cache.h). */
#include "run/cache.h"

#include "job/jobkey.h"
#include "run/run_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- records ---------------------------------------------------------------- */

static uint64_t rec_check(const cache_record *r)
{
    return key_hash(KEY_SEED, r, offsetof(cache_record, check));
}

void cache_record_fill(cache_record *rec, uint64_t key, unsigned models, const sim_result *res,
                       const uint64_t *tsize, const uint64_t *tsum)
{
    memset(rec, 0, sizeof *rec);
    rec->magic = CACHE_REC_MAGIC;
    rec->size = (uint32_t)sizeof *rec;
    snprintf(rec->engine, sizeof rec->engine, "%s", key_engine_id());
    rec->key = key;
    rec->models = models;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(models & SIM_MASK(m)))
            continue;
        rec->res[m] = res[m];
        rec->tsize[m] = tsize ? tsize[m] : 0;
        rec->tsum[m] = tsum ? tsum[m] : 0;
    }
    rec->check = rec_check(rec);
}

void cache_record_fill_task(cache_record *rec, uint64_t key, const void *res, size_t size,
                            int runner_failed)
{
    memset(rec, 0, sizeof *rec);
    rec->magic = CACHE_REC_MAGIC;
    rec->size = (uint32_t)sizeof *rec;
    snprintf(rec->engine, sizeof rec->engine, "%s", key_engine_id());
    rec->key = key;
    rec->flags = CACHE_F_TASK | (runner_failed ? CACHE_F_RUNNER : 0);
    memcpy(rec->task, res, size < CACHE_TASK_MAX ? size : CACHE_TASK_MAX);
    rec->check = rec_check(rec);
}

int cache_record_valid(const cache_record *rec)
{
    return rec->magic == CACHE_REC_MAGIC && rec->size == sizeof *rec && rec->check == rec_check(rec) &&
           strncmp(rec->engine, key_engine_id(), sizeof rec->engine) == 0;
}

int cache_record_runner_failed(const cache_record *rec)
{
    if (rec->flags & CACHE_F_TASK)
        return (rec->flags & CACHE_F_RUNNER) != 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        if ((rec->models & SIM_MASK(m)) && rec->res[m].status >= RUN_STATUS_CRASHED &&
            rec->res[m].status <= RUN_STATUS_EXITED)
            return 1;
    return 0;
}

int cache_record_read(int fd, cache_record *rec)
{
    size_t got = 0;
    while (got < sizeof *rec) {
        ssize_t k = read(fd, (char *)rec + got, sizeof *rec - got);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0)
            return -1;
        if (k == 0)
            break;
        got += (size_t)k;
    }
    return got == sizeof *rec ? 1 : got == 0 ? 0 : -1;
}

int cache_append(int fd, const cache_record *rec, size_t n, double *last_sync)
{
    if (run_write_all(fd, rec, n * sizeof *rec) != 0)
        return -1;
    /* a few hundred bytes into the page cache per job, microseconds; made
     * durable at most once a second and at the end */
    double now = ut_now_mono();
    if (now - *last_sync >= CACHE_SYNC_SECONDS) {
        *last_sync = now;
        fdatasync(fd);
    }
    return 0;
}

/* ---- files ------------------------------------------------------------------ */

int cache_path(char *buf, size_t len, const char *outdir, uint64_t key, int m)
{
    char hex[17];
    int k = snprintf(buf, len, "%s/.cache/%s-%s.csv", outdir, key_hex(key, hex), sim_model_names[m]);
    return k < 0 || (size_t)k >= len ? -1 : 0;
}

typedef struct hash_sink {
    int fd;
    key_state st;
    uint64_t size;
} hash_sink;

static ssize_t sink_write(void *cookie, const char *p, size_t n)
{
    hash_sink *k = cookie;
    if (run_write_all(k->fd, p, n) != 0)
        return -1;
    key_add(&k->st, p, n);
    k->size += n;
    return (ssize_t)n;
}

int cache_write_trajectory(const char *outdir, uint64_t key, int m, const trj_traj *t,
                           uint64_t *size, uint64_t *sum)
{
    char fin[4300], tmp[4400];
    if (cache_path(fin, sizeof fin, outdir, key, m) != 0)
        return ENAMETOOLONG;
    hash_sink k = {-1, {0, 0, {0}, 0}, 0};
    key_init(&k.st, KEY_SEED);
    if ((k.fd = ut_tmp_open(tmp, sizeof tmp, fin)) < 0)
        return errno;
    cookie_io_functions_t io = {NULL, sink_write, NULL, NULL};
    FILE *f = fopencookie(&k, "w", io);
    int e = 0;
    if (!f) {
        e = errno ? errno : ENOMEM;
    } else {
        static char fbuf[1 << 16];
        setvbuf(f, fbuf, _IOFBF, sizeof fbuf);
        errno = 0;
        if (sim_write_trajectory(f, sim_model_names[m], t, 1) != 0)
            e = errno ? errno : EIO;
        if (fclose(f) != 0 && !e)
            e = errno ? errno : EIO;
    }
    if (close(k.fd) != 0 && !e)
        e = errno;
    if (!e && rename(tmp, fin) != 0)
        e = errno;
    if (e) {
        unlink(tmp);
        return e;
    }
    *size = k.size;
    *sum = key_final(&k.st);
    return 0;
}

static int copy_file(const char *from, const char *to)
{
    int in = open(from, O_RDONLY | O_CLOEXEC), out = -1, e = 0;
    if (in < 0)
        return errno;
    if ((out = open(to, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666)) < 0) {
        e = errno;
        close(in);
        return e;
    }
    char buf[1 << 16];
    for (;;) {
        ssize_t k = read(in, buf, sizeof buf);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            e = errno;
            break;
        }
        if (k == 0)
            break;
        if (run_write_all(out, buf, (size_t)k) != 0) {
            e = errno;
            break;
        }
    }
    close(in);
    if (close(out) != 0 && !e)
        e = errno;
    if (e)
        unlink(to);
    return e;
}

int cache_link_or_copy(const char *from, const char *to)
{
    if (link(from, to) == 0)
        return 0;
    if (errno == EEXIST) { /* a stale name the sweep could not remove */
        unlink(to);
        if (link(from, to) == 0)
            return 0;
    }
    return copy_file(from, to);
}


/* ---- the runner's side ------------------------------------------------------ */

void cache_record_job(run_ctx *c, size_t job, const sim_result *res, const uint64_t *tsize,
                      const uint64_t *tsum, int runner_failed)
{
    if (c->rec_fd < 0 || (c->tasks && !c->tasks->record))
        return;
    cache_record rec;
    if (c->tasks)
        cache_record_fill_task(&rec, c->keys[job], c->r->task_res + job * c->tasks->size,
                               c->tasks->size, runner_failed);
    else
        cache_record_fill(&rec, c->keys[job], c->s->models, res, tsize, tsum);
    if (cache_append(c->rec_fd, &rec, 1, &c->last_sync) != 0) {
        run_set_err(c, RUN_EIO, "cannot write '%s/.results': %s", c->r->outdir, strerror(errno));
        close(c->rec_fd);
        c->rec_fd = -1;
    }
}

static int key_ix_cmp(const void *a, const void *b)
{
    const run_key_ix *x = a, *y = b;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return x->job < y->job ? -1 : x->job > y->job;
}

/* Is the file at path size bytes with key_hash() sum? */
static int file_matches(const char *path, uint64_t size, uint64_t sum)
{
    struct stat st;
    uint64_t h;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode) && (uint64_t)st.st_size == size &&
           shard_file_hash(path, &h) == 0 && h == sum;
}

/* Verify the trajectories a record relies on; a foreign record's come from
 * DIR/trajectories/<id>-<model>.csv (any job with the key) and are put into
 * this run's cache.  Returns 1 when every one is there and intact. */
static int record_trajs_ok(run_ctx *c, const cache_record *rec, const char *dir, int foreign,
                           const run_key_ix *first, const run_key_ix *end)
{
    if (!c->traj)
        return 1;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(c->s->models & SIM_MASK(m)) || rec->res[m].status != SIM_OK)
            continue;
        char own[4300], src[4600];
        cache_path(own, sizeof own, c->r->outdir, rec->key, m);
        if (!foreign) {
            if (!file_matches(own, rec->tsize[m], rec->tsum[m]))
                return 0;
            continue;
        }
        int found = 0;
        for (const run_key_ix *x = first; x < end && !found; x++) {
            snprintf(src, sizeof src, "%s/trajectories/%s-%s.csv", dir, run_job_id(c, x->job),
                     sim_model_names[m]);
            found = file_matches(src, rec->tsize[m], rec->tsum[m]);
        }
        if (!found)
            return 0;
        char tmp[4300];
        int e = ut_tmp_name(tmp, sizeof tmp, own) != 0 ? ENAMETOOLONG
                                                              : cache_link_or_copy(src, tmp);
        if (e || rename(tmp, own) != 0) {
            run_set_err(c, RUN_EIO, "cannot write '%s': %s", own, strerror(e ? e : errno));
            unlink(tmp);
            return 0;
        }
    }
    return 1;
}

/* Did the run that wrote the record write the trajectories of its ok
 * models?  (A file is never empty: it has a header line.) */
static int record_has_trajs(const cache_record *rec)
{
    for (int m = 0; m < SIM_NMODELS; m++)
        if ((rec->models & SIM_MASK(m)) && rec->res[m].status == SIM_OK && rec->tsize[m] == 0)
            return 0;
    return 1;
}

/* Give the jobs of rec (c->kix[a..e), the ones this run owns and has not
 * filled yet) its results. */
static void take_results(run_ctx *c, const cache_record *rec, size_t a, size_t e)
{
    run_results *r = c->r;
    for (size_t x = a; x < e; x++) {
        size_t j = c->kix[x].job;
        run_job *jb = &r->jobs[j];
        if (!shard_owns(&c->o->shard, j) || jb->done)
            continue;
        int ok = 1;
        if (c->tasks) {
            unsigned char *dst = r->task_res + j * c->tasks->size;
            memcpy(dst, rec->task, c->tasks->size);
            ok = c->tasks->ok(c->tasks->data, j, dst);
        }
        for (int m = 0; !c->tasks && m < SIM_NMODELS; m++)
            if (c->s->models & SIM_MASK(m)) {
                jb->res[m] = rec->res[m];
                ok &= rec->res[m].status == SIM_OK;
            }
        jb->done = 1;
        r->ndone++;
        r->nreused++;
        if (ok)
            r->nok++;
        else
            r->nfailed++;
    }
}

/* Take one valid record of dir/.results (path) if this run wants it,
 * counting it as stale or rejected otherwise. */
static void take_record(run_ctx *c, const cache_record *rec, const char *dir, int foreign,
                        const char *path)
{
    const study *s = c->s;
    run_results *r = c->r;
    /* the jobs of this run with the key: kix[a..e) */
    size_t a = 0, b = r->njobs;
    while (a < b) {
        size_t mid = a + (b - a) / 2;
        if (c->kix[mid].key < rec->key)
            a = mid + 1;
        else
            b = mid;
    }
    size_t e = a;
    int wanted = 0, open_job = 0;
    while (e < r->njobs && c->kix[e].key == rec->key) {
        size_t j = c->kix[e].job;
        if (shard_owns(&c->o->shard, j)) {
            wanted = 1;
            open_job |= !r->jobs[j].done;
        }
        e++;
    }
    /* a record of the other kind, or of other models, is not this job's */
    int kind_ok = c->tasks ? (rec->flags & CACHE_F_TASK) && rec->models == 0
                           : !(rec->flags & CACHE_F_TASK) && rec->models == s->models;
    if (!wanted || !kind_ok) {
        r->nstale++;
        return;
    }
    if (!open_job)
        return; /* a duplicate of a record already taken */
    if (!foreign && cache_record_runner_failed(rec))
        return; /* a crash, a timeout, an exit: --resume runs it again */
    if (c->traj && !record_has_trajs(rec)) {
        r->nstale++; /* of a run without trajectories: intact, not what is needed */
        return;
    }
    if (!record_trajs_ok(c, rec, dir, foreign, c->kix + a, c->kix + e)) {
        if (!c->fatal)
            r->nrejected++;
        return;
    }
    take_results(c, rec, a, e);
    if (c->nacc == c->capacc) {
        size_t cap = c->capacc ? 2 * c->capacc : 64;
        cache_record *p = realloc(c->acc, cap * sizeof *p);
        if (!p) {
            run_set_err(c, RUN_ENOMEM, "out of memory reading '%s'", path);
            return;
        }
        c->acc = p;
        c->capacc = cap;
    }
    c->acc[c->nacc++] = *rec;
}

/* Take the verified records of DIR/.results (see runner.h, "Resume"). */
static int load_records(run_ctx *c, const char *dir, int foreign)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/.results", dir);
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT && !foreign)
            return 0; /* nothing to resume from: a fresh start */
        run_set_err(c, foreign ? RUN_EMISSING : RUN_EIO, "cannot read '%s': %s", path,
                    strerror(errno));
        return -1;
    }
    cache_record rec;
    int got;
    while (!c->fatal && (got = cache_record_read(fd, &rec)) != 0) {
        if (got < 0) {
            c->r->nrejected++; /* a record cut short by a kill mid-write */
            break;
        }
        if (!cache_record_valid(&rec))
            c->r->nrejected++; /* damaged, or another build's */
        else
            take_record(c, &rec, dir, foreign, path);
    }
    close(fd);
    return c->fatal ? -1 : 0;
}

static int fill_records(FILE *f, void *ctx)
{
    const run_ctx *c = ctx;
    return c->nacc && fwrite(c->acc, sizeof *c->acc, c->nacc, f) != c->nacc ? -1 : 0;
}

/* Start this run's .results with the accepted records (a new file renamed
 * over the old one: a failure here leaves the old cache), then keep it open
 * for appending. */
static int open_records(run_ctx *c)
{
    char fin[4200];
    snprintf(fin, sizeof fin, "%s/.results", c->r->outdir);
    if (ut_write_file(fin, fill_records, c) != 0) {
        run_set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(errno));
        return -1;
    }
    /* the rename itself survives a crash of the machine only once the
     * directory is synced */
    if (ut_fsync_path(c->r->outdir) != 0) {
        run_set_err(c, RUN_EIO, "cannot sync '%s': %s", c->r->outdir, strerror(errno));
        return -1;
    }
    /* we hold the lock: the file renamed into place is the one appended to */
    int fd = open(fin, O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0) {
        run_set_err(c, RUN_EIO, "cannot write '%s': %s", fin, strerror(errno));
        return -1;
    }
    c->rec_fd = fd;
    c->last_sync = ut_now_mono();
    return 0;
}

int cache_prepare(run_ctx *c)
{
    const study *s = c->s;
    run_results *r = c->r;
    size_t njobs = r->njobs;
    if (!(c->keys = calloc(njobs + 1, sizeof *c->keys)) ||
        !(c->kix = calloc(njobs + 1, sizeof *c->kix)) ||
        !(c->todo = calloc(njobs + 1, sizeof *c->todo))) {
        run_set_err(c, RUN_ENOMEM, "out of memory");
        return -1;
    }
    /* the keys, sorted with their jobs: a record finds its jobs by bsearch */
    for (size_t i = 0; i < njobs; i++) {
        c->keys[i] = c->tasks ? c->tasks->keys[i] : key_job(&s->jobs[i].cfg);
        c->kix[i] = (run_key_ix){c->keys[i], i};
        r->nwant += shard_owns(&c->o->shard, i);
    }
    qsort(c->kix, njobs, sizeof *c->kix, key_ix_cmp);
    /* a killed runner's leftovers go first, before anything is trusted */
    outputs_sweep_stale(c);
    if (c->o->nseed > 0) {
        for (int k = 0; k < c->o->nseed; k++)
            if (load_records(c, c->o->seed_dirs[k], 1) != 0)
                return -1;
    } else if (c->o->resume && load_records(c, r->outdir, 0) != 0) {
        return -1;
    }
    /* the accepted keys, sorted: the sweep keeps the cache files they name */
    if (c->nacc && !(c->reused_key = calloc(c->nacc, sizeof *c->reused_key))) {
        run_set_err(c, RUN_ENOMEM, "out of memory");
        return -1;
    }
    for (size_t i = 0; i < c->nacc; i++)
        c->reused_key[i] = c->acc[i].key;
    c->nreused_key = c->nacc;
    if (c->nreused_key) /* qsort(NULL, 0, ...) is undefined */
        qsort(c->reused_key, c->nreused_key, sizeof *c->reused_key, ut_cmp_u64);
    outputs_sweep_cache(c); /* on a fresh run: the whole old cache */
    if (open_records(c) != 0)
        return -1;
    /* what is left to compute; merge computes nothing, so any is an error */
    for (size_t i = 0; i < njobs; i++)
        if (shard_owns(&c->o->shard, i) && !r->jobs[i].done)
            c->todo[c->ntodo++] = i;
    if (c->o->nseed > 0 && c->ntodo > 0) {
        char ids[256] = "";
        size_t len = 0;
        for (size_t k = 0; k < c->ntodo && k < 8; k++)
            len += (size_t)snprintf(ids + len, sizeof ids - len, "%s%s", k ? ", " : "",
                                    run_job_id(c, c->todo[k]));
        run_set_err(c, RUN_EMISSING, "%zu job%s without a valid result in the shards (%s%s)",
                c->ntodo, c->ntodo == 1 ? "" : "s", ids, c->ntodo > 8 ? ", ..." : "");
        return -1;
    }
    return 0;
}

