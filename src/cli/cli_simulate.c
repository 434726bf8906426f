/* cli_simulate.c - the params and simulate subcommands. */
#include "cli/cli.h"

#include "job/sim.h"
#include "util/util.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void cli_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("saccade: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int cli_opt(int argc, char **argv, int *i, const char *name, const char *who, const char **v)
{
    size_t len = strlen(name);
    if (strncmp(argv[*i], name, len) != 0)
        return 0;
    if (argv[*i][len] == '=') {
        *v = argv[*i] + len + 1;
        return 1;
    }
    if (argv[*i][len] != '\0') {
        if (name[1] == '-')
            return 0; /* --jobsx is not --jobs */
        *v = argv[*i] + len;
        return 1;
    }
    if (*i + 1 >= argc) {
        cli_error("%s%s needs a value", who, name);
        return -1;
    }
    *v = argv[++*i];
    return 1;
}

/* The value of option argv[*i], or NULL; a missing value ends the run. */
static const char *opt_value(int argc, char **argv, int *i, const char *name)
{
    const char *v = NULL;
    if (cli_opt(argc, argv, i, name, "", &v) < 0)
        exit(2);
    return v;
}

static int set_or_fail(sim_config *c, const char *path, const char *text, const char *opt)
{
    char err[256];
    if (sim_set(c, path, text, err, sizeof err) != SIM_OK) {
        cli_error("%s: %s", opt, err);
        return 2;
    }
    return 0;
}

int cli_apply_set(sim_config *c, const char *assign, const char *who)
{
    char err[256];
    const char *eq = strchr(assign, '=');
    if (!eq) {
        cli_error("%s--set needs KEY=VALUE, got '%s'", who, assign);
        return 2;
    }
    /* a dotted path (input.step_ag, params.reduced.Bpm, ...) as in study files */
    if (memchr(assign, '.', (size_t)(eq - assign))) {
        char path[128];
        size_t n = (size_t)(eq - assign);
        if (n >= sizeof path) {
            cli_error("%s--set: key too long in '%s'", who, assign);
            return 2;
        }
        memcpy(path, assign, n);
        path[n] = '\0';
        if (sim_set(c, path, eq + 1, err, sizeof err) != SIM_OK) {
            cli_error("%s--set: %s", who, err);
            return 2;
        }
        return 0;
    }
    for (int m = 0; m < SIM_NMODELS; m++)
        if (prm_set_assignment(&c->prm[m], assign, err, sizeof err) != PRM_OK) {
            cli_error("%s--set: %s", who, err);
            return 2;
        }
    return 0;
}

static const char params_help[] =
    "usage: saccade params [--set KEY=VALUE]...\n"
    "\n"
    "Print every parameter of the plant (model-spec section 2) with its value,\n"
    "unit and source, then the derived relations of the spec and their\n"
    "residuals (printed value minus the value the relation gives).\n"
    "\n"
    "  --set KEY=VALUE   override a parameter (repeatable); unknown keys and\n"
    "                    inadmissible values are rejected (exit status 2);\n"
    "                    derive_tendon=true computes kte and ltc from ks, ktl,\n"
    "                    Ftc and lts, derive_passive=true kme and lmc from kpm,\n"
    "                    kml, Fmc and lms (spec section 2's relations; off by\n"
    "                    default: Table 4.1 as printed)\n";

