/* gen.c - generations of the output set, the commit's switch, and the
 * run layer's deletions (see gen.h). */
#include "run/gen.h"

#include "job/sim.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

const gen_name gen_names[GEN_NNAMES] = {
    {"trajectories", 1, GEN_SWEEP},    {"figures", 1, GEN_SWEEP | GEN_FIT},
    {"manifest.txt", 0, GEN_SWEEP | GEN_FIT}, {"sensitivity.csv", 0, GEN_SWEEP},
    {"models.csv", 0, GEN_FIT},        {"shared.csv", 0, GEN_FIT},
    {"study.json", 0, GEN_SWEEP | GEN_FIT},   {"fits.csv", 0, GEN_FIT},
    {"summary.csv", 0, GEN_SWEEP},
};

/* ---- names ------------------------------------------------------------------ */

/* Skip one or more digits; NULL when there is none. */
static const char *digits(const char *s)
{
    if (!isdigit((unsigned char)*s))
        return NULL;
    while (isdigit((unsigned char)*s))
        s++;
    return s;
}

/* Is s a whole temporary suffix (what follows ".tmp")? */
static int tmp_suffix(const char *s)
{
    const char *p;
    if (*s != '.')
        /* the PNG writer's ".tmpPID.N" */
        return (p = digits(s)) && *p == '.' && (p = digits(p + 1)) && !*p;
    s++;
    if (*s == 'r') { /* ".tmp.rRANK-PID" of older MPI ranks */
        if (!(p = digits(s + 1)) || *p != '-' || !(p = digits(p + 1)))
            return 0;
    } else if (!(p = digits(s))) {
        return 0;
    }
    return !*p || (*p == '.' && (p = digits(p + 1)) && !*p);
}

size_t gen_tmp_base(const char *name)
{
    for (const char *p = strstr(name, ".tmp"); p; p = strstr(p + 1, ".tmp"))
        if (p > name && tmp_suffix(p + 4))
            return (size_t)(p - name);
    return 0;
}

/* Is name[0..n) "<digits>-<model>.csv" (a trajectory), or with hex16 a
 * cache file "<16 hex>-<model>.csv"? */
static int model_csv(const char *name, size_t n, int hex16)
{
    size_t i = 0;
    if (hex16) {
        for (; i < 16 && i < n && isxdigit((unsigned char)name[i]); i++)
            ;
        if (i != 16)
            return 0;
    } else {
        for (; i < n && isdigit((unsigned char)name[i]); i++)
            ;
        if (i == 0)
            return 0;
    }
    if (i >= n || name[i++] != '-')
        return 0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        size_t l = strlen(sim_model_names[m]);
        if (n == i + l + 4 && !strncmp(name + i, sim_model_names[m], l) &&
            !strncmp(name + i + l, ".csv", 4))
            return 1;
    }
    return 0;
}

