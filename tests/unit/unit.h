/* Shared helpers of the CUnit suites: each test_*.c is one executable whose
 * main() calls unit_run() with its table of tests. */
#ifndef HDA_TESTS_UNIT_H
#define HDA_TESTS_UNIT_H

#include <CUnit/Basic.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct unit_test {
    const char *name;
    void (*fn)(void);
} unit_test;

/* Relative closeness with a message naming what was compared. */
#define UNIT_REL(got, want, tol)                                                         \
    do {                                                                                 \
        double g_ = (got), w_ = (want);                                                  \
        double r_ = fabs(g_ - w_) / (fabs(w_) > 0 ? fabs(w_) : 1.0);                      \
        if (!(r_ <= (tol)))                                                              \
            fprintf(stderr, "  %s:%d: %s = %.12g, want %.12g (rel %.3g > %.3g)\n",        \
                    __FILE__, __LINE__, #got, g_, w_, r_, (double)(tol));                \
        CU_ASSERT(r_ <= (tol));                                                          \
    } while (0)

/* Directory of the shipped data in the build tree (BUILD/share/hda). */
static inline const char *unit_datadir(void)
{
    const char *d = getenv("HDA_DATADIR");
    return d ? d : "build/share/hda";
}

static inline int unit_run(const char *suite, const unit_test *tests)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite(suite, NULL, NULL);
    for (const unit_test *t = tests; t->name; t++)
        CU_add_test(s, t->name, t->fn);
    CU_basic_set_mode(CU_BRM_NORMAL);
    CU_basic_run_tests();
    unsigned failed = CU_get_number_of_failures() + CU_get_number_of_tests_failed();
    CU_cleanup_registry();
    return failed ? 1 : 0;
}

#endif
