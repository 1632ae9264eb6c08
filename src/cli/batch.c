/* batch.c — several case files in one command (cli.h, cp_cli_batch_run):
 * load each, select its scenarios, analyse every scenario on its own so
 * that one failure can be reported beside the others (--keep-going).
 *
 * Scenarios are analysed on two threads (the machines crashpulse runs on
 * in CI have two cores; the engine keeps no global state and each thread
 * has its own solver). Items are claimed in order from a shared counter
 * and every result lands in its own slot, so the output does not depend
 * on which thread ran what. */
#include "cli/cli.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BATCH_THREADS 2

/* An empty case standing for a case file that could not be loaded. */
static const cp_case no_case;

typedef struct worker_ctx {
    cp_cli_batch *b;
    unsigned flags;
    pthread_mutex_t lock;
    size_t next;
    int stop;          /* without keep-going: a failure was seen */
    size_t first_fail; /* lowest failed item index */
    int keep_going;
} worker_ctx;

static void run_item(cp_solver *s, cp_cli_item *it, unsigned flags)
{
    cp_error err;
    cp_error_clear(&err);
    cp_analysis_init(&it->an);
    it->ran = 1;
    it->status = cp_cli_analyze_case(s, it->input, flags, &it->an, &err);
    if (it->status != CP_OK) {
        cp_error_prefix(&err, "scenario %s: ", it->input->name);
        snprintf(it->error, sizeof it->error, "%s", err.msg);
        it->an.input = *it->input; /* a failed run still says what it was */
    }
}

static void *worker(void *arg)
{
    worker_ctx *w = arg;
    cp_solver *s = NULL;
    cp_error err;
    int have_solver = cp_solver_new(&s, &err) == CP_OK;
    for (;;) {
        pthread_mutex_lock(&w->lock);
        size_t k = w->next;
        int stop = w->stop && !w->keep_going && k > w->first_fail;
        if (!stop)
            w->next++;
        pthread_mutex_unlock(&w->lock);
        if (stop || k >= w->b->n_items)
            break;
        cp_cli_item *it = &w->b->items[k];
        if (it->status != CP_OK) /* its case file failed to load */
            continue;
        if (!have_solver) {
            it->status = err.status;
            snprintf(it->error, sizeof it->error, "%s", err.msg);
        } else {
            run_item(s, it, w->flags);
        }
        if (it->status != CP_OK) {
            pthread_mutex_lock(&w->lock);
            if (!w->stop || k < w->first_fail)
                w->first_fail = k;
            w->stop = 1;
            pthread_mutex_unlock(&w->lock);
        }
    }
    cp_solver_free(s);
    return NULL;
}

void cp_cli_batch_free(cp_cli_batch *b)
{
    for (size_t k = 0; k < b->n_items; k++)
        if (b->items[k].ran)
            cp_analysis_free(&b->items[k].an);
    free(b->items);
    for (size_t i = 0; i < b->n_cases; i++) {
        if (b->cases[i].loaded)
            cp_caseset_free(&b->cases[i].cs);
        free(b->cases[i].path);
    }
    free(b->cases);
    memset(b, 0, sizeof *b);
}

void cp_cli_batch_meta(const cp_cli_batch *b, size_t k, cp_output_meta *m)
{
    const cp_cli_item *it = &b->items[k];
    const cp_cli_bcase *c = &b->cases[it->case_index];
    m->case_path = c->path;
    m->case_sha256 = c->sha256;
    m->status = it->status == CP_OK ? "ok" : "failed";
    m->error = it->status == CP_OK ? NULL : it->error;
}

/* The first pass over several case files: each file's plan is added to
 * the command's budget, and the load stops there (planned set) instead of
 * building. */
typedef struct batch_plan {
    cp_cli_budget *budget;
    int planned;
} batch_plan;

static cp_status plan_only(const cp_caseset_plan *plan, void *user, cp_error *err)
{
    batch_plan *p = user;
    cp_status st = cp_cli_budget_check(plan, p->budget, err);
    if (st != CP_OK)
        return st;
    p->planned = 1;
    return cp_error_set(err, CP_ERR_INPUT, "%s: planned", plan->source);
}