/* [A-Za-z0-9_.-]+: a figure name of study.h. */
static int fig_name(const char *name, size_t n)
{
    if (!n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (!isalnum((unsigned char)name[i]) && !strchr("_.-", name[i]))
            return 0;
    return 1;
}

/* A figure's file: a figure name then .png, .csv or .webp (the figure
 * module's extensions: the animation writes NAME.webp). */
static int fig_file(const char *name, size_t n)
{
    if (n >= 5 && (!strncmp(name + n - 4, ".png", 4) || !strncmp(name + n - 4, ".csv", 4)))
        return fig_name(name, n - 4);
    if (n >= 6 && !strncmp(name + n - 5, ".webp", 5))
        return fig_name(name, n - 5);
    return 0;
}

/* A frame of an animation's strip (figures/NAME-frames/NNN.png). */
static int frame_file(const char *name, size_t n)
{
    if (n < 5 || strncmp(name + n - 4, ".png", 4))
        return 0;
    for (size_t i = 0; i < n - 4; i++)
        if (!isdigit((unsigned char)name[i]))
            return 0;
    return 1;
}

/* A strip's folder: a figure name then "-frames". */
static int frames_dir(const char *name)
{
    size_t n = strlen(name), k = strlen("-frames");
    return n > k && !strcmp(name + n - k, "-frames") && fig_name(name, n - k);
}

static int top_file(const char *name, size_t n)
{
    for (int k = 0; k < GEN_NNAMES; k++)
        if (!gen_names[k].dir && strlen(gen_names[k].name) == n &&
            !strncmp(name, gen_names[k].name, n))
            return 1;
    return 0;
}

enum { OWN_TOP, OWN_TRAJ, OWN_FIG, OWN_FRAME, OWN_CACHE_TMP, OWN_OUT_TMP };

/* Does the engine own name in a directory of this kind (itself or as a
 * temporary)? */
static int owned(const char *name, int kind)
{
    size_t n = strlen(name), b = gen_tmp_base(name);
    switch (kind) {
    case OWN_TOP: return top_file(name, n) || (b && top_file(name, b));
    case OWN_TRAJ: return model_csv(name, n, 0) || (b && model_csv(name, b, 0));
    case OWN_FIG: return fig_file(name, n) || (b && fig_file(name, b));
    case OWN_FRAME: return frame_file(name, n) || (b && frame_file(name, b));
    case OWN_CACHE_TMP: return b && model_csv(name, b, 1);
    case OWN_OUT_TMP:
        if (!b)
            return 0;
        if ((b == strlen(".results") && !strncmp(name, ".results", b)) ||
            (b == strlen(GEN_CURRENT) && !strncmp(name, GEN_CURRENT, b)))
            return 1;
        for (int k = 0; k < GEN_NNAMES; k++)
            if (strlen(gen_names[k].name) == b && !strncmp(name, gen_names[k].name, b))
                return 1;
        return 0;
    default: return 0;
    }
}

static int drop_kind(const char *name, void *ctx)
{
    return owned(name, *(const int *)ctx);
}

static int valid_gen(const char *name)
{
    size_t n = strlen(name), p = strlen(GEN_PREFIX);
    if (n <= p || n >= GEN_NAMELEN || strncmp(name, GEN_PREFIX, p))
        return 0;
    for (size_t i = p; i < n; i++)
        if (!isalnum((unsigned char)name[i]) && name[i] != '-')
            return 0;
    return 1;
}

/* ---- directories ------------------------------------------------------------ */

int gen_open_sub(int dirfd, const char *sub)
{
    return openat(dirfd, sub, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
}

/* A DIR of its own over dirfd (a new open file description, so that the
 * position of another DIR on the same directory is not shared). */
static DIR *dir_of(int dirfd)
{
    int fd = openat(dirfd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    DIR *d = fd >= 0 ? fdopendir(fd) : NULL;
    if (!d && fd >= 0)
        close(fd);
    return d;
}

void gen_sweep_dir(int dirfd, int (*drop)(const char *name, void *ctx), void *ctx)
{
    DIR *d = dirfd >= 0 ? dir_of(dirfd) : NULL;
    if (!d)
        return;
    struct dirent *e;
    struct stat st;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || !drop(e->d_name, ctx))
            continue;
        if (fstatat(dirfd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 && !S_ISDIR(st.st_mode))
            unlinkat(dirfd, e->d_name, 0);
    }
    closedir(d);
}

int gen_open_out(const char *outdir, char *err, size_t errlen)
{
    int fd = open(outdir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        snprintf(err, errlen, "cannot open directory '%s': %s", outdir, strerror(errno));
    return fd;
}

/* What st is, for a message. */
static const char *kind_of(const struct stat *st)
{
    return S_ISLNK(st->st_mode)    ? "a symlink"
           : S_ISDIR(st->st_mode)  ? "a directory"
           : S_ISREG(st->st_mode)  ? "a regular file"
           : S_ISFIFO(st->st_mode) ? "a FIFO"
           : S_ISSOCK(st->st_mode) ? "a socket"
                                   : "a device";
}

/* Is name of outfd a symlink whose text is exactly want? */
static int link_is(int outfd, const char *name, const char *want)
{
    char buf[GEN_NAMELEN + 32];
    ssize_t k = readlinkat(outfd, name, buf, sizeof buf - 1);
    if (k < 0)
        return 0;
    buf[k] = '\0';
    return !strcmp(buf, want);
}

static void want_link(char *buf, size_t len, int k)
{
    snprintf(buf, len, GEN_CURRENT "/%s", gen_names[k].name);
}

int gen_current(int outfd, char *cur)
{
    char buf[GEN_NAMELEN + 32];
    ssize_t k = readlinkat(outfd, GEN_CURRENT, buf, sizeof buf - 1);
    if (k < 0)
        return 0;
    buf[k] = '\0';
    if (!valid_gen(buf)) /* also: shorter than GEN_NAMELEN */
        return 0;
    memcpy(cur, buf, (size_t)k + 1);
    return 1;
}

int gen_check(int outfd, const char *outdir, char *err, size_t errlen)
{
    struct stat st;
    static const char advice[] = "move it away or choose another --out";
    if (fstatat(outfd, ".cache", &st, AT_SYMLINK_NOFOLLOW) == 0 && !S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "'%s/.cache' is %s, not a directory: the engine keeps its results "
                 "cache there and never writes or deletes through a link it did not make; %s",
                 outdir, kind_of(&st), advice);
        return -1;
    }
    if (fstatat(outfd, ".results", &st, AT_SYMLINK_NOFOLLOW) == 0 && !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "'%s/.results' is %s, not a regular file: the engine keeps its "
                 "records there; %s", outdir, kind_of(&st), advice);
        return -1;
    }
    char cur[GEN_NAMELEN];
    if (fstatat(outfd, GEN_CURRENT, &st, AT_SYMLINK_NOFOLLOW) == 0 && !gen_current(outfd, cur)) {
        snprintf(err, errlen, "'%s/" GEN_CURRENT "' is %s, not the engine's link to its current "
                 "outputs; %s", outdir, kind_of(&st), advice);
        return -1;
    }
    for (int k = 0; k < GEN_NNAMES; k++) {
        char want[64];
        want_link(want, sizeof want, k);
        if (fstatat(outfd, gen_names[k].name, &st, AT_SYMLINK_NOFOLLOW) != 0)
            continue; /* absent: made at the commit */
        if (S_ISLNK(st.st_mode) && link_is(outfd, gen_names[k].name, want))
            continue;
        /* an earlier output (or a file the user put in its place): adopted */
        if (gen_names[k].dir ? S_ISDIR(st.st_mode) : S_ISREG(st.st_mode))
            continue;
        snprintf(err, errlen, "'%s/%s' is %s, not the engine's link to %s: the engine does not "
                 "write, replace or delete through it; %s", outdir, gen_names[k].name,
                 kind_of(&st), want, advice);
        return -1;
    }
    return 0;
}

/* Remove the owned files of g/sub and g/sub itself when empty (sub a link:
 * the link, as an adoption prepared it). */
static void remove_sub(int gfd, const char *sub, int kind)
{
    struct stat st;
    if (fstatat(gfd, sub, &st, AT_SYMLINK_NOFOLLOW) != 0)
        return;
    if (S_ISLNK(st.st_mode)) {
        unlinkat(gfd, sub, 0);
        return;
    }
    int sfd = gen_open_sub(gfd, sub);
    if (sfd < 0)
        return;
    gen_sweep_dir(sfd, drop_kind, &kind);
    if (kind == OWN_FIG) { /* the animations' strips: their frames, then the folder */
        DIR *d = dir_of(sfd);
        struct dirent *e;
        while (d && (e = readdir(d)))
            if (frames_dir(e->d_name) && e->d_name[0] != '.')
                remove_sub(sfd, e->d_name, OWN_FRAME);
        if (d)
            closedir(d);
    }
    close(sfd);
    unlinkat(gfd, sub, AT_REMOVEDIR); /* fails, and stays, when something else is left */
}

int gen_remove(int outfd, const char *g)
{
    if (!valid_gen(g))
        return 0;
    int gfd = gen_open_sub(outfd, g);
    if (gfd < 0)
        return errno == ENOENT;
    remove_sub(gfd, "trajectories", OWN_TRAJ);
    remove_sub(gfd, "figures", OWN_FIG);
    int top = OWN_TOP;
    gen_sweep_dir(gfd, drop_kind, &top);
    close(gfd);
    return unlinkat(outfd, g, AT_REMOVEDIR) == 0;
}

int gen_cache_name(const char *name)
{
    size_t b = gen_tmp_base(name);
    return model_csv(name, strlen(name), 1) ? 1 : b && model_csv(name, b, 1) ? 2 : 0;
}

void gen_sweep(int outfd, int gens, const char *keep)
{
    int kind = OWN_OUT_TMP;
    gen_sweep_dir(outfd, drop_kind, &kind);
    int cfd = gen_open_sub(outfd, ".cache");
    if (cfd >= 0) {
        kind = OWN_CACHE_TMP;
        gen_sweep_dir(cfd, drop_kind, &kind);
        close(cfd);
    }
    DIR *d = gens ? dir_of(outfd) : NULL;
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d)))
        if (valid_gen(e->d_name) && (!keep || strcmp(e->d_name, keep)))
            gen_remove(outfd, e->d_name);
    closedir(d);
}

