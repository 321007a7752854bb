/* The sweep benchmark: a 20-point sweep of the paper cantilever's beam
 * thickness (1.5 to 2.5 mm, as `hda sweep --param set --key beam.thickness`
 * runs it) through hda_sweep_run on one thread and on every processor:
 * median wall and CPU time and their ratio (issue: at least 1.7x on 2
 * cores).  CPU time beside wall time shows whether the cores were free. */
#include <stdio.h>
#include <time.h>
#include "hda/hda.h"
#include "bench.h"

void bench_sweep(void)
{
    const char *file = "configs/examples/paper-cantilever.yaml";
    char data[1024];
    hda_plugins plugins = {0};
    hda_config *cfg;
    if (bench_load(file, &plugins, &cfg, data, sizeof data))
        return;
    enum { REPS = 5 };
    const int cores = hda_parallel_jobs(0), jobs[2] = {1, cores};
    double med[2] = {0, 0}, cpu[2] = {0, 0};
    const hda_sweep_spec spec = {.param = "set", .key = "beam.thickness", .from = "1.5 mm",
                                 .to = "2.5 mm", .points = 20};
    for (int j = 0; j < 2; j++) {
        double t[REPS], c[REPS];
        int r = 0;
        for (; r < REPS; r++) {
            hda_sweep s;
            const hda_sweep_run_opts ro = {jobs[j], 0, NULL, NULL, NULL};
            int failed;
            double t0 = bench_now(), c0 = bench_cpu_now();
            int rc = hda_sweep_new(cfg, &plugins, data, &spec, &s);
            if (!rc)
                rc = hda_sweep_run(&s, &ro, &failed);
            t[r] = bench_now() - t0;
            c[r] = bench_cpu_now() - c0;
            hda_sweep_free(&s);
            if (rc) {
                fprintf(stderr, "bench: %s\n", hda_errmsg());
                break;
            }
        }
        if (r < REPS)
            break;
        med[j] = bench_median(t, REPS);
        cpu[j] = bench_median(c, REPS);
    }
    printf("\nhda sweep of %s, 20 points of beam.thickness, medians of %d runs:\n"
           "  -j 1: %.0f ms (CPU %.0f ms); -j %d: %.0f ms (CPU %.0f ms): %.2fx faster "
           "(target >= 1.7x on 2 cores)\n",
           file, REPS, 1e3 * med[0], 1e3 * cpu[0], cores, 1e3 * med[1], 1e3 * cpu[1],
           med[1] > 0 ? med[0] / med[1] : 0);
    hda_config_free(cfg);
    hda_plugins_unload(&plugins);
}
