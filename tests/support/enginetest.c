/* enginetest.c — see enginetest.h. */
#include "support/enginetest.h"

#include "support/testutil.h"

cp_solver *cp_test_solver(void)
{
    cp_solver *s = NULL;
    cp_error err;
    assert_int_equal(cp_solver_new(&s, &err), CP_OK);
    return s;
}

void cp_test_simulate_ok(cp_solver *s, const cp_case *c, unsigned flags, cp_run *r)
{
    cp_error err;
    cp_error_clear(&err);
    cp_status st = cp_simulate(s, c, flags, r, &err);
    if (st != CP_OK)
        print_error("cp_simulate: %s\n", err.msg);
    assert_int_equal(st, CP_OK);
}

const cp_event *cp_test_find_event(const cp_run *r, cp_event_kind k, int vehicle)
{
    for (size_t i = 0; i < r->n_events; i++)
        if (r->events[i].kind == k && (vehicle == 0 || r->events[i].vehicle == vehicle))
            return &r->events[i];
    return NULL;
}

int cp_test_solver_setup(void **state)
{
    cp_solver *s = NULL;
    cp_error err;
    if (cp_solver_new(&s, &err) != CP_OK)
        return -1;
    *state = s;
    return 0;
}

int cp_test_solver_teardown(void **state)
{
    cp_solver_free(*state);
    *state = NULL;
    return 0;
}
