/* enginetest.h — helpers for the test programs that run the engine. */
#ifndef CP_ENGINETEST_H
#define CP_ENGINETEST_H

#include "crashpulse/model.h"

/* A new solver (the test fails if it cannot be made); free with
 * cp_solver_free. */
cp_solver *cp_test_solver(void);

/* cp_simulate that must succeed; prints the engine's message if not. */
void cp_test_simulate_ok(cp_solver *s, const cp_case *c, unsigned flags, cp_run *r);

/* The first event of kind k (of vehicle 1 or 2, or of any with 0), or NULL. */
const cp_event *cp_test_find_event(const cp_run *r, cp_event_kind k, int vehicle);

/* cmocka group set-up and tear-down keeping one solver in *state. */
int cp_test_solver_setup(void **state);
int cp_test_solver_teardown(void **state);

#endif
