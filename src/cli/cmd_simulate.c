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
    printf("usage: crashpulse simulate [CASE|DIR]... [--scenario NAME[,NAME...]|all]...\n"
           "                           [--set SECTION.KEY=VALUE]... [--format table|json|csv]\n"
           "                           [--units si|us|both] [--keep-going] [--strict] [-o FILE]\n\n"
           "Simulate the case (default: the paper's test without braking) with the\n"
           "nonlinear model, linear curves A and B and impulse & momentum.\n\n"
           "  CASE               case file (INI); see README 'Case files'. Several may be\n"
           "                     given; a DIR stands for every *.ini in it, sorted\n"
           "  --scenario LIST    scenarios of each case file, separated by commas, or\n"
           "                     'all' (default: the base case); repeatable\n"
           "  --keep-going       run every scenario even when some fail; each failure is\n"
           "                     reported in the output (JSON \"status\": \"failed\" and\n"
           "                     \"error\") and the exit status is 1 (2 for a case file that\n"
           "                     cannot be read) at the end\n"
           "  --strict           exit 1 when a scenario has a warning, a second impact, a\n"
           "                     creep stop or no linear curve B (the output is written)\n"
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
    opt.many = 1;
    const char *format = "table";
    const char *out = NULL; /* -o FILE; NULL or "-": standard output */
    const char *units = "si";
    int keep_going = 0, strict = 0;
    for (int i = 1; i < argc;) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help();
            return CP_EXIT_OK;
        }
        if (strcmp(argv[i], "--keep-going") == 0) {
            keep_going = 1;
            i++;
            continue;
        }
        if (strcmp(argv[i], "--strict") == 0) {
            strict = 1;
            i++;
            continue;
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

    cp_cli_batch b;
    int rc = cp_cli_batch_run(&b, &opt, NULL, NULL, fmt == 2 ? CP_SIM_HISTORY : 0, keep_going);
    if (rc != CP_EXIT_OK)
        return rc;

    cp_error err;
    cp_error_clear(&err);
    const cp_analysis **ptrs = calloc(b.n_items ? b.n_items : 1, sizeof *ptrs);
    cp_output_meta *meta = calloc(b.n_items ? b.n_items : 1, sizeof *meta);
    cp_status st = ptrs && meta ? CP_OK : cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
    size_t n_ok = 0, issues = 0;
    for (size_t k = 0; st == CP_OK && k < b.n_items; k++) {
        cp_cli_batch_meta(&b, k, &meta[k]);
        ptrs[k] = &b.items[k].an;
        if (b.items[k].status == CP_OK)
            n_ok++;
    }
    if (st == CP_OK && opt.verbose)
        for (size_t k = 0; k < b.n_items; k++)
            if (b.items[k].status == CP_OK) {
                cp_cli_runs one = {1, &b.items[k].an, NULL};
                cp_cli_verbose(&one);
            }
    cp_cli_out o;
    if (st == CP_OK && (st = cp_cli_out_begin(&o, out, &err)) == CP_OK) {
        if (fmt == 1) {
            st = cp_output_json_meta(o.fp, ptrs, meta, b.n_items, CP_GIT_REV, &err);
        } else {
            /* table and CSV hold the runs that succeeded; failures follow on stderr */
            const cp_analysis **good = ptrs;
            size_t ng = 0;
            for (size_t k = 0; k < b.n_items; k++)
                if (b.items[k].status == CP_OK)
                    good[ng++] = &b.items[k].an;
            if (ng > 0 && fmt == 0)
                st = cp_output_table_units(o.fp, good, ng, u, &err);
            else if (ng > 0)
                st = cp_output_csv(o.fp, good, ng, &err);
        }
        st = cp_cli_out_end(&o, st, &err);
    }
    if (st == CP_OK) {
        for (size_t k = 0; k < b.n_items; k++) {
            const cp_cli_item *it = &b.items[k];
            const char *cf = b.cases[it->case_index].path;
            if (it->status != CP_OK)
                cp_cli_fail_msg(cp_status_exit_code(it->status), "%s: failed: %s",
                                cf ? cf : "(built-in case)", it->error);
            else if (strict)
                issues += cp_cli_strict_issues(&it->an, cf);
        }
    }
    rc = st != CP_OK ? cp_cli_fail(&err) : b.failed ? (b.worst ? b.worst : CP_EXIT_FAILURE)
                                         : issues ? CP_EXIT_FAILURE : CP_EXIT_OK;
    (void)n_ok;
    free(ptrs);
    free(meta);
    cp_cli_batch_free(&b);
    return rc;
}
