/* The design benchmark: hda_design_run_jobs on the paper cantilever with the
 * shipped plugins, as `hda design -j N configs/examples/paper-cantilever.yaml`
 * does it: median wall time on one thread and on every processor, their
 * ratio, and the candidates the model evaluated.  The process's CPU time
 * beside the wall time shows whether the cores were free: on a loaded
 * machine -j N gets little more CPU than -j 1 and its ratio says little. */
#include <stdio.h>
#include <time.h>
#include "hda/hda.h"
#include "bench.h"

void bench_design(void)
{
    const char *file = "configs/examples/paper-cantilever.yaml";
    char data[1024];
    hda_plugins plugins = {0};
    hda_config *cfg;
    if (bench_load(file, &plugins, &cfg, data, sizeof data))
        return;
    enum { REPS = 7 };
    const int cores = hda_parallel_jobs(0), jobs[2] = {1, cores};
    double med[2] = {0, 0}, cpu[2] = {0, 0};
    int evaluated = 0, ad = 0;
    for (int j = 0; j < 2; j++) {
        double t[REPS], c[REPS];
        int r = 0;
        for (; r < REPS; r++) {
            hda_design *d;
            double t0 = bench_now(), c0 = bench_cpu_now();
            if (hda_design_run_jobs(cfg, &plugins, data, jobs[j], &d)) {
                fprintf(stderr, "bench: %s\n", hda_errmsg());
                break;
            }
            t[r] = bench_now() - t0;
            c[r] = bench_cpu_now() - c0;
            evaluated = d->evaluated;
            ad = 0;
            for (int p = 0; p < d->layout->npatch; p++)
                ad += (d->layout->patch[p].method->flags & HDA_METHOD_ACTIVE) != 0;
            hda_design_free(d);
        }
        if (r < REPS)
            break;
        med[j] = bench_median(t, REPS);
        cpu[j] = bench_median(c, REPS);
    }
    printf("\nhda design %s (load excluded), medians of %d runs:\n"
           "  -j 1: %.0f ms (CPU %.0f ms); -j %d: %.0f ms (CPU %.0f ms): %.2fx faster\n"
           "  %d candidate models evaluated, %d of %d targets active (target <= 80 ms)\n",
           file, REPS, 1e3 * med[0], 1e3 * cpu[0], cores, 1e3 * med[1], 1e3 * cpu[1],
           med[1] > 0 ? med[0] / med[1] : 0, evaluated, ad, cfg->design.ntarget);
    hda_config_free(cfg);
    hda_plugins_unload(&plugins);
}