int cli_params(int argc, char **argv)
{
    sim_config c;
    char err[256];
    sim_config_defaults(&c);
    for (int i = 1; i < argc; i++) {
        const char *v;
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(params_help, stdout);
            return 0;
        } else if ((v = opt_value(argc, argv, &i, "--set"))) {
            if (cli_apply_set(&c, v, ""))
                return 2;
        } else {
            cli_error("params: unknown argument '%s' (see saccade params --help)", argv[i]);
            return 2;
        }
    }
    if (prm_finalize(&c.prm[0], err, sizeof err) != PRM_OK) {
        cli_error("%s", err);
        return 2;
    }
    const prm_values *p = &c.prm[0];
    size_t n;
    const prm_info *t = prm_table(&n);
    printf("%-11s %12s  %-11s %-38s %s\n", "key", "value", "unit", "source", "meaning");
    /* a value --set changed is no longer the source's: say so, with the
     * source's value beside it */
    sim_config table;
    sim_config_defaults(&table);
    for (size_t i = 0; i < n; i++) {
        double v = prm_get(p, &t[i]), v0 = prm_get(&table.prm[0], &t[i]);
        const char *note = "";
        char src[96];
        int tendon = !strcmp(t[i].key, "kte") || !strcmp(t[i].key, "ltc");
        int passive = !strcmp(t[i].key, "kme") || !strcmp(t[i].key, "lmc");
        if ((tendon && p->derive_tendon) || (passive && p->derive_passive)) {
            snprintf(src, sizeof src, "derived (%s: %.6g)", t[i].source, v0);
            note = tendon ? " [derive_tendon]" : " [derive_passive]";
        } else if (v == v0 || (isnan(v) && isnan(v0)))
            snprintf(src, sizeof src, "%s", t[i].source);
        else
            snprintf(src, sizeof src, "set (%s: %.6g)", t[i].source, v0);
        if (!strcmp(t[i].key, "Bg_reduced") && !p->bg_reduced_set) {
            v = p->Bg_red_eff;
            note = " [derived: Bg + 2 Bpm]";
        }
        printf("%-11s %12.6g  %-11s %-38s %s%s\n", t[i].key, v, t[i].unit, src, t[i].meaning,
               note);
    }
    printf("%-11s %12.6g  %-11s %-38s %s\n", "G", p->G, "deg/cm", "derived: 180/(pi r)",
           "cm of muscle path to deg");
    printf("%-11s %12.6g  %-11s %-38s %s\n", "ltmp", p->ltmp, "cm", "derived: lmp + lt(Ft0)",
           "muscle-tendon path at primary position (convention 2)");
    printf("\nderived relations (spec section 2): printed, derived, residual\n");
    prm_residual r[8];
    int nr = prm_residuals(p, r, 8);
    for (int i = 0; i < nr; i++)
        printf("  %-50s %12.6g %12.6g %+12.4g %s\n", r[i].relation, r[i].printed, r[i].derived,
               r[i].residual, r[i].unit);
    return 0;
}

static const char simulate_help[] =
    "usage: saccade simulate [--model complete|reduced|both] [--amplitude DEG]\n"
    "         [--pulse-width SECONDS|matched] [--set KEY=VALUE]... [--t-end S]\n"
    "         [--dt S] [--initial thesis|equilibrium] [--rtol R] [--atol A]\n"
    "         [--trajectory FILE.csv]\n"
    "\n"
    "Simulate one saccade with each model and print a CSV to stdout: a header\n"
    "and one row per model with the metrics of model-spec section 8.\n"
    "\n"
    "  --model M          complete, reduced or both (default both)\n"
    "  --amplitude DEG    target amplitude in deg, 0..60 (default 10); the step\n"
    "                     levels are solved so that the target is held\n"
    "  --pulse-width W    pulse width in s (default 0.022), or 'matched': the\n"
    "                     width for which the movement ends on the target\n"
    "  --set KEY=VALUE    override a parameter of spec section 2 (repeatable;\n"
    "                     'saccade params' lists the keys); a dotted KEY is any\n"
    "                     setting of a study file: params.reduced.Bpm=0.1,\n"
    "                     input.step_ag=1, input.width_error=0.002, ...;\n"
    "                     derive_tendon=true (kte, ltc) and derive_passive=true\n"
    "                     (kme, lmc) compute the tied constants from the others\n"
    "                     by spec section 2's relations, so that varying ktl,\n"
    "                     Ftc or ks keeps lt(Ft) continuous (default false:\n"
    "                     Table 4.1 as printed); a derived constant cannot\n"
    "                     also be set\n"
    "  --t-end S          end of the run in s (default 0.2)\n"
    "  --dt S             output grid in s (default 0.0001)\n"
    "  --initial I        thesis (eq 4.15/5.27, default) or equilibrium (rest)\n"
    "  --rtol R, --atol A solver tolerances (default 1e-5, 1e-7)\n"
    "  --trajectory FILE  also write the sampled trajectories to FILE, columns\n"
    "                     model,t,theta,dtheta,lm1,dlm1,lm2,dlm2,Ft1,Ft2,a1,a2,\n"
    "                     n1,n2,Fact1,Fact2,Fpe1,Fpe2\n"
    "\n"
    "CSV columns: model,amplitude_target,pulse_width,peak_velocity,t_peak,\n"
    "duration,amplitude,final_position,overshoot,glissade,skewness,\n"
    "peak_force_ag,peak_force_ant,min_force_ant,steps,rhs_calls,jac_evals,\n"
    "cpu_seconds.  Units: deg, deg/s, s, gt; steps, RHS calls and Jacobian\n"
    "evaluations of the final integration; CPU seconds of the whole row\n"
    "(equilibrium, width matching and integration).\n"
    "\n"
    "Exit status: 0 ok, 1 a model failed (its row says why), 2 bad arguments.\n";

