/* fit_pool.c - forked workers over a shared task counter (fit_pool.h). */
#include "fit/fit_pool.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

typedef struct shared_head {
    size_t next; /* the next task to take */
} shared_head;

static void worker(shared_head *h, unsigned char *done, char *res, size_t n, size_t size,
                   fit_task_fn fn, void *data)
{
    for (;;) {
        size_t i = __atomic_fetch_add(&h->next, 1, __ATOMIC_RELAXED);
        if (i >= n)
            return;
        fn(i, res + i * size, data);
        __atomic_store_n(&done[i], 1, __ATOMIC_RELEASE);
    }
}

int fit_pool_run(size_t n, size_t size, fit_task_fn fn, void *data, size_t nw, void *res,
                 unsigned char *done)
{
    memset(done, 0, n);
    memset(res, 0, n * size);
    if (nw > n)
        nw = n;
    if (nw <= 1) {
        for (size_t i = 0; i < n; i++) {
            fn(i, (char *)res + i * size, data);
            done[i] = 1;
        }
        return 0;
    }
    size_t head = (sizeof(shared_head) + 63) / 64 * 64, dn = (n + 63) / 64 * 64;
    size_t total = head + dn + n * size;
    void *m = mmap(NULL, total, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED)
        return -1;
    shared_head *h = m;
    unsigned char *sdone = (unsigned char *)m + head;
    char *sres = (char *)m + head + dn;
    h->next = 0;
    size_t started = 0;
    pid_t pids[256];
    if (nw > 256)
        nw = 256;
    fflush(NULL);
    for (; started < nw; started++) {
        pid_t pid = fork();
        if (pid < 0)
            break;
        if (pid == 0) {
            prctl(PR_SET_PDEATHSIG, SIGKILL);
            worker(h, sdone, sres, n, size, fn, data);
            _exit(0);
        }
        pids[started] = pid;
    }
    int saved = errno;
    for (size_t w = 0; w < started; w++)
        while (waitpid(pids[w], NULL, 0) < 0 && errno == EINTR)
            ;
    if (!started) {
        munmap(m, total);
        errno = saved;
        return -1;
    }
    memcpy(done, sdone, n);
    for (size_t i = 0; i < n; i++)
        if (done[i])
            memcpy((char *)res + i * size, sres + i * size, size);
    munmap(m, total);
    return 0;
}
