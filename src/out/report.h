/* report.h - the static HTML report of finished studies.
 *
 * rep_write(outdir) looks at every directory outdir/<study>/ that holds a
 * summary.csv (written by the runner), reads it, study.json (provenance,
 * the parameters of the first job) and the listing of figures/ (*.png,
 * *.csv), and writes outdir/<study>/report.html for each and an index
 * outdir/report.html.  The pages are self-contained: inline CSS, no
 * scripts, relative links to the PNGs; every text from the files is
 * escaped into HTML.  Each file is written through ut_out (util.h): a
 * temporary renamed into place, or a device or FIFO at the path written
 * directly.  A study directory whose files are missing or unreadable gets a
 * page that says so instead of failing the whole report.
 *
 * Signals.  rep_write() ignores SIGXFSZ for its duration (and restores the
 * previous disposition), so past a file size limit a write fails with
 * EFBIG and is reported, the temporary removed, the previous page kept.
 *
 * Return codes: 0 ok, < 0 error (REP_E*); err gets one line, the first
 * error's (a page that could not be written, else the index). */
#ifndef REP_REPORT_H
#define REP_REPORT_H

#include <stddef.h>

enum {
    REP_OK = 0,
    REP_EIO = -1,    /* outdir cannot be read, or a page cannot be written (errno kept) */
    REP_ENOMEM = -2,
    REP_ENONE = -3   /* no study directory with a summary.csv under outdir */
};

int rep_write(const char *outdir, char *err, size_t errlen);

#endif