int gen_create(int outfd, const char *outdir, int subdirs, char *g, char *err, size_t errlen)
{
    static unsigned counter;
    int rc = -1;
    for (int attempt = 0; attempt < 100 && rc != 0; attempt++) {
        snprintf(g, GEN_NAMELEN, GEN_PREFIX "%lld-%ld-%u", (long long)time(NULL), (long)getpid(),
                 counter++);
        rc = mkdirat(outfd, g, 0777);
        if (rc != 0 && errno != EEXIST)
            break;
    }
    if (rc != 0) {
        snprintf(err, errlen, "cannot create directory '%s/%s': %s", outdir, g, strerror(errno));
        return -1;
    }
    const char *sub[2] = {subdirs & GEN_FIGURES ? "figures" : NULL,
                          subdirs & GEN_TRAJECTORIES ? "trajectories" : NULL};
    for (int i = 0; i < 2; i++) {
        if (!sub[i])
            continue;
        char p[GEN_NAMELEN + 16];
        snprintf(p, sizeof p, "%s/%s", g, sub[i]);
        if (mkdirat(outfd, p, 0777) != 0) {
            snprintf(err, errlen, "cannot create directory '%s/%s': %s", outdir, p, strerror(errno));
            gen_remove(outfd, g);
            return -1;
        }
    }
    return 0;
}

