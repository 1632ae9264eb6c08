/* test_engine_solver_faults.c — a solver whose integrator cannot be
 * configured: cp_solver_new fails cleanly with the library's reason in its
 * message, and frees everything (the sanitizer build runs this path). The
 * linker wraps ERKStepSetTableNum (Makefile) so that the test decides when
 * it fails. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include <arkode/arkode_erkstep.h>

#include "crashpulse/model.h"

int __real_ERKStepSetTableNum(void *mem, ARKODE_ERKTableID id);
int __wrap_ERKStepSetTableNum(void *mem, ARKODE_ERKTableID id);

static int fail_table;

int __wrap_ERKStepSetTableNum(void *mem, ARKODE_ERKTableID id)
{
    if (fail_table)
        return ARK_ILL_INPUT;
    return __real_ERKStepSetTableNum(mem, id);
}

static void configuration_failure_is_clean(void **state)
{
    (void)state;
    fail_table = 1;
    cp_solver *s = (cp_solver *)&fail_table; /* must be reset to NULL */
    cp_error err;
    cp_error_clear(&err);
    assert_int_equal(cp_solver_new(&s, &err), CP_ERR_SOLVER);
    assert_null(s);
    assert_int_equal(err.status, CP_ERR_SOLVER);
    assert_non_null(strstr(err.msg, "cannot configure the ARKODE integrator"));
}

static void works_again_when_the_library_does(void **state)
{
    (void)state;
    fail_table = 0;
    cp_solver *s = NULL;
    cp_error err;
    assert_int_equal(cp_solver_new(&s, &err), CP_OK);
    assert_non_null(s);
    cp_solver_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(configuration_failure_is_clean),
        cmocka_unit_test(works_again_when_the_library_does),
    };
    return cmocka_run_group_tests_name("engine_solver_faults", tests, NULL, NULL);
}
