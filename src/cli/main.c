/* main.c - build/saccade: dispatch to the subcommands. */
#include "cli/cli.h"

#ifndef SAC_ENGINE_ID
#define SAC_ENGINE_ID SAC_VERSION
#endif

#include <errno.h>
#include <stdio.h>
#include <string.h>

static const char usage[] =
    "usage: saccade COMMAND [ARGS]\n"
    "\n"
    "Batch study engine for the human saccadic eye-movement plant (complete\n"
    "10-state and reduced 6-state Hill-type models).\n"
    "\n"
    "commands:\n"
    "  params     print the parameter table and the derived-relation residuals\n"
    "  simulate   simulate one saccade with each model, metrics as CSV\n"
    "  run        run a study file's jobs in parallel into out/<name>/\n"
    "  validate   check a study file and print its job count\n"
    "  list       list the study files of a directory with their titles\n"
    "  report     write the HTML report of the studies run into out/\n"
    "  merge      join the shards of a study run with run --shard I/N\n"
    "\n"
    "'saccade COMMAND --help' documents each command.\n";

typedef struct command {
    const char *name;
    int (*fn)(int argc, char **argv);
} command;

static const command commands[] = {
    {"params", cli_params},
    {"simulate", cli_simulate},
    {"run", cli_run},
    {"validate", cli_validate},
    {"list", cli_list},
    {"report", cli_report},
    {"merge", cli_merge},
};

/* Standard output is buffered: a full disk or a closed pipe shows only when
 * it is flushed, so a command that printed "successfully" into /dev/full
 * must not exit 0.  EPIPE is quiet (a reader such as head went away). */
static int finish(int status)
{
    errno = 0;
    int bad = ferror(stdout);
    if (fflush(stdout) != 0)
        bad = 1;
    if (fclose(stdout) != 0)
        bad = 1;
    if (bad) {
        if (errno != EPIPE)
            cli_error("cannot write standard output: %s", errno ? strerror(errno) : "a write failed (disk full?)");
        return status ? status : 3;
    }
    return status;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage, stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        fputs(usage, stdout);
        return finish(0);
    }
    if (!strcmp(argv[1], "--version")) {
        /* the engine id says which results a build may reuse (jobkey.h) */
        printf("saccade %s (engine %s)\n", SAC_VERSION, SAC_ENGINE_ID);
        return finish(0);
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(argv[1], commands[i].name))
            return finish(commands[i].fn(argc - 1, argv + 1));
    cli_error("unknown command '%s' (see saccade --help)", argv[1]);
    return 2;
}