/* Open g/sub of outfd, never through a link. */
static int open_gen_sub(int outfd, const char *g, const char *sub)
{
    int gfd = gen_open_sub(outfd, g);
    if (gfd < 0)
        return -1;
    int sfd = gen_open_sub(gfd, sub);
    close(gfd);
    return sfd;
}

static const struct {
    const char *sub;
    int kind;
} carried[2] = {{"trajectories", OWN_TRAJ}, {"figures", OWN_FIG}};

/* The files of from's trajectories/ and figures/ the engine does not own
 * (never a directory): hard-linked into to (undo 0), or, after the switch
 * (undo 1), their names in from removed where to has the same inode, so
 * that from can go. */
static void carry(int outfd, const char *from, const char *to, int undo)
{
    for (int i = 0; i < 2; i++) {
        int ffd = open_gen_sub(outfd, from, carried[i].sub);
        int tfd = open_gen_sub(outfd, to, carried[i].sub);
        DIR *d = ffd >= 0 && tfd >= 0 ? dir_of(ffd) : NULL;
        struct dirent *e;
        struct stat a, b;
        while (d && (e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") ||
                owned(e->d_name, carried[i].kind) ||
                fstatat(ffd, e->d_name, &a, AT_SYMLINK_NOFOLLOW) != 0 || S_ISDIR(a.st_mode))
                continue;
            if (!undo)
                linkat(ffd, e->d_name, tfd, e->d_name, 0); /* a link is linked as itself */
            else if (fstatat(tfd, e->d_name, &b, AT_SYMLINK_NOFOLLOW) == 0 &&
                     a.st_dev == b.st_dev && a.st_ino == b.st_ino)
                unlinkat(ffd, e->d_name, 0);
        }
        if (d)
            closedir(d);
        if (ffd >= 0)
            close(ffd);
        if (tfd >= 0)
            close(tfd);
    }
}

void gen_carry(int outfd, const char *from, const char *to)
{
    carry(outfd, from, to, 0);
}

int gen_retire(int outfd, const char *old, const char *neu)
{
    carry(outfd, old, neu, 1);
    return gen_remove(outfd, old);
}

