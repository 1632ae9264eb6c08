/* cmd_simulate.c — `crashpulse simulate`: every model of the paper for the
 * selected scenarios, printed as the Table 1 layout (in SI, US customary or
 * both units), JSON or CSV (SI only). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "crashpulse/analysis.h"
#include "crashpulse/output.h"

static void help(void)
{
    printf("usage: crashpulse simulate [CASE] [--scenario NAME|all] [--set SECTION.KEY=VALUE]...\n"
           "                           [--format table|json|csv] [--units si|us|both] [-o FILE]\n\n"
           "Simulate the case (default: the paper's test without braking) with the\n"
           "nonlinear model, linear curves A and B and impulse & momentum.\n\n"
           "  CASE               case file (INI); see README 'Case files'\n"
           "  --scenario NAME    scenario of the case file, or 'all' (default: the base case)\n"
           "  --set K=V          override a key, e.g. --set struck.brake=0.35\n"
           "                     --set contact.k=\"5000 lb/ft\"; repeatable\n"
           "  --format FMT       table (default), json (SI, README 'JSON output'),\n"
           "                     csv (time histories of the nonlinear run)\n"
           "  --units U          units of the table: si (default), us (mph, lbf·s, in, lbf,\n"
           "                     lb, lb/ft, lb·s/ft) or both (each dimensional row in SI,\n"
           "                     then in US units); times stay in s and accelerations in\n"
           "                     g. JSON and CSV are always SI: --units us or both with\n"
           "                     --format json or csv is a usage error\n"
           "  --verbose          solver diagnostics and warnings on stderr\n"
           "  -o FILE            write to FILE (complete or not at all) instead of\n"
           "                     standard output ('-')\n");
}

int cp_cmd_simulate(int argc, char **argv)
{
    cp_cli_case opt = {0};
    const char *format = "table";
    const char *out = NULL; /* -o FILE; NULL or "-": standard output */
    const char *units = "si";
    for (int i = 1; i < argc;) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        int r = cp_cli_case_arg(&opt, argc, argv, &i);
        if (r < 0)
            return CP_EXIT_USAGE;
        if (r > 0)
            continue;
        if (strcmp(argv[i], "--format") == 0 && i + 1 < argc) {
            format = argv[i + 1];
            i += 2;
        } else if (strncmp(argv[i], "--format=", 9) == 0) {
            format = argv[i] + 9;
            i++;
        } else if ((strcmp(argv[i], "-o") == 0 || strcmp(argv[i], "--output") == 0) &&
                   i + 1 < argc) {
            out = argv[i + 1];
            i += 2;
        } else if (strcmp(argv[i], "--units") == 0 && i + 1 < argc) {
            units = argv[i + 1];
            i += 2;
        } else if (strncmp(argv[i], "--units=", 8) == 0) {
            units = argv[i] + 8;
            i++;
        } else {
            return cp_cli_usage("simulate", "unknown option '%s'", argv[i]);
        }
    }
    int fmt;
    if (strcmp(format, "table") == 0)
        fmt = 0;
    else if (strcmp(format, "json") == 0)
        fmt = 1;
    else if (strcmp(format, "csv") == 0)
        fmt = 2;
    else
        return cp_cli_usage("simulate", "--format: expected table, json or csv, found '%s'",
                            format);
    cp_output_units u;
    if (cp_cli_units("simulate", units, &u) != 0)
        return CP_EXIT_USAGE;
    if (fmt != 0 && u != CP_UNITS_SI)
        return cp_cli_usage("simulate", "--units %s: only the table has US units; --format "
                            "%s is always SI", units, format);

    cp_caseset cs;
    size_t *sel, n_sel;
    int rc = cp_cli_load(&opt, NULL, &cs, &sel, &n_sel);
    if (rc != CP_EXIT_OK)
        return rc;

    cp_error err;
    cp_error_clear(&err);
    cp_cli_runs runs = {0};
    cp_status st = cp_cli_analyze(&cs, sel, n_sel, fmt == 2 ? CP_SIM_HISTORY : 0, &runs, &err);
    if (st == CP_OK && opt.verbose)
        cp_cli_verbose(&runs);
    cp_cli_out o;
    if (st == CP_OK && (st = cp_cli_out_begin(&o, out, &err)) == CP_OK) {
        if (fmt == 0)
            st = cp_output_table_units(o.fp, runs.ptrs, n_sel, u, &err);
        else if (fmt == 1)
            st = cp_output_json(o.fp, runs.ptrs, n_sel, &err);
        else
            st = cp_output_csv(o.fp, runs.ptrs, n_sel, &err);
        st = cp_cli_out_end(&o, st, &err);
    }
    rc = st == CP_OK ? CP_EXIT_OK : cp_cli_fail(&err);
    cp_cli_runs_free(&runs);
    free(sel);
    cp_caseset_free(&cs);
    return rc;
}