int cp_cli_batch_run(cp_cli_batch *b, const cp_cli_case *o, const char *def_case,
                     const char *def_scenario, unsigned flags, int keep_going)
{
    memset(b, 0, sizeof *b);
    char **paths = NULL;
    size_t np = 0;
    int rc = CP_EXIT_OK;
    if (o->n_cases > 0) {
        rc = cp_cli_expand_cases(o->cases, o->n_cases, &paths, &np);
        if (rc != CP_EXIT_OK)
            return rc;
    } else if (o->case_path || def_case) {
        const char *one[1] = {o->case_path ? o->case_path : def_case};
        if ((rc = cp_cli_expand_cases(one, 1, &paths, &np)) != CP_EXIT_OK)
            return rc;
    }
    size_t ncase = np ? np : 1;
    b->cases = calloc(ncase, sizeof *b->cases);
    if (!b->cases) {
        cp_cli_paths_free(paths, np);
        return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory");
    }
    b->n_cases = ncase;
    for (size_t i = 0; i < np; i++)
        b->cases[i].path = paths[i]; /* owned by the batch now */
    free(paths);

    /* The budgets of the whole command are checked on the plans of every
     * file (caseio.h) before any case of any file is built: with several
     * files each is read once for its plan, then again to build it. */
    cp_cli_budget budget;
    cp_cli_budget_init(&budget, flags);
    cp_cli_budget_lists(&budget, o, def_scenario);
    int two_pass = ncase > 1;
    size_t total = 0;
    for (int pass = two_pass ? 0 : 1; pass < 2; pass++)
        for (size_t i = 0; i < ncase; i++) {
            cp_cli_bcase *c = &b->cases[i];
            if (c->status != CP_OK) /* failed in the first pass */
                continue;
            cp_error err;
            cp_error_clear(&err);
            batch_plan plan = {&budget, 0};
            /* only the scenarios asked for are built (one name or none) */
            c->status = cp_caseset_load_check(&c->cs, c->path, o->sets, o->n_sets,
                                              cp_cli_build_select(o, def_scenario),
                                              pass == 0 ? plan_only
                                              : two_pass ? NULL
                                                         : cp_cli_budget_check,
                                              pass == 0 ? (void *)&plan : (void *)&budget, &err);
            if (budget.refused) { /* the command's limit, not the file's: it ends here */
                rc = cp_cli_fail(&err);
                cp_cli_batch_free(b);
                return rc;
            }
            if (pass == 0 && plan.planned)
                c->status = CP_OK; /* read and planned; built in the second pass */
            c->loaded = pass == 1 && c->status == CP_OK;
            if (c->loaded && c->path && cp_cli_sha256_file(c->path, c->sha256, &err) != CP_OK) {
                c->status = err.status;
                cp_caseset_free(&c->cs);
                c->loaded = 0;
            }
            size_t n_sel = 0;
            if (c->loaded) {
                size_t *sel = calloc(c->cs.n, sizeof *sel);
                if (!sel)
                    c->status = cp_error_set(&err, CP_ERR_NOMEM, "out of memory");
                else
                    c->status = cp_cli_select(o, def_scenario, &c->cs, sel, &n_sel, &err);
                free(sel);
            }
            if (c->status != CP_OK) {
                snprintf(c->error, sizeof c->error, "%s", err.msg);
                b->failed++;
                int code = cp_status_exit_code(c->status);
                if (!keep_going) {
                    rc = cp_cli_fail(&err);
                    cp_cli_batch_free(b);
                    return rc;
                }
                if (code > b->worst)
                    b->worst = code;
                n_sel = 1; /* one item that says the case failed */
            }
            if (pass == 1 || c->status != CP_OK) {
                c->n_items = n_sel;
                total += n_sel;
            }
        }
    b->items = calloc(total ? total : 1, sizeof *b->items);
    if (!b->items) {
        cp_cli_batch_free(b);
        return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory");
    }
    b->n_items = total;
    size_t k = 0;
    for (size_t i = 0; i < ncase; i++) {
        cp_cli_bcase *c = &b->cases[i];
        c->first = k;
        if (c->status != CP_OK) {
            cp_cli_item *it = &b->items[k++];
            it->case_index = i;
            it->input = &no_case;
            it->status = c->status;
            snprintf(it->error, sizeof it->error, "%s", c->error);
            cp_analysis_init(&it->an);
            it->ran = 1;
            continue;
        }
        size_t *sel = calloc(c->cs.n, sizeof *sel), n_sel = 0;
        cp_error err;
        if (!sel) {
            cp_cli_batch_free(b);
            return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory");
        }
        cp_cli_select(o, def_scenario, &c->cs, sel, &n_sel, &err);
        for (size_t j = 0; j < n_sel; j++) {
            cp_cli_item *it = &b->items[k++];
            it->case_index = i;
            it->input = &c->cs.cases[sel[j]];
            it->status = CP_OK;
        }
        free(sel);
    }

    /* the work budgets again, on the cases as built, before anything runs */
    {
        const cp_case **cases = malloc((b->n_items ? b->n_items : 1) * sizeof *cases);
        size_t nc = 0;
        cp_error err;
        if (!cases) {
            cp_cli_batch_free(b);
            return cp_cli_fail_msg(CP_EXIT_FAILURE, "out of memory");
        }
        for (size_t j = 0; j < b->n_items; j++)
            if (b->items[j].status == CP_OK)
                cases[nc++] = b->items[j].input;
        cp_status st = cp_cli_check_budget_cases(cases, nc, flags, &err);
        free(cases);
        if (st != CP_OK) {
            cp_cli_batch_free(b);
            return cp_cli_fail(&err);
        }
    }

    worker_ctx w;
    memset(&w, 0, sizeof w);
    w.b = b;
    w.flags = flags;
    w.keep_going = keep_going;
    pthread_mutex_init(&w.lock, NULL);
    pthread_t th[BATCH_THREADS];
    int started = 0;
    size_t want = total < BATCH_THREADS ? total : BATCH_THREADS;
    for (size_t t = 1; t < want; t++)
        if (pthread_create(&th[started], NULL, worker, &w) == 0)
            started++;
    worker(&w); /* this thread works too */
    for (int t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    pthread_mutex_destroy(&w.lock);

    for (size_t j = 0; j < total; j++) {
        cp_cli_item *it = &b->items[j];
        if (it->status == CP_OK || b->cases[it->case_index].status != CP_OK)
            continue;
        b->failed++;
        int code = cp_status_exit_code(it->status);
        if (!keep_going) {
            cp_error e;
            e.status = it->status;
            snprintf(e.msg, sizeof e.msg, "%s", it->error);
            rc = cp_cli_fail(&e);
            cp_cli_batch_free(b);
            return rc;
        }
        if (code > b->worst)
            b->worst = code;
    }
    return CP_EXIT_OK;
}
