/* util.c - see util.h. */
#include "util/util.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

int ut_mkdir_p(const char *path)
{
    char buf[4096];
    if (!path || !*path) {
        errno = ENOENT;
        return -1;
    }
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf) {
        errno = ENAMETOOLONG;
        return -1;
    }
    /* each prefix ending at a '/', then the whole path */
    for (char *p = buf + 1;; p++) {
        if (*p && *p != '/')
            continue;
        char c = *p;
        *p = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return -1;
        /* EEXIST says a name exists, not that it is a directory */
        struct stat st;
        if (stat(buf, &st) != 0)
            return -1;
        if (!S_ISDIR(st.st_mode)) {
            errno = ENOTDIR;
            return -1;
        }
        if (!(*p = c))
            break;
        while (p[1] == '/')
            p++; /* "a//b" */
        if (!p[1])
            break; /* trailing slash */
    }
    return 0;
}

double ut_now_mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int ut_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    if (isnan(x) || isnan(y))
        return isnan(x) - isnan(y);
    return (x > y) - (x < y);
}

int ut_cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int ut_cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

int ut_faults_parse(const char *value, ut_fault **out, size_t *n)
{
    *out = NULL;
    *n = 0;
    if (!value || !*value)
        return 0;
    size_t cap = 1;
    for (const char *p = value; *p; p++)
        cap += *p == ',';
    ut_fault *f = calloc(cap, sizeof *f);
    if (!f) {
        errno = ENOMEM;
        return -1;
    }
    size_t k = 0;
    const char *p = value;
    while (*p) {
        char *end;
        long id = strtol(p, &end, 10);
        if (end == p || *end != ':')
            goto bad;
        p = end + 1;
        long kind = strtol(p, &end, 10);
        if (end == p || kind < 1 || kind > 4 || id < 1 || (*end && *end != ','))
            goto bad;
        f[k++] = (ut_fault){id - 1, (int)kind};
        p = *end ? end + 1 : end;
    }
    *out = f;
    *n = k;
    return 0;
bad:
    free(f);
    errno = EINVAL;
    return -1;
}

int ut_fault_of(const ut_fault *f, size_t n, size_t job)
{
    for (size_t i = 0; i < n; i++)
        if (f[i].job == (long)job)
            return f[i].kind;
    return 0;
}

/* ---- writing a file into place --------------------------------------------- */

int ut_is_temp_name(const char *name)
{
    return name && strstr(name, ".tmp.") != NULL;
}

int ut_fsync_path(const char *path)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    int rc = fsync(fd), e = errno;
    close(fd);
    errno = e;
    return rc;
}

int ut_tmp_name(char *buf, size_t len, const char *final)
{
    static unsigned counter;
    int k = snprintf(buf, len, "%s.tmp.%ld.%u", final, (long)getpid(), counter++);
    if (k < 0 || (size_t)k >= len) {
        errno = ENAMETOOLONG;
        return -1;
    }
    return 0;
}

int ut_tmp_open(char *buf, size_t len, const char *final)
{
    /* O_EXCL: concurrent writers (workers, ranks on nodes that share a pid)
     * never collide; the counter moves on past a name that exists */
    for (int attempt = 0; attempt < 100; attempt++) {
        if (ut_tmp_name(buf, len, final) != 0)
            return -1;
        int fd = open(buf, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0 || errno != EEXIST)
            return fd;
    }
    return -1;
}

static void out_reset(ut_out *o)
{
    free(o->final);
    free(o->tmp);
    *o = (ut_out){0};
}