int gen_link(int outfd, const char *outdir, int k, const char *cur, char *err, size_t errlen)
{
    const char *name = gen_names[k].name;
    char want[64], slot[GEN_NAMELEN + 32];
    struct stat st;
    want_link(want, sizeof want, k);
    if (fstatat(outfd, name, &st, AT_SYMLINK_NOFOLLOW) != 0) {
        if (symlinkat(want, outfd, name) == 0)
            return 1;
        snprintf(err, errlen, "cannot create the link '%s/%s': %s", outdir, name, strerror(errno));
        return -1;
    }
    if (S_ISLNK(st.st_mode) && link_is(outfd, name, want))
        return 0;
    if (!(gen_names[k].dir ? S_ISDIR(st.st_mode) : S_ISREG(st.st_mode)) || !cur || !*cur) {
        snprintf(err, errlen, "'%s/%s' is %s, not the engine's link to %s", outdir, name,
                 kind_of(&st), want);
        return -1;
    }
    /* an earlier output: into the current generation, its link in its
     * place, in one exchange (a reader sees the old file throughout) */
    snprintf(slot, sizeof slot, "%s/%s", cur, name);
    if (fstatat(outfd, slot, &st, AT_SYMLINK_NOFOLLOW) == 0) {
        /* a link prepared by an adoption that was killed; or the
         * generation's own copy, where the name's link was replaced by a
         * file (sed -i, an editor): the file at the name is the one readers
         * see, so it is the one kept until the switch */
        if (S_ISLNK(st.st_mode) || S_ISREG(st.st_mode)) {
            unlinkat(outfd, slot, 0);
        } else if (S_ISDIR(st.st_mode)) {
            int gfd = gen_open_sub(outfd, cur);
            if (gfd >= 0) {
                remove_sub(gfd, name, strcmp(name, "figures") ? OWN_TRAJ : OWN_FIG);
                close(gfd);
            }
        }
        if (fstatat(outfd, slot, &st, AT_SYMLINK_NOFOLLOW) == 0) {
            snprintf(err, errlen, "cannot adopt '%s/%s': '%s/%s' exists and holds files the "
                     "engine did not write", outdir, name, outdir, slot);
            return -1;
        }
    }
    if (symlinkat(want, outfd, slot) != 0)
        goto fail;
    if (renameat2(outfd, name, outfd, slot, RENAME_EXCHANGE) == 0)
        return 1;
    if (errno != EINVAL && errno != ENOSYS)
        goto fail;
    /* a file system without the exchange: move, then link (a moment without the name) */
    if (unlinkat(outfd, slot, 0) != 0 || renameat(outfd, name, outfd, slot) != 0 ||
        symlinkat(want, outfd, name) != 0)
        goto fail;
    return 1;
fail:
    snprintf(err, errlen, "cannot adopt '%s/%s' into '%s/%s': %s", outdir, name, outdir, slot,
             strerror(errno));
    return -1;
}

void gen_unlink(int outfd, int k)
{
    char want[64];
    want_link(want, sizeof want, k);
    if (link_is(outfd, gen_names[k].name, want))
        unlinkat(outfd, gen_names[k].name, 0);
}

int gen_switch(int outfd, const char *outdir, const char *g, char *err, size_t errlen)
{
    static unsigned counter;
    char tmp[64];
    int rc = -1;
    for (int attempt = 0; attempt < 100 && rc != 0; attempt++) {
        snprintf(tmp, sizeof tmp, GEN_CURRENT ".tmp.%ld.%u", (long)getpid(), counter++);
        rc = symlinkat(g, outfd, tmp);
        if (rc != 0 && errno != EEXIST)
            break;
    }
    if (rc != 0 || renameat(outfd, tmp, outfd, GEN_CURRENT) != 0) {
        snprintf(err, errlen, "cannot switch '%s/" GEN_CURRENT "' to '%s': %s", outdir, g,
                 strerror(errno));
        if (rc == 0)
            unlinkat(outfd, tmp, 0);
        return -1;
    }
    if (fsync(outfd) != 0) {
        snprintf(err, errlen, "cannot sync '%s': %s", outdir, strerror(errno));
        return -1;
    }
    return 0;
}
