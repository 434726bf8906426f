/* recording.h - an eye-tracker recording read from CSV (issue 14, item 1).
 *
 * The file: a header line of column names, then one sample per line.  The
 * delimiter is whichever of tab, semicolon and comma occurs most often in
 * the header line (ties in that order; a header of one name is comma
 * separated).  Names may be double-quoted; a UTF-8 byte-order mark and CR
 * line endings (CRLF files) are accepted; blank lines are skipped.  With
 * the semicolon delimiter a number with a comma and no point is read with
 * the comma as the decimal mark (the European export).  Columns are chosen
 * by name, in any order; unnamed columns are ignored.
 *
 * Rows.  "row N" is the 0-based index of a data row (the first line after
 * the header is row 0, blank lines not counted): the numbering of the
 * shipped GazeBase README and of the start_row/end_row columns of fits.csv.
 * Messages name the file line as well: "hss.csv:1303 (row 1301)".
 *
 * Time.  From the time column (in s, or ms with time_ms), or, without one,
 * row / rate.  Stored times are in s from the first sample kept.
 *
 * Angles.  Degrees as read, or pixels converted to visual angle:
 *   offset_cm = (px - width_px / 2) * width_cm / width_px
 *   angle     = atan(offset_cm / distance_cm)          (in deg)
 * i.e. the physical offset from the screen centre seen from the viewing
 * distance, square pixels assumed (the vertical column uses the same
 * cm per px and height_px / 2 for its centre).
 *
 * What is handled, and reported in fit_rec_report (never a crash, never a
 * sample moved to another time):
 *   - an empty or "NaN"/"nan" field in a position column: the sample is
 *     kept with ok = 0 (missing);
 *   - the validity column differs from valid_value: ok = 0 (a run of them
 *     is one "invalid" entry: a blink or track loss);
 *   - a timestamp equal to the previous one: the row is dropped (the
 *     first of the two is kept);
 *   - a time step over 1.5 times the median step: a "gap" entry (missing
 *     samples; the samples either side keep their times);
 *   - a NaN time: the row is dropped.
 * What is an error (FIT_EDATA, the message names file, line, row and
 * column): no header, a named column absent, a field that is not a number
 * (text in a number column), a timestamp smaller than the previous one
 * (time going backwards), no data rows, fewer than 2 samples.
 *
 * Owner: fit_rec_read() allocates *out; fit_rec_free() accepts NULL.
 * Return codes: 0 ok, FIT_EDATA bad input (err says where), FIT_ENOMEM,
 * FIT_EIO (the file cannot be opened or read; err names it). */
#ifndef FIT_RECORDING_H
#define FIT_RECORDING_H

#include <stddef.h>
#include <stdio.h>

enum { FIT_OK = 0, FIT_ENOMEM = -1, FIT_EDATA = -2, FIT_EIO = -3, FIT_EARG = -4 };

typedef struct fit_rec_opts {
    const char *time_col;   /* NULL: no time column, samples 1/rate apart */
    double rate;            /* Hz, used when time_col is NULL (> 0) */
    int time_ms;            /* the time column is in ms (else s) */
    const char *x_col;      /* horizontal position (required) */
    const char *y_col;      /* vertical position, or NULL */
    const char *valid_col;  /* validity flag, or NULL (all valid) */
    double valid_value;     /* the flag's value of a valid sample */
    const char *target_col; /* target position (same unit as x), or NULL */
    const char *label_col;  /* event labels (numbers), or NULL */
    int unit_px;            /* positions in px: converted as above */
    double width_px, width_cm, height_px, distance_cm; /* screen (height_px: y only) */
} fit_rec_opts;

/* Defaults: no column named, rate 0, s, deg, valid_value 0 (GazeBase). */
void fit_rec_opts_defaults(fit_rec_opts *o);

enum {
    FIT_ISSUE_MISSING,   /* position empty or NaN (column named) */
    FIT_ISSUE_INVALID,   /* validity flag: a run of invalid samples */
    FIT_ISSUE_DUPLICATE, /* timestamp equal to the previous row's: row dropped */
    FIT_ISSUE_GAP,       /* time step > 1.5 median: samples missing */
    FIT_ISSUE_NOTIME     /* time NaN or empty: row dropped */
};

typedef struct fit_issue {
    int kind;
    long row_first, row_last; /* data rows, inclusive */
    const char *column;       /* the column concerned (static or the opts' name) */
} fit_issue;

typedef struct fit_rec_report {
    long rows;      /* data rows read */
    long dropped;   /* rows not kept (duplicates, no time) */
    long missing;   /* samples kept with a missing position */
    long invalid;   /* samples kept flagged invalid */
    long gaps;      /* time gaps */
    size_t nissues; /* entries in issues */
    fit_issue *issues;
} fit_rec_report;

typedef struct fit_recording {
    char *path;
    size_t n;            /* samples kept */
    double *t;           /* s from the first sample kept */
    double *x, *y;       /* deg; y NULL without a y column; NAN where missing */
    double *target;      /* deg, NULL without a target column */
    double *label;       /* NULL without a label column; NAN where empty */
    long *row;           /* the data row of each sample */
    unsigned char *ok;   /* 1: position present and valid */
    double dt_median;    /* median time step, s */
    fit_rec_report report;
} fit_recording;

/* Read path with opts.  err gets one line naming the file and where. */
int fit_rec_read(const char *path, const fit_rec_opts *opts, fit_recording **out, char *err,
                 size_t errlen);

/* The same from a stream (path is only used in messages). */
int fit_rec_read_stream(FILE *f, const char *path, const fit_rec_opts *opts,
                        fit_recording **out, char *err, size_t errlen);

void fit_rec_free(fit_recording *r);

/* The report as lines "FILE: row N[-M]: what" (one per issue, then a
 * summary line), for the caller to print (e.g. to stderr). */
void fit_rec_report_print(FILE *f, const fit_recording *r);

/* Format a one-line message into err and return code (the module's error
 * helper: "return fit_errorf(err, len, FIT_EDATA, "...", ...)"). */
int fit_errorf(char *err, size_t errlen, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Pixels to degrees (the formula above) for a coordinate px on an axis of
 * size_px pixels with cm_per_px, seen from distance_cm. */
double fit_px_to_deg(double px, double size_px, double cm_per_px, double distance_cm);

#endif
