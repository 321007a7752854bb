/* The piezo-ad part of hda's benchmark: a 2000-point closed-loop FRF with two
 * PPF controllers at N = 100, by the core's banded Woodbury solve and by the
 * plugin's reduced modal model (with its error against the full solve), and
 * one PPF tuning; medians of repeated runs. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "hda/hda.h"
#include "bench.h"

/* The plugin's own functions, compiled in as the unit tests do. */
#include "../plugins/active/check.c"
#include "../plugins/active/control.c"
#include "../plugins/active/dense.c"
#include "../plugins/active/element.c"
#include "../plugins/active/parse.c"
#include "../plugins/piezo-ad/parse.c"
#include "../plugins/active/report.c"
#include "../plugins/active/rom.c"
#include "../plugins/active/statespace.c"

const hda_host *pz_host;

/* The paper cantilever at 100 elements with AD patches at the Table 9
 * spans for modes 1 and 2. */
static const char *two_loops =
    "hda: 1\n"
    "name: bench piezo\n"
    "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"
    "       boundary: clamped-free}\n"
    "mesh: {elements: 100}\n"
    "analysis: {modes: 4, force_at: 0.02, response_at: 1.0, band: [1 Hz, 1000 Hz]}\n"
    "patches:\n"
    "  - method: piezo-ad\n"
    "    span: [0.06, 0.26]\n"
    "    transducer: P-876.A12\n"
    "    controller: {law: ppf, mode: 1, %s}\n"
    "  - method: piezo-ad\n"
    "    span: [0.38, 0.58]\n"
    "    transducer: P-876.A12\n"
    "    controller: {law: ppf, mode: 2, cutoff: 133.1 Hz, gain: 4, damping: 0.25}\n";

static hda_model *bench_model(const hda_plugins *set, const char *datadir, const char *ctrl1,
                              hda_config **cfg)
{
    char yaml[2048];
    snprintf(yaml, sizeof yaml, two_loops, ctrl1);
    hda_model *m;
    if (hda_config_load_string(yaml, "bench-piezo.yaml", datadir, cfg) ||
        hda_model_from_config(*cfg, set, &m)) {
        fprintf(stderr, "bench: %s\n", hda_errmsg());
        exit(3);
    }
    return m;
}

static void check_all(hda_model *m)
{
    for (int p = 0; p < m->npatch; p++)
        if (m->patch[p].method->patch_check(m->patch[p].method_state, &m->patch[p], m)) {
            fprintf(stderr, "bench: %s\n", hda_errmsg());
            exit(3);
        }
}

