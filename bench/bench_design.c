/* The design benchmark: hda_design_run_jobs with the shipped plugins, as
 * `hda design -j N` does it, on the paper cantilever as shipped
 * (configs/examples/paper-cantilever.yaml: cld, piezo-ad and acld) and as
 * issue 13 set its target on it (bench/configs/paper-cantilever-cld-ad.yaml:
 * cld and piezo-ad, the methods it listed then): median wall time on one
 * thread and on every processor, their ratio, the candidates evaluated, and
 * the whole `hda design -j N` command's wall time (start-up, loading and
 * output included), which is what the target measures.  The
 * process's CPU time beside the wall time shows whether the cores were
 * free: on a loaded machine -j N gets little more CPU than -j 1 and its
 * ratio says little. */
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "hda/hda.h"
#include "bench.h"

enum { REPS = 7 };

extern char **environ;

/* Median wall time of `hda design -j jobs file` run REPS times from the
 * build (HDA_BUILD, default build), its output to /dev/null; 0 when it
 * cannot be run or fails. */
static double command_wall(const char *file, int jobs)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char exe[1024], j[16];
    snprintf(exe, sizeof exe, "%s/bin/hda", build);
    snprintf(j, sizeof j, "%d", jobs);
    char *argv[] = {exe, "design", (char *)file, "-j", j, NULL};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    double t[REPS];
    int r = 0;
    for (; r < REPS; r++) {
        pid_t pid;
        int status;
        const double t0 = bench_now();
        if (posix_spawn(&pid, exe, &fa, NULL, argv, environ) ||
            waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status))
            break;
        t[r] = bench_now() - t0;
    }
    posix_spawn_file_actions_destroy(&fa);
    return r == REPS ? bench_median(t, REPS) : 0;
}

static void design_one(const char *file, const char *what)
{
    char data[1024];
    hda_plugins plugins = {0};
    hda_config *cfg;
    if (bench_load(file, &plugins, &cfg, data, sizeof data))
        return;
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
    const double wall = command_wall(file, cores);
    printf("\nhda design %s\n(%s), medians of %d runs:\n"
           "  -j 1: %.0f ms (CPU %.0f ms); -j %d: %.0f ms (CPU %.0f ms): %.2fx faster\n"
           "  %d candidate models evaluated, %d of %d targets active\n"
           "  the whole hda design -j %d command: %.0f ms wall (target <= 80 ms)\n",
           file, what, REPS, 1e3 * med[0], 1e3 * cpu[0], cores, 1e3 * med[1], 1e3 * cpu[1],
           med[1] > 0 ? med[0] / med[1] : 0, evaluated, ad, cfg->design.ntarget, cores,
           1e3 * wall);
    hda_config_free(cfg);
    hda_plugins_unload(&plugins);
}

void bench_design(void)
{
    design_one("configs/examples/paper-cantilever.yaml", "as shipped: cld, piezo-ad and acld");
    design_one("bench/configs/paper-cantilever-cld-ad.yaml",
               "as issue 13 set its target: cld and piezo-ad");
}
