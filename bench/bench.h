/* Shared timing helpers of the benchmark program and its per-plugin parts. */
#ifndef HDA_BENCH_H
#define HDA_BENCH_H

#include <stdlib.h>
#include <time.h>

static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static inline int bench_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median of n timings (sorts t). */
static inline double bench_median(double *t, int n)
{
    qsort(t, (size_t)n, sizeof *t, bench_cmp);
    return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

/* Parts contributed by the plugins' benchmarks, linked when present. */
void bench_cld(void) __attribute__((weak));
void bench_piezo(void) __attribute__((weak));
void bench_design(void) __attribute__((weak));
void bench_sweep(void) __attribute__((weak));

#endif
