/* report_impl.h - what the report's files share (report.c, a study's page;
 * report_index.c, rep_write and the index page; report_notes.c, the notes;
 * report_json.c, the study.json reader); nothing else includes it. */
#ifndef REP_REPORT_IMPL_H
#define REP_REPORT_IMPL_H

#include <stddef.h>
#include <stdio.h>

#include "plant/params.h"

/* A CSV file read whole (summary.csv): cell[r][k], each row ending in a NULL
 * cell; row 0 is the header, nrows 0 when the file is missing. */
typedef struct csv {
    size_t nrows, ncols; /* rows include the header */
    char ***cell;
} csv;

/* One scalar of study.json's jobs[0].input. */
typedef struct jinput {
    char *key, *str; /* str NULL: a number; "" for null */
    double num;
} jinput;

/* What the placeholders of a study's notes read (grammar in report.h).
 * Everything is borrowed from the caller for the call. */
typedef struct rep_notes_src {
    const csv *t;          /* summary.csv */
    int have_params;       /* study.json gave the first job's parameters */
    const prm_values *prm; /* those, finalized (Table 4.1 when have_params is 0) */
    const jinput *input;   /* the first job's input, in document order */
    size_t ninput;
    const char *where;     /* study.json's path, for the warnings */
} rep_notes_src;

/* The Notes section of a study page into f: a line for the failed runs
 * (failed > 0), then notes (NULL or blank: none) rendered with src; no
 * section at all when there is neither.  A placeholder that cannot be
 * filled is shown marked and warned on stderr.  0, or -1 out of memory. */
/* Cells of a csv: the whole of s a finite number; row r's cell in column k
 * ("" past the row's end); the column named name, or -1. */
int rep_num_of(const char *s, double *v);
const char *rep_cell(const csv *t, size_t r, long k);
long rep_column(const csv *t, const char *name);

int rep_notes_section(FILE *f, const char *notes, long failed, const rep_notes_src *src);

/* Called for every scalar of the document, in document order, with its
 * dotted path ("jobs[0].models.complete.params.r"): a string (str, is_str 1;
 * true, false and null arrive as the strings "true", "false" and ""), or a
 * number (num, is_str 0).  Returns 0, or -1 to stop (out of memory). */
typedef int (*rep_json_fn)(void *user, const char *path, const char *str, double num, int is_str);

/* Walk the JSON text with libfyaml's event parser and call fn for each
 * scalar.  Events, not a document: a document of a large study.json takes
 * about 50 times the file in memory, the events take none, and the scalars
 * met before a damaged part are delivered as they were read.  Content after
 * the first value is ignored.  Returns 0, or -1 when the text is not JSON
 * (empty, damaged, deeper than 64 levels) or memory runs out; fn has then
 * been called for what came before. */
int rep_json_walk(const char *text, rep_json_fn fn, void *user);

/* ---- what a page needs from study.json (report_json.c) ------------------------ */

/* What a page needs from study.json.  Strings are malloc'ed, NULL when
 * study.json does not have them; rep_info_free() releases them. */
typedef struct rep_info {
    char *title, *description, *source, *version, *commit, *started, *host;
    char *notes; /* the study's notes text (report.h), NULL when study.json has none */
    double wall, cpu; /* cpu: the sum of the cpu_seconds met, have_cpu of them */
    int have_cpu;
    long njobs, ok, failed, workers;
    int have_params;
    char *model0; /* the first model entry of jobs[0] with a numeric parameter */
    prm_values prm;
    jinput *input; /* the first job's input, for the notes */
    size_t ninput;
} rep_info;

/* Fill in from study.json at path: 0, or -1 when the file is missing or not
 * JSON (what was read before the damage is kept, the rest stays unset).
 * rep_info_free releases the strings and the input (not in itself). */
int rep_read_info(const char *path, rep_info *in);
void rep_info_free(rep_info *in);

/* ---- the page (report.c), for the index (report_index.c) ---------------------- */

/* The regular file at path whole, NUL-terminated (*len: its length, when
 * len is not NULL); NULL when it is missing, not a regular file (a FIFO
 * would block) or memory runs out.  Owner: the caller (free). */
char *rep_slurp(const char *path, size_t *len);
/* s (NULL: nothing) into HTML text or an attribute value. */
void rep_esc(FILE *f, const char *s);
/* name as one percent-encoded path segment of an href or src (report.h,
 * Links); first: it starts the URL. */
void rep_url_seg(FILE *f, const char *name, int first);
/* The document up to <body>: the title and the inline CSS. */
void rep_head(FILE *f, const char *title);
/* The sorted names in dir ending with ext, *n of them (NULL when none);
 * rep_free_list frees them. */
char **rep_list_dir(const char *dir, const char *ext, size_t *n);
void rep_free_list(char **v, size_t n);
/* outdir/sname/report.html; in is filled from study.json for the index
 * (the caller's to rep_info_free).  0, or REP_EIO / REP_ENOMEM with err set. */
int rep_page(const char *outdir, const char *sname, rep_info *in, char *err, size_t errlen);

#endif
