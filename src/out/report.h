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
 * Links.  Study directory and figure names in href and src are
 * percent-encoded path segments (RFC 3986: A-Z a-z 0-9 - . _ ~ kept, every
 * other byte %XX); a study link whose name needed encoding starts "./".
 *
 * Notes.  A study.json with a string "notes" (the study file's notes:) gets
 * a Notes section rendered from it: paragraphs split at blank lines (the
 * lines of one joined by a space), *emphasis*, \ before \ { } * for the
 * character itself, all other text HTML-escaped (& < >; quotes kept as
 * written), and placeholders filled
 * from the run (summary.csv, study.json's first job):
 *
 *   {max:COL[:FILTER]}   {min:COL[:FILTER]}   largest / smallest number in
 *                        column COL over the rows FILTER selects
 *   {value:COL[:FILTER]} COL in the selected rows, which must all show the
 *                        same (after FORMAT); text cells as they are
 *   {reach:X:Y:FRACTION[:FILTER]}  the smallest X at which Y reaches
 *                        FRACTION (0, 1] of its largest value
 *   {param:KEY}          the first job's parameter, as the Parameters table
 *   {input:KEY}          the first job's input (study.json jobs[0].input.KEY)
 *   {relation:PREFIX:printed|derived|residual}  the derived relation whose
 *                        text starts with PREFIX
 *   {rest:A1:A2}         the globe's rest position (deg) with activations
 *                        A1, A2 under the first job's parameters (eq_rest)
 *
 * FILTER is COL=VALUE or COL!=VALUE joined by ',' (equal as text or as
 * numbers); a "|FORMAT" after the arguments is ms (times 1000), Nf (N
 * decimals) or Ng (N significant digits, the default 3g), joined by ','.
 * A placeholder that cannot be filled (unknown kind, no such column, rows
 * that differ, study.json without parameters, ...) is shown as [?TEXT] in
 * the page and warned on stderr, "saccade: report: DIR/study.json: notes:
 * {TEXT}: why"; the page is still written.  Without "notes", or with blank
 * notes, there is a section only to list failed runs.  The renderer is
 * report_notes.c, the study.json reader report_json.c (report_impl.h: what
 * they share with the pages in report.c).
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
