/* gen.h - the generations of a run directory's output set, and the only
 * ways the run layer deletes a file.
 *
 * The layout.  OUT (OUT/<name>/, or a shard's directory) is a real
 * directory that holds the state of the runs (.lock, .results, .cache/,
 * shards/) and the output set's names, each a symlink the engine made:
 *
 *     summary.csv  -> .current/summary.csv     (sim studies)
 *     fits.csv     -> .current/fits.csv        (fit studies, with models.csv
 *                                               and a subject fit's shared.csv)
 *     sensitivity.csv -> .current/sensitivity.csv (sensitivity studies)
 *     study.json   -> .current/study.json
 *     trajectories -> .current/trajectories   (studies with trajectories)
 *     figures      -> .current/figures
 *     manifest.txt -> .current/manifest.txt   (shards)
 *     .current     -> .gen-ID                 the one link a commit switches
 *     .gen-ID/                                one output set, whole
 *
 * A commit writes the new set into a fresh .gen-ID/ and then renames one
 * new .current over the old: the single atomic step after which every name
 * shows the new set, before which every name shows the old one (or, for a
 * first run, nothing).  The names above never change once made.
 *
 * What the engine owns, and so may delete: the names above; in a .gen-ID/
 * the files among them (gen_names), trajectories/<digits>-<model>.csv,
 * figures/<[A-Za-z0-9_.-]+>.png|.csv; in .cache/ <16 hex>-<model>.csv; and
 * the temporary names of each (gen_tmp_base()).  It deletes only those, by
 * name, with unlinkat() relative to a directory opened O_NOFOLLOW, so never
 * through a symlink (a symlinked .cache/ or a link at an output name that
 * the engine did not make is refused by gen_check() with a message).  Any
 * other file in a generation's trajectories/ or figures/ is carried into
 * the new generation (a hard link), so that it stays where its owner put it.
 *
 * An OUT written by an earlier version (summary.csv and the others as real
 * files and directories, no .current) is adopted on its first commit: each
 * real entry is moved into a generation and replaced by its link in one
 * renameat2(RENAME_EXCHANGE), so a reader sees the old file throughout.
 *
 * Functions return 0, or -1 with a one-line message in err naming the path. */
#ifndef RUN_GEN_H
#define RUN_GEN_H

#include <stddef.h>

#define GEN_CURRENT ".current"
#define GEN_PREFIX ".gen-"
#define GEN_NAMELEN 64

/* The output names of OUT, in the order a migration handles them
 * (fits.csv and summary.csv last); GEN_NNAMES of them, gen_names[i].dir says which are
 * directories. */
/* kinds: the studies that write the name (GEN_SWEEP, GEN_FIT); a real
 * file at a name its study's kind never writes is the user's, not an
 * earlier layout's output (outputs.c leaves it alone). */
enum { GEN_SWEEP = 1, GEN_FIT = 2 };
typedef struct gen_name {
    const char *name;
    int dir;
    int kinds;
} gen_name;
#define GEN_NNAMES 9
extern const gen_name gen_names[GEN_NNAMES];

/* Does name end in a temporary suffix the engine makes (".tmp.PID.N" of
 * ut_out, ".tmp.PID" and ".tmp.rRANK-PID" of older builds, ".tmpPID.N" of
 * the PNG writer)?  Returns the length of the name before it, or 0. */
size_t gen_tmp_base(const char *name);

/* Open OUT as a directory (OUT itself may be a symlink: the user's choice
 * of where the study lives).  Returns the descriptor or -1 (err set). */
int gen_open_out(const char *outdir, char *err, size_t errlen);

/* Check, before a run touches anything: .cache is a real directory or
 * absent, .results a regular file or absent, .current absent or the
 * engine's link, and each output name absent, the engine's link, or (an
 * earlier output to adopt) a real file or directory of the right kind.
 * Anything else (a symlink the engine did not make, a device, a FIFO) is
 * refused, naming it. */
int gen_check(int outfd, const char *outdir, char *err, size_t errlen);

/* The generation .current names into cur (GEN_NAMELEN): 1 found, 0 none. */
int gen_current(int outfd, char *cur);

/* Is name a cache file "<16 hex>-<model>.csv" (1), a temporary of one
 * (2), or neither (0)? */
int gen_cache_name(const char *name);

/* Remove what a killed or failed run left: temporary names in OUT and
 * .cache/, and with gens != 0 every generation but keep (NULL: every one;
 * a generation holding a file the engine does not own stays, with that
 * file). */
void gen_sweep(int outfd, int gens, const char *keep);

/* Remove generation g: the engine's files in it, then the directories
 * (those holding other files stay).  Returns 1 when g is gone, else 0. */
int gen_remove(int outfd, const char *g);

/* Make a fresh generation directory, with the subdirectories asked for
 * (GEN_* bits), and put its name into g (GEN_NAMELEN). */
enum { GEN_FIGURES = 1, GEN_TRAJECTORIES = 2 };
int gen_create(int outfd, const char *outdir, int subdirs, char *g, char *err, size_t errlen);

/* Hard-link into generation to the files of from's trajectories/ and
 * figures/ that the engine does not own (a name to already has stays). */
void gen_carry(int outfd, const char *from, const char *to);

/* After the switch from old to neu: old's second names of what
 * gen_carry() linked into neu, then gen_remove(old).  Returns as that. */
int gen_retire(int outfd, const char *old, const char *neu);

/* Give output name k (gen_names[k]) its link: nothing when it is there;
 * made when absent; an earlier output's real file or directory first
 * adopted into generation cur (see the top).  Returns 0, 1 when something
 * was renamed (for the test hook), -1 (err set). */
int gen_link(int outfd, const char *outdir, int k, const char *cur, char *err, size_t errlen);

/* Remove output name k's link (a name this run's set does not have);
 * only the engine's link, nothing else. */
void gen_unlink(int outfd, int k);

/* The commit: .current -> g, by a new link renamed over the old, then OUT
 * synced. */
int gen_switch(int outfd, const char *outdir, const char *g, char *err, size_t errlen);

/* unlinkat(dirfd, name) of the regular files and symlinks of directory
 * dirfd for which drop(name, ctx) is true: never a directory, never
 * through a link. */
void gen_sweep_dir(int dirfd, int (*drop)(const char *name, void *ctx), void *ctx);

/* Open sub of dirfd as a directory, never following a symlink; -1 when it
 * is not a directory or is a link (errno ELOOP or ENOTDIR), or absent. */
int gen_open_sub(int dirfd, const char *sub);

#endif
