/* The acld part of hda's benchmark: the cost of one design candidate
 * evaluation (model from the config, patch_check with its tuning, and the
 * half-power loss factor of the target) for an ACLD patch on the paper
 * cantilever's mode 1, beside a CLD and a piezo-ad patch on the same span,
 * at N = 100 elements (medians of repeated runs). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "hda/hda.h"
#include "bench.h"

static const char *const bench_acld_head =
    "hda: 1\n"
    "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"
    "       boundary: clamped-free}\n"
    "mesh: {elements: 100}\n"
    "analysis: {modes: 4, temperature: 20 degC, force_at: 0.02, response_at: 1.0,\n"
    "           band: [1 Hz, 1000 Hz]}\n"
    "patches:\n";

static const char *const bench_acld_patch[3] = {
    "  - {method: cld, span: [0.06, 0.26], core: {material: ISD112, thickness: 0.254 mm},\n"
    "     constraining: {material: Al-6082, thickness: 0.5 mm}}\n",
    "  - {method: piezo-ad, span: [0.06, 0.26], transducer: PIC255-plate,\n"
    "     controller: {law: ppf, mode: 1, tune: true},\n"
    "     amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}}\n",
    "  - {method: acld, span: [0.06, 0.26], transducer: PIC255-plate,\n"
    "     core: {material: ISD112, thickness: 0.254 mm},\n"
    "     controller: {law: ppf, mode: 1, tune: true},\n"
    "     amplifier: {gain: 1, bandwidth: 2 kHz, order: 1, v_max: 100 V, delay: 0 s}}\n"};

static void bench_acld_fail(const char *what)
{
    fprintf(stderr, "bench_acld: %s: %s\n", what, hda_errmsg());
    exit(3);
}

/* One candidate evaluation; *eta receives the closed-loop half-power loss
 * factor of mode 1. */
static double bench_acld_once(const hda_config *cfg, const hda_plugins *set, double *eta)
{
    const double t0 = bench_now();
    hda_model *m;
    if (hda_model_from_config_subset(cfg, set, NULL, 1, &m))
        bench_acld_fail("model and check");
    hda_half_power hp;
    const double L = m->beam.length;
    if (hda_loss_half_power(m, 1, 0.02 * L, L, 10.0, 50.0, &hp))
        bench_acld_fail("half-power");
    const double t = bench_now() - t0;
    *eta = hp.eta;
    hda_model_free(m);
    return t;
}

void bench_acld(void);
void bench_acld(void)
{
    char dir[512], datadir[512];
    bench_paths(dir, datadir, sizeof dir);
    hda_plugins set = {0};
    if (hda_plugins_load_dirs(&set, dir) || !hda_plugins_find(&set, "acld"))
        bench_acld_fail("plugins");
    static const char *const name[3] = {"cld", "piezo-ad", "acld"};
    double med[3];
    printf("\nACLD: one candidate evaluation at N = 100 (model, patch_check with tuning, "
           "half-power eta of mode 1), x/L 0.06-0.26\n");
    printf("%10s %12s %10s %10s\n", "method", "median [ms]", "x cld", "eta");
    for (int k = 0; k < 3; k++) {
        char yaml[2048];
        snprintf(yaml, sizeof yaml, "%s%s", bench_acld_head, bench_acld_patch[k]);
        hda_config *cfg;
        if (hda_config_load_string(yaml, "bench.yaml", datadir, &cfg))
            bench_acld_fail("config");
        enum { REPS = 7 };
        double t[REPS], eta = 0;
        for (int r = 0; r < REPS; r++)
            t[r] = bench_acld_once(cfg, &set, &eta);
        med[k] = bench_median(t, REPS);
        printf("%10s %12.2f %10.2f %10.4g\n", name[k], 1e3 * med[k], med[k] / med[0], eta);
        hda_config_free(cfg);
    }
    hda_plugins_unload(&set);
}
