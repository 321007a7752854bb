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

/* CPU seconds of the whole process, every thread: beside the wall time it
 * shows whether the cores were free. */
static inline double bench_cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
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

/* The build's plugin directory (HDA_BUILD, default build, then
 * lib/hda/plugins) and data directory (HDA_DATADIR, else the build's
 * share/hda), each into len bytes. */
void bench_paths(char *plugins, char *data, size_t len);

struct hda_plugins;
struct hda_config;
/* The shipped plugins and a config of the source tree, as the build put
 * them (HDA_BUILD, default build); 0, or -1 with the reason on stderr. */
int bench_load(const char *file, struct hda_plugins *plugins, struct hda_config **cfg,
               char *data, size_t len);

/* Parts contributed by the plugins' benchmarks, linked when present. */
void bench_cld(void) __attribute__((weak));
void bench_piezo(void) __attribute__((weak));
void bench_design(void) __attribute__((weak));
void bench_sweep(void) __attribute__((weak));
void bench_acld(void) __attribute__((weak));

#endif