void bench_piezo(void)
{
    char dir[512], file[1024], datadir[512];
    bench_paths(dir, datadir, sizeof dir);
    snprintf(file, sizeof file, "%s/piezo-ad.so", dir);
    hda_plugins set = {0};
    if (hda_plugins_load_file(&set, file)) {
        fprintf(stderr, "bench: %s\n", hda_errmsg());
        return;
    }
    pz_host = hda_host_services();
    const hda_method *self = hda_plugins_find(&set, "piezo-ad");

    /* ---- Closed-loop FRF, two controllers ---- */
    hda_config *cfg;
    hda_model *m = bench_model(&set, datadir, "cutoff: 23.8 Hz, gain: 4, damping: 0.3", &cfg);
    check_all(m);
    enum { NF = 2000, REPS = 11 };
    double *f = malloc(NF * sizeof *f), t_full[REPS], t_build[REPS], t_eval[REPS];
    double complex *H = malloc(NF * sizeof *H), *Hr = malloc(NF * sizeof *Hr);
    for (int k = 0; k < NF; k++)
        f[k] = pow(1000.0, (double)k / (NF - 1));
    const double L = m->beam.length;
    for (int r = 0; r < REPS; r++) {
        double t0 = bench_now();
        if (hda_frf_point(m, 1, 0.02 * L, L, NF, f, H)) {
            fprintf(stderr, "bench: %s\n", hda_errmsg());
            exit(3);
        }
        t_full[r] = bench_now() - t0;
    }
    pz_ctx *c = NULL;
    for (int r = 0; r < REPS; r++) {
        double t0 = bench_now();
        if (pz_ctx_new(m, self, &c)) {
            fprintf(stderr, "bench: %s\n", hda_errmsg());
            exit(3);
        }
        double t1 = bench_now();
        for (int k = 0; k < NF; k++)
            pz_rom_eval(c->rom, f[k], 1, &Hr[k], NULL, NULL);
        double t2 = bench_now();
        t_build[r] = t1 - t0;
        t_eval[r] = t2 - t1;
        if (r < REPS - 1)
            pz_ctx_free(c);
    }
    double err = 0, hmax = 0, err_abs = 0;
    for (int k = 0; k < NF; k++) {
        err = fmax(err, cabs(Hr[k] - H[k]) / cabs(H[k]));
        err_abs = fmax(err_abs, cabs(Hr[k] - H[k]));
        hmax = fmax(hmax, cabs(H[k]));
    }
    const double full = bench_median(t_full, REPS), rb = bench_median(t_build, REPS),
                 re = bench_median(t_eval, REPS);
    printf("\npiezo-ad: closed-loop 2000-point FRF, two PPF loops, N = 100 (%d DOFs):\n"
           "  banded LDL^T + Woodbury (core): median %.2f ms (%.1f us a frequency)\n"
           "  reduced modal model (%d modes + static correction): build %.2f ms + %.2f ms "
           "= %.2f ms (target <= 60 ms)\n"
           "  reduced against full: max error %.2e of |H| pointwise, %.2e of max |H|\n",
           m->ndof, 1e3 * full, 1e6 * full / NF, c->rom->n, 1e3 * rb, 1e3 * re, 1e3 * (rb + re),
           err, err_abs / hmax);
    pz_ctx_free(c);
    hda_model_free(m);
    hda_config_free(cfg);

    /* ---- One PPF tuning (mode 1, mode 2's loop closed) ---- */
    double t_tune[REPS], t_check[REPS];
    pz_patch *p = NULL;
    for (int r = 0; r < REPS; r++) {
        m = bench_model(&set, datadir, "tune: true", &cfg);
        double t0 = bench_now();
        if (pz_ctx_new(m, self, &c) || set_polarity(c)) {
            fprintf(stderr, "bench: %s\n", hda_errmsg());
            exit(3);
        }
        p = c->p[0];
        double t1 = bench_now();
        if (pz_tune(c, p)) {
            fprintf(stderr, "bench: %s\n", hda_errmsg());
            exit(3);
        }
        t_tune[r] = bench_now() - t1;
        pz_ctx_free(c);
        t0 = bench_now();
        check_all(m);
        t_check[r] = bench_now() - t0;
        p = m->patch[0].state;
        if (r == REPS - 1)
            pz_patch_figures(p, m);
        if (r == REPS - 1)
            printf("\npiezo-ad: one PPF tuning (mode 1 with mode 2's loop closed, N = 100):\n"
                   "  tuned cut-off %.2f Hz, gain %.3g, damping %.3g: eta %.3f (shift %.1f%%, "
                   "bound %.0f%%)\n",
                   p->ctrl.fc, p->ctrl.g, p->ctrl.zeta, p->res.eta,
                   100 * p->res.tune_shift, 100 * p->res.tune_bound);
        hda_model_free(m);
        hda_config_free(cfg);
    }
    printf("  tuning alone: median %.2f ms (target <= 50 ms)\n"
           "  whole patch_check (reduced model, polarity, tuning, stability, full-model eta, "
           "a_max): median %.2f ms\n",
           1e3 * bench_median(t_tune, REPS), 1e3 * bench_median(t_check, REPS));
    free(f);
    free(H);
    free(Hr);
    hda_plugins_unload(&set);
}
