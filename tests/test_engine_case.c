/* test_engine_case.c — defaults and validation of a case (case.h). */
#include "support/testutil.h"

#include <string.h>

#include "crashpulse/case.h"

/* The default case is the paper's no-braking test ("Experimental conditions"). */
static void default_is_paper_test(void **state)
{
    (void)state;
    cp_case c;
    cp_case_default(&c);
    assert_rel(c.struck.mass, 1287.0, 0);
    assert_rel(c.striking.mass, 1637.0, 0);
    assert_rel(c.striking.speed, 1.08, 0);
    assert_rel(c.contact.k, 73e3, 0);
    assert_rel(c.contact.cd, 96e3, 0);
    assert_int_equal(cp_case_validate(&c, NULL), CP_OK);
    /* m1 m2 / (m1 + m2) computed by hand: 1287*1637/2924 */
    assert_rel(cp_case_mbar(&c), 720.5263337893297, 1e-12);
}

static void rejects_bad_values(void **state)
{
    (void)state;
    cp_case c;
    cp_error err;
    cp_case_default(&c);
    c.struck.mass = -1;
    assert_int_equal(cp_case_validate(&c, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "struck.mass"));

    cp_case_default(&c);
    c.striking.speed = 0.0;
    assert_int_equal(cp_case_validate(&c, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "no collision"));

    cp_case_default(&c);
    c.contact.cd = 0.0 / 0.0;
    assert_int_equal(cp_case_validate(&c, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "contact.cd"));

    cp_case_default(&c);
    c.struck.brake = -0.1;
    assert_int_equal(cp_case_validate(&c, &err), CP_ERR_INPUT);
    assert_non_null(strstr(err.msg, "struck.brake"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(default_is_paper_test),
        cmocka_unit_test(rejects_bad_values),
    };
    return cmocka_run_group_tests_name("engine_case", tests, NULL, NULL);
}
