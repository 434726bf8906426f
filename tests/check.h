/* check.h - the tests' tiny harness.
 *
 * CHECK(cond, fmt, ...) counts a pass or prints the failure with its line;
 * CHECK_NEAR(a, b, tol, what) checks |a - b| <= tol; CHECK_REL likewise
 * relative to |b|.  check_done() prints "NAME: N passed, N failed" and
 * returns the exit status.  Header-only: each unit_*.c is its own program. */
#ifndef CHECK_H
#define CHECK_H

#include <math.h>
#include <stdio.h>

static int check_pass_, check_fail_;

#define CHECK(cond, ...)                                                            \
    do {                                                                            \
        if (cond) {                                                                 \
            check_pass_++;                                                          \
        } else {                                                                    \
            check_fail_++;                                                          \
            fprintf(stderr, "%s:%d: FAIL: ", __FILE__, __LINE__);                   \
            fprintf(stderr, __VA_ARGS__);                                           \
            fputc('\n', stderr);                                                    \
        }                                                                           \
    } while (0)

#define CHECK_NEAR(a, b, tol, what)                                                 \
    do {                                                                            \
        double ca_ = (a), cb_ = (b), ct_ = (tol);                                   \
        CHECK(fabs(ca_ - cb_) <= ct_, "%s: %.12g vs %.12g (|diff| %.3g > %.3g)",   \
              what, ca_, cb_, fabs(ca_ - cb_), ct_);                                \
    } while (0)

#define CHECK_REL(a, b, rel, what)                                                  \
    do {                                                                            \
        double ra_ = (a), rb_ = (b), rr_ = (rel);                                   \
        CHECK(fabs(ra_ - rb_) <= rr_ * fabs(rb_),                                   \
              "%s: %.12g vs %.12g (rel diff %.3g > %.3g)", what, ra_, rb_,          \
              fabs(ra_ - rb_) / fabs(rb_), rr_);                                    \
    } while (0)

static inline int check_done(const char *name)
{
    printf("%s: %d passed, %d failed\n", name, check_pass_, check_fail_);
    return check_fail_ ? 1 : 0;
}

#endif
