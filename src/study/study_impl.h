/* study_impl.h - what the study parser's files share (private: not for
 * other modules; study.h is the public manual).
 *
 * A load runs in three stages, one file each, over one context (sp_ctx):
 *   tree.c    bytes -> checked UTF-8 -> libfyaml events -> a tree of ynodes,
 *             each with its line, column and dotted key path; aliases, tags,
 *             NUL bytes, duplicate keys refused.  Also the allocation fault
 *             switch, the tree's arena and the messages (FILE:LINE:COL: key).
 *   schema.c  the tree -> a study: every key, type and range checked (values
 *             through sim_set()), the figures' options copied.
 *   sweep.c   the sweep: its designs (grid, zip) and value forms (list,
 *             range) into axes, then the axes into finalized jobs.
 *   fit_schema.c  the fit: section (recording, saccades, fitted settings).
 *   study.c   the public entry points: load (file or memory), free, list.
 *
 * Names with external linkage carry the prefix sp_ (study parser). */
#ifndef STUDY_STUDY_IMPL_H
#define STUDY_STUDY_IMPL_H

#include <stddef.h>

#include "study/study.h"

#define MAX_DEPTH 32       /* of the YAML tree; libfyaml's own limit is 64 */
#define MAX_PATH_TEXT 200  /* key paths are for messages: longer ones are cut */
#define MAX_NAME 64
#define MAX_TITLE 256
#define MAX_BASE 128       /* base settings: 12 + 3 x the parameter count fit */

/* ---- allocation (tree.c): every one counts for study_test_fail_alloc() --- */

void *sp_malloc(size_t n);
void *sp_calloc(size_t n, size_t size);
void *sp_realloc(void *p, size_t n);
char *sp_strdup(const char *s);

/* The tree's nodes and strings live in an arena, freed in one go. */
typedef struct sp_chunk sp_chunk;
typedef struct sp_arena {
    sp_chunk *head;
} sp_arena;
void *sp_arena_alloc(sp_arena *a, size_t n); /* zeroed; NULL when out of memory */
char *sp_arena_strndup(sp_arena *a, const char *s, size_t n);
void sp_arena_free(sp_arena *a);

/* ---- the tree ------------------------------------------------------------- */

enum { Y_SCALAR, Y_SEQ, Y_MAP };

typedef struct ynode {
    int type;
    int line, col;       /* 1-based */
    const char *path;    /* dotted key path, for messages */
    const char *text;    /* Y_SCALAR: NUL-terminated (no NUL inside) */
    size_t len;
    int quoted;          /* Y_SCALAR: not plain */
    size_t n;            /* Y_SEQ: items; Y_MAP: pairs */
    struct ynode **kid;  /* Y_SEQ: kid[i]; Y_MAP: kid[2i] key, kid[2i+1] value */
} ynode;

/* A base setting and where it was written, to place a finalize error. */
typedef struct sp_base_ref {
    const char *path;
    const ynode *at;
} sp_base_ref;

/* Everything one load needs. */
typedef struct sp_ctx {
    const char *file;
    char *err;
    size_t errlen;
    int code; /* the first error, kept */
    struct fy_parser *fyp;
    struct fy_diag *diag;
    int last_line, last_col;
    sp_arena ar;
    study *s;
    int force, count_only;
    sim_config scratch; /* for checking single values */
    sp_base_ref base[MAX_BASE];
    size_t nbase;
    const ynode *sweep_node;
    const ynode **axkey;  /* per axis: the entry's key node */
    const ynode ***vat;   /* per axis: the node of each value, for messages */
    size_t naxcap;        /* room in s->axes, axkey and vat (they grow together) */
} sp_ctx;

/* Check the text (printable UTF-8) and parse it into one document's root,
 * allocated in c->ar (libfyaml's objects are gone when it returns).
 * Returns 0 or a STUDY_E* code with the message set. */
int sp_tree_build(sp_ctx *c, const char *text, size_t len, ynode **root);
/* "a list", "a mapping", "a scalar". */
const char *sp_kind_name(int type);

/* A set of names (tree.c), for the duplicate checks: O(log n) a name, its
 * nodes in c->ar.  Start with {NULL}; it points to the names, not copies. */
typedef struct sp_keynode sp_keynode;
typedef struct sp_keyset {
    sp_keynode *root;
} sp_keyset;
/* Add text[0..len) with item.  When the name is in the set already, nothing
 * is added and *first receives the item it came with (else NULL).  Returns
 * 0, or -1 when out of memory (no message set). */
int sp_keyset_add(sp_ctx *c, sp_keyset *set, const char *text, size_t len, const void *item,
                  const void **first);

/* ---- messages (tree.c): the first error is kept, the rest ignored --------- */

int sp_fail_at(sp_ctx *c, int code, int line, int col, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));
/* An error about node y, named by y's key path. */
int sp_fail(sp_ctx *c, int code, const ynode *y, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
int sp_fail_nomem(sp_ctx *c);

/* ---- reading nodes (schema.c) --------------------------------------------- */

int sp_is_null(const ynode *y);
int sp_node_number(const ynode *y, double *v);
/* Describe a node that is not what was wanted: "a list", "'heavy'", ... */
void sp_describe(const ynode *y, char *buf, size_t len);
int sp_want_number(sp_ctx *c, const ynode *y, double *v);
/* A positive integer that fits a long. */
int sp_want_count(sp_ctx *c, const ynode *y, long *out);
/* true or false (also True/TRUE/False/FALSE) into *out. */
int sp_want_bool(sp_ctx *c, const ynode *y, int *out);
/* A mapping, or (when allow_null) nothing: returns 1 for "absent". */
int sp_want_map(sp_ctx *c, const ynode *y, int allow_null, const char *hint);
const ynode *sp_map_get(const ynode *map, const char *key);
/* Every key of map must be one of names. */
int sp_check_keys(sp_ctx *c, const ynode *map, const char *const *names, size_t n);
int sp_unknown_key(sp_ctx *c, const ynode *k, const char *const *names, size_t n,
                   const char *what);
/* The words a setting path admits besides numbers, or NULL. */
const char *const *sp_path_words(const char *path, size_t *n);
/* Set path in cfg from node y: a number, or a word the path admits.  On
 * success *word tells whether a word was used. */
int sp_set_from_node(sp_ctx *c, sim_config *cfg, const char *path, const ynode *y, int *word);
/* The analysis: section (issue 13) into c->s->sens, after the sweep: a
 * study without a sobol or morris design may not have one. */
int sp_parse_analysis(sp_ctx *c, const ynode *y);
/* The whole study from the root node, through the sweep's expansion. */
int sp_parse_root(sp_ctx *c, const ynode *root);

/* ---- the fit section (fit_schema.c) ----------------------------------------- */

/* fit: into c->s->fit (c->s->base complete). */
int sp_parse_fit(sp_ctx *c, const ynode *y);
/* Accepts NULL. */
void sp_fit_free(study_fit *f);

/* ---- the sweep (sweep.c) ---------------------------------------------------- */

/* The sweep: section into c->s->axes (c->s->base must be complete). */
int sp_parse_sweep(sp_ctx *c, const ynode *y);
/* Free a study's sensitivity design and its parts (NULL ok). */
void sp_sens_free(study_sens *se);
/* The axes into c->s->jobs, each finalized (only counted when count_only). */
int sp_expand(sp_ctx *c);

#endif
