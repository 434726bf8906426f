/* unit_util.c - the utilities (util.h): mkdir -p refuses a file in the way,
 * the fault list parses and refuses what it should, and ut_out writes a
 * regular file through one temporary name, leaves the old file whole on
 * abort, and writes devices and FIFOs directly instead of replacing them. */
#include "util/util.h"

#include "check.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <dirent.h>
#include <unistd.h>

static int count_temps(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        n += ut_is_temp_name(e->d_name);
    if (d)
        closedir(d);
    return n;
}

static char *slurp(const char *path)
{
    static char buf[256];
    FILE *f = fopen(path, "r");
    if (!f)
        return NULL;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    return buf;
}

static int fill_hello(FILE *f, void *ctx)
{
    return fputs(ctx, f) < 0 ? -1 : 0;
}

static int fill_fail(FILE *f, void *ctx)
{
    (void)ctx;
    fputs("partial", f);
    return 7;
}

int main(void)
{
    char dir[] = "/tmp/unit_util.XXXXXX", p[512];
    CHECK(mkdtemp(dir) != NULL, "mkdtemp");

    /* mkdir -p */
    snprintf(p, sizeof p, "%s/a/b//c/", dir);
    CHECK(ut_mkdir_p(p) == 0, "mkdir -p %s: %s", p, strerror(errno));
    snprintf(p, sizeof p, "%s/a/b/c", dir);
    struct stat st;
    CHECK(stat(p, &st) == 0 && S_ISDIR(st.st_mode), "a/b/c is a directory");
    CHECK(ut_mkdir_p(p) == 0, "mkdir -p of an existing directory succeeds");
    snprintf(p, sizeof p, "%s/file", dir);
    FILE *f = fopen(p, "w");
    fclose(f);
    CHECK(ut_mkdir_p(p) == -1 && errno == ENOTDIR, "a file in the way: ENOTDIR");
    snprintf(p, sizeof p, "%s/file/sub", dir);
    CHECK(ut_mkdir_p(p) == -1 && errno == ENOTDIR, "a file as a parent: ENOTDIR");

    /* comparisons */
    double d[] = {3, NAN, -1, 2};
    qsort(d, 4, sizeof d[0], ut_cmp_double);
    CHECK(d[0] == -1 && d[1] == 2 && d[2] == 3 && isnan(d[3]), "doubles sorted, NaN last");
    const char *s[] = {"b", "a", "c"};
    qsort(s, 3, sizeof s[0], ut_cmp_str);
    CHECK(!strcmp(s[0], "a") && !strcmp(s[2], "c"), "strings sorted");
    uint64_t u[] = {UINT64_MAX, 0, 5};
    qsort(u, 3, sizeof u[0], ut_cmp_u64);
    CHECK(u[0] == 0 && u[2] == UINT64_MAX, "u64 sorted without overflow");

    /* faults */
    ut_fault *fl;
    size_t nf;
    CHECK(ut_faults_parse("3:2,10:4", &fl, &nf) == 0 && nf == 2, "two faults");
    CHECK(ut_fault_of(fl, nf, 2) == 2 && ut_fault_of(fl, nf, 9) == 4 && ut_fault_of(fl, nf, 0) == 0,
          "faults by 0-based job");
    free(fl);
    CHECK(ut_faults_parse(NULL, &fl, &nf) == 0 && !fl && nf == 0, "no variable: no fault");
    const char *bad[] = {"3", "3:", "3:5", "0:1", "x:1", "3:1;4:1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(ut_faults_parse(bad[i], &fl, &nf) == -1 && errno == EINVAL, "'%s' refused", bad[i]);

    /* writing into place */
    snprintf(p, sizeof p, "%s/out.txt", dir);
    CHECK(ut_write_file(p, fill_hello, (void *)"one") == 0, "write new file");
    CHECK(!strcmp(slurp(p), "one"), "content written");
    CHECK(ut_write_file(p, fill_fail, NULL) == 7, "fill's code returned");
    CHECK(!strcmp(slurp(p), "one"), "old file whole after a failed fill");
    CHECK(count_temps(dir) == 0, "no temporary left after abort");
    ut_out o;
    CHECK(ut_out_open(&o, p) == 0 && o.tmp && ut_is_temp_name(strrchr(o.tmp, '/') + 1),
          "temporary name has the marker");
    fputs("two", o.f);
    CHECK(!strcmp(slurp(p), "one"), "old content until commit");
    CHECK(ut_out_commit(&o) == 0 && !strcmp(slurp(p), "two"), "commit renames into place");

    /* a symlink to a regular file is replaced by a file, its target kept */
    char link[512];
    snprintf(link, sizeof link, "%s/link.txt", dir);
    CHECK(symlink(p, link) == 0, "symlink");
    CHECK(ut_write_file(link, fill_hello, (void *)"three") == 0, "write over a symlink to a file");
    CHECK(!strcmp(slurp(p), "two"), "the link's target untouched");

    /* a device is written, never replaced */
    CHECK(ut_write_file("/dev/null", fill_hello, (void *)"x") == 0, "write /dev/null");
    CHECK(stat("/dev/null", &st) == 0 && S_ISCHR(st.st_mode), "/dev/null still a device");
    CHECK(ut_write_file("/dev/full", fill_hello, (void *)"x") == -1 && errno == ENOSPC,
          "/dev/full: ENOSPC reported");
    snprintf(p, sizeof p, "%s/a", dir);
    CHECK(ut_out_open(&o, p) == -1 && errno == EISDIR, "a directory refused");

    /* a FIFO is written directly (a reader on the other end) */
    char fifo[512];
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    CHECK(mkfifo(fifo, 0600) == 0, "mkfifo");
    int rd = open(fifo, O_RDONLY | O_NONBLOCK);
    CHECK(ut_write_file(fifo, fill_hello, (void *)"fifo") == 0, "write to a FIFO");
    char got[8] = "";
    CHECK(read(rd, got, sizeof got - 1) == 4 && !strcmp(got, "fifo"), "FIFO reader got the bytes");
    close(rd);
    CHECK(stat(fifo, &st) == 0 && S_ISFIFO(st.st_mode), "the FIFO is still a FIFO");
    CHECK(count_temps(dir) == 0, "no temporary left");

    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "cleanup of %s failed\n", dir);
    return check_done("util");
}
