/* cli.h - the subcommands of build/saccade, one function each.
 * Each returns the process exit status: 0 ok, 1 a run with failures,
 * 2 bad arguments or input.  main() turns a failed write of standard output
 * (a full disk: fflush/fclose fail) into status 3 with a message. */
#ifndef CLI_CLI_H
#define CLI_CLI_H

int cli_params(int argc, char **argv);
int cli_simulate(int argc, char **argv);
int cli_run(int argc, char **argv);      /* cli_study.c */
int cli_validate(int argc, char **argv);
int cli_list(int argc, char **argv);
int cli_report(int argc, char **argv);
int cli_merge(int argc, char **argv);    /* cli_study.c */
int cli_fit(int argc, char **argv);      /* cli_fit.c */

/* saccade run and merge of a study with a fit: section (cli_fit.c).
 * cli_fit_prepare: the recording read and its fits made the runner's jobs
 * (o->tasks) with their figures (o->figures, unless a shard); a subject
 * fit refuses --shard and merge, and is not timed out unless
 * timeout_given.  0, or 2 with the message said; *fr the caller's
 * (fit_study_free).  cli_fit_account: after run_study() returned rc (err
 * its message), the failed fits and the closing account said (who
 * prefixes errors: "run: ", "merge: "); returns the exit status. */
struct study;
struct run_options;
struct run_results;
struct fit_study_run;
int cli_fit_prepare(const struct study *s, struct run_options *o, int timeout_given,
                    struct fit_study_run **fr);
int cli_fit_account(const struct study *s, const struct run_options *o,
                    const struct fit_study_run *fr, const struct run_results *res, int rc,
                    const char *err, const char *who);

struct sim_config;

/* --set KEY=VALUE onto c: a dotted path (input.step_ag, params.reduced.Bpm)
 * by sim_set(), a bare parameter key on every model.  0, or 2 with the
 * message said, prefixed with who ("" or "fit: "). */
int cli_apply_set(struct sim_config *c, const char *assign, const char *who);

/* Is argv[*i] the option name?  0 no; 1 yes, *v its value ("--opt VALUE",
 * "--opt=VALUE", or for a short option "-jVALUE"; *i moves past a separate
 * value); -1 yes but the value is missing (said, prefixed with who). */
int cli_opt(int argc, char **argv, int *i, const char *name, const char *who, const char **v);

/* Print "saccade: MESSAGE" to stderr (one line). */
void cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

#endif