int ut_out_open(ut_out *o, const char *path)
{
    *o = (ut_out){0};
    if (!path || !*path) {
        errno = ENOENT;
        return -1;
    }
    if (!(o->final = strdup(path))) {
        errno = ENOMEM;
        return -1;
    }
    if (!strcmp(path, "-")) {
        o->direct = 1;
        o->f = stdout;
        return 0;
    }
    /* stat follows a symlink: a link to a regular file is replaced as a
     * file would be (the link's own target is not written through), a link
     * to a device or FIFO is written through, never replaced */
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
        if (S_ISDIR(st.st_mode)) {
            out_reset(o);
            errno = EISDIR;
            return -1;
        }
        o->direct = 1;
        if (!(o->f = fopen(path, "w"))) {
            int e = errno;
            out_reset(o);
            errno = e;
            return -1;
        }
        return 0;
    }
    /* same directory as path, so rename() is atomic */
    size_t len = strlen(path) + 48;
    if (!(o->tmp = malloc(len))) {
        out_reset(o);
        errno = ENOMEM;
        return -1;
    }
    int fd = ut_tmp_open(o->tmp, len, path);
    if (fd < 0 || !(o->f = fdopen(fd, "w"))) {
        int e = errno;
        if (fd >= 0) {
            close(fd);
            unlink(o->tmp);
        }
        out_reset(o);
        errno = e;
        return -1;
    }
    return 0;
}

int ut_out_commit(ut_out *o)
{
    if (!o->f) {
        out_reset(o);
        errno = EBADF;
        return -1;
    }
    int rc = 0, e = 0;
    if (ferror(o->f) || fflush(o->f) != 0)
        rc = -1, e = errno ? errno : EIO;
    /* durable before the rename: a crash of the machine must not leave the
     * final name pointing at an empty file */
    if (!rc && !o->direct && fsync(fileno(o->f)) != 0)
        rc = -1, e = errno;
    if (o->f != stdout && fclose(o->f) != 0 && !rc)
        rc = -1, e = errno;
    o->f = NULL;
    if (!rc && o->tmp && rename(o->tmp, o->final) != 0)
        rc = -1, e = errno;
    if (rc && o->tmp)
        unlink(o->tmp);
    out_reset(o);
    if (rc)
        errno = e;
    return rc;
}

void ut_out_abort(ut_out *o)
{
    int e = errno;
    if (o->f && o->f != stdout)
        fclose(o->f);
    else if (o->f)
        fflush(o->f);
    o->f = NULL;
    if (o->tmp)
        unlink(o->tmp);
    out_reset(o);
    errno = e;
}

int ut_write_file(const char *path, int (*fill)(FILE *f, void *ctx), void *ctx)
{
    ut_out o;
    if (ut_out_open(&o, path) != 0)
        return -1;
    int rc = fill(o.f, ctx);
    if (rc) {
        ut_out_abort(&o);
        return rc;
    }
    return ut_out_commit(&o);
}

int ut_parse_number(const char *s, double *v)
{
    const char *p = s;
    int neg = 0;
    if (*p == '+' || *p == '-')
        neg = *p++ == '-';
    if (!strcmp(p, ".inf") || !strcmp(p, ".Inf") || !strcmp(p, ".INF")) {
        *v = neg ? -HUGE_VAL : HUGE_VAL;
        return 1;
    }
    if (p == s && (!strcmp(p, ".nan") || !strcmp(p, ".NaN") || !strcmp(p, ".NAN"))) {
        *v = (double)NAN;
        return 1;
    }
    size_t nd = 0;
    while (isdigit((unsigned char)*p))
        p++, nd++;
    if (*p == '.') {
        p++;
        while (isdigit((unsigned char)*p))
            p++, nd++;
    }
    if (!nd)
        return 0;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!isdigit((unsigned char)*p))
            return 0;
        while (isdigit((unsigned char)*p))
            p++;
    }
    if (*p)
        return 0;
    /* beyond double's range the value rounds, as strtod rounds it (to
     * +-inf or to 0), and the setting's own range check rejects it by name */
    *v = strtod(s, NULL);
    return 1;
}

void ut_csv_field(FILE *f, const char *s)
{
    size_t n = strlen(s);
    if (!strpbrk(s, ",\"\r\n") && !(n && (s[0] == ' ' || s[n - 1] == ' '))) {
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