int cli_simulate(int argc, char **argv)
{
    sim_config c;
    char err[256];
    const char *traj_path = NULL;
    sim_config_defaults(&c);
    for (int i = 1; i < argc; i++) {
        const char *v;
        int rc = 0;
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(simulate_help, stdout);
            return 0;
        } else if ((v = opt_value(argc, argv, &i, "--model"))) {
            if (!(c.models = sim_models_parse(v))) {
                cli_error("--model must be %s or both, got '%s'", sim_model_list(), v);
                return 2;
            }
        } else if ((v = opt_value(argc, argv, &i, "--amplitude"))) {
            rc = set_or_fail(&c, "input.amplitude", v, "--amplitude");
        } else if ((v = opt_value(argc, argv, &i, "--pulse-width"))) {
            rc = set_or_fail(&c, "input.pulse_width", v, "--pulse-width");
        } else if ((v = opt_value(argc, argv, &i, "--t-end"))) {
            rc = set_or_fail(&c, "time.end", v, "--t-end");
        } else if ((v = opt_value(argc, argv, &i, "--dt"))) {
            rc = set_or_fail(&c, "time.dt", v, "--dt");
        } else if ((v = opt_value(argc, argv, &i, "--initial"))) {
            rc = set_or_fail(&c, "input.initial", v, "--initial");
        } else if ((v = opt_value(argc, argv, &i, "--rtol"))) {
            rc = set_or_fail(&c, "solver.rtol", v, "--rtol");
        } else if ((v = opt_value(argc, argv, &i, "--atol"))) {
            rc = set_or_fail(&c, "solver.atol", v, "--atol");
        } else if ((v = opt_value(argc, argv, &i, "--set"))) {
            rc = cli_apply_set(&c, v, "");
        } else if ((v = opt_value(argc, argv, &i, "--trajectory"))) {
            traj_path = v;
        } else if ((v = opt_value(argc, argv, &i, "--fault"))) {
            c.fault = atoi(v); /* test-only, undocumented */
        } else {
            cli_error("simulate: unknown argument '%s' (see saccade simulate --help)", argv[i]);
            return 2;
        }
        if (rc)
            return rc;
    }
    if (sim_config_finalize(&c, err, sizeof err) != SIM_OK) {
        cli_error("%s", err);
        return 2;
    }

    ut_out to = {0};
    FILE *tf = NULL;
    trj_traj *traj = NULL;
    int status = 0;
    /* past a file size limit (ulimit -f) a write fails with EFBIG instead
     * of the signal killing us with the temporary left behind, as in run */
    signal(SIGXFSZ, SIG_IGN);
    if (traj_path) {
        /* complete or not there: ut_out renames it into place at the end */
        if (ut_out_open(&to, traj_path) != 0) {
            cli_error("--trajectory: cannot write '%s': %s", traj_path, strerror(errno));
            return 2;
        }
        tf = to.f;
        if (!(traj = trj_new(4096))) {
            cli_error("out of memory");
            status = 2;
            goto out;
        }
    }
    printf("model,%s\n", sim_csv_metrics_header(1));
    int header = 1;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(c.models & SIM_MASK(m)))
            continue;
        sim_result r;
        char row[1024];
        if (sim_run(&c, m, &r, traj) != SIM_OK) {
            cli_error("%s model: %s", sim_model_names[m], r.message);
            status = 1;
        }
        sim_csv_metrics(&r, 1, row, sizeof row);
        printf("%s,%s\n", sim_model_names[m], row);
        if (tf && r.status == SIM_OK) {
            if (sim_write_trajectory(tf, sim_model_names[m], traj, header) != 0) {
                cli_error("--trajectory: write to '%s' failed: %s", traj_path, strerror(errno));
                status = 2;
                break;
            }
            header = 0;
        }
    }
    fflush(stdout);
out:
    if (tf && status == 2) {
        ut_out_abort(&to);
    } else if (tf && ut_out_commit(&to) != 0) {
        cli_error("--trajectory: write to '%s' failed: %s", traj_path, strerror(errno));
        status = 2;
    }
    trj_free(traj);
    return status;
}
