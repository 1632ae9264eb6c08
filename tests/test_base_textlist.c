/* test_base_textlist.c — sentences into fixed arrays (crashpulse/textlist.h). */
#include "support/testutil.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "crashpulse/textlist.h"

typedef struct list {
    char s[3][40];
    size_t n;
} list;

static int add(list *l, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int r = cp_textlist_vadd(&l->s[0][0], sizeof l->s[0], 3, &l->n, fmt, ap);
    va_end(ap);
    return r;
}

static void full_list_says_so(void **state)
{
    (void)state;
    list l;
    memset(&l, 0, sizeof l);
    assert_int_equal(add(&l, "first %d", 1), 0);
    assert_int_equal(add(&l, "second %s", "two"), 0);
    assert_int_equal(add(&l, "third"), 0);
    assert_int_equal(l.n, 3);
    assert_string_equal(l.s[0], "first 1");
    assert_string_equal(l.s[2], "third");
    /* a fourth: the last place now says that more were raised (cut to
     * its 40 bytes), the first two stay */
    assert_int_equal(add(&l, "fourth"), -1);
    assert_int_equal(l.n, 3);
    assert_string_equal(l.s[0], "first 1");
    assert_string_equal(l.s[1], "second two");
    assert_int_equal(strncmp(l.s[2], "More warnings were raised than the 2", 36), 0);
    assert_int_equal(strlen(l.s[2]), 39);
}

static void append(void **state)
{
    (void)state;
    char b[12] = "ab";
    assert_int_equal(cp_text_append(b, sizeof b, "%s-%d", "cd", 5), 0);
    assert_string_equal(b, "abcd-5");
    assert_int_equal(cp_text_append(b, sizeof b, "%s", "123456789"), -1);
    assert_string_equal(b, "abcd-512345");
    assert_int_equal(cp_text_append(b, sizeof b, "x"), -1);
    assert_string_equal(b, "abcd-512345");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(full_list_says_so),
        cmocka_unit_test(append),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
