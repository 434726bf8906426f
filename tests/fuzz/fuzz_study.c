/* fuzz_study.c - libFuzzer target for the study parser and validator.
 *
 * Feeds arbitrary bytes to study_load_string() and checks what the parser
 * promises whatever the input: no crash, leak or undefined behaviour (the
 * sanitizers watch that), and either a study whose jobs are complete or a
 * single-line error message that starts with the file name.  A broken
 * promise aborts, which libFuzzer reports as a crash.
 *
 *   make fuzz FUZZ_SECONDS=300       (corpus: tests/fuzz/corpus, seeds only;
 *                                     new inputs go to build/fuzz/corpus) */
#include "study/study.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define NAME "fuzz.yaml"

static void broken(const char *what, const char *detail)
{
    fprintf(stderr, "fuzz_study: broken promise: %s: %s\n", what, detail ? detail : "");
    abort();
}

static void check_study(const study *s)
{
    if (!s->name || !*s->name || !s->title || !s->path || strcmp(s->path, NAME))
        broken("study header", s->name);
    if (!s->models || (s->models & ~((1u << SIM_NMODELS) - 1)))
        broken("models", NULL);
    if (s->notes && strlen(s->notes) > (size_t)STUDY_MAX_NOTES_BYTES)
        broken("notes over the cap", NULL);
    if (s->njobs < 1 || !s->jobs)
        broken("no jobs", NULL);
    if (s->nswept && (!s->swept_paths || !s->axes))
        broken("swept paths", NULL);
    for (size_t k = 0; k < s->nswept; k++) {
        if (s->swept_paths[k] != s->axes[k].path || !sim_path_valid(s->swept_paths[k]))
            broken("swept path", s->swept_paths[k]);
        if (s->axes[k].n < 1)
            broken("axis without values", s->swept_paths[k]);
    }
    for (size_t j = 0; j < s->njobs; j++) {
        const study_job *job = &s->jobs[j];
        if (job->index != j || strlen(job->id) < 3 || (size_t)atol(job->id) != j + 1)
            broken("job id", job->id);
        if (!(job->cfg.dt > 0) || !(job->cfg.dt <= job->cfg.t_end) || !job->cfg.models)
            broken("job config not finalized", job->id);
        for (size_t k = 0; k < s->nswept; k++)
            if (!job->swept_text[k] || !*job->swept_text[k])
                broken("swept text", job->id);
    }
    for (size_t f = 0; f < s->nfigures; f++)
        if (!s->figures[f].kind || !s->figures[f].name)
            broken("figure", NULL);
}

static void one(const uint8_t *data, size_t size, int force)
{
    study *s = NULL;
    char err[512];
    int rc = study_load_string(NAME, (const char *)data, size, force, &s, err, sizeof err);
    if (rc == 0) {
        if (!s)
            broken("rc 0 without a study", NULL);
        check_study(s);
    } else {
        if (s)
            broken("error with a study", err);
        if (rc > 0 || rc < STUDY_ENOMEM)
            broken("return code", study_strerror(rc));
        if (strncmp(err, NAME ":", strlen(NAME) + 1) || strchr(err, '\n') ||
            strlen(err) <= strlen(NAME) + 2)
            broken("message", err);
    }
    study_free(s);
    /* over max_jobs: what the forced run would do (the fuzz build's hard
     * limit keeps it small) */
    if (rc == STUDY_ELIMIT && !force)
        one(data, size, 1);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    one(data, size, 0);
    return 0;
}
