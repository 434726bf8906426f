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

/* saccade run of a study with a fit: section (cli_fit.c): the options of
 * run that apply (-j, --out, --quiet); the exit status of run. */
struct study;
struct run_options;
int cli_fit_study(const struct study *s, const struct run_options *o);

struct sim_config;

/* --set KEY=VALUE onto c: a dotted path (input.step_ag, params.reduced.Bpm)
 * by sim_set(), a bare parameter key on every model.  0, or 2 with the
 * message said, prefixed with who ("" or "fit: "). */
int cli_apply_set(struct sim_config *c, const char *assign, const char *who);

/* Print "saccade: MESSAGE" to stderr (one line). */
void cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

#endif
