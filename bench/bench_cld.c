/* The CLD part of hda's benchmark: a cantilever carrying one CLD patch, timed
 * for assembly + 4 modes + MSE loss factors and for the complex-eigenvalue
 * loss factors of those modes, against mesh size (medians of repeated runs). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "hda/hda.h"
#include "bench.h"

/* The paper's cantilever with the mode-2 CLD patch of its Table 9. */
static const char *const bench_cld_yaml =
    "hda: 1\n"
    "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082,\n"
    "       boundary: clamped-free}\n"
    "mesh: {elements: %d}\n"
    "patches:\n"
    "  - method: cld\n"
    "    span: [0.38, 0.64]\n"
    "    core: {material: %s, thickness: 0.254 mm}\n"
    "    constraining: {material: Al-6082, thickness: 0.5 mm}\n";

typedef struct cld_times {
    double modes_mse, cplx; /* s */
    int ndof, kd;
    double eta[4];             /* complex-eigenvalue loss factors */
} cld_times;

static void bench_cld_fail(const char *what)
{
    fprintf(stderr, "bench_cld: %s: %s\n", what, hda_errmsg());
    exit(3);
}

/* One run on cfg: the model (plugin parse, mesh, assembly), 4 modes each at
 * its own frequency with its MSE loss factor; then the complex eigenvalue of
 * each.  Frequency-dependent cores iterate inside mode_at_own_frequency. */
static void bench_cld_run(const hda_config *cfg, const hda_plugins *set, int own_frequency,
                          cld_times *out)
{
    double t0 = bench_now();
    hda_model *m;
    if (hda_model_from_config(cfg, set, &m))
        bench_cld_fail("model");
    double f[4], eta_mse[4];
    double *phi = malloc(4 * (size_t)m->ndof * sizeof *phi);
    if (!phi)
        bench_cld_fail("out of memory");
    if (own_frequency) {
        for (int r = 0; r < 4; r++)
            if (hda_mode_at_own_frequency(m, r + 1, r ? 3 * f[r - 1] : 0, &f[r],
                                          phi + (size_t)r * m->ndof))
                bench_cld_fail("modes");
    } else {
        hda_modes *md;
        if (hda_modes_solve(m, 100.0, 4, &md))
            bench_cld_fail("modes");
        for (int r = 0; r < 4; r++) {
            int i = hda_modes_bending(md, r + 1);
            f[r] = md->freq_hz[i];
            for (int k = 0; k < m->ndof; k++)
                phi[(size_t)r * m->ndof + k] = md->phi[(size_t)i * m->ndof + k];
        }
        hda_modes_free(md);
    }
    for (int r = 0; r < 4; r++)
        if (hda_loss_mse(m, f[r], phi + (size_t)r * m->ndof, &eta_mse[r], NULL))
            bench_cld_fail("MSE");
    double t1 = bench_now();
    for (int r = 0; r < 4; r++) {
        double fc;
        if (hda_loss_complex(m, f[r], phi + (size_t)r * m->ndof, &fc, &out->eta[r], NULL))
            bench_cld_fail("complex eigenvalue");
    }
    double t2 = bench_now();
    out->modes_mse = t1 - t0;
    out->cplx = t2 - t1;
    out->ndof = m->ndof;
    out->kd = m->kd;
    free(phi);
    hda_model_free(m);
}

/* Medians over reps runs of the mesh ne with core material core. */
static cld_times bench_cld_case(const hda_plugins *set, const char *datadir, int ne,
                                const char *core, int own_frequency, int reps)
{
    char yaml[1024];
    snprintf(yaml, sizeof yaml, bench_cld_yaml, ne, core);
    hda_config *cfg;
    if (hda_config_load_string(yaml, "bench-cld.yaml", datadir, &cfg))
        bench_cld_fail("config");
    double *a = malloc(2 * (size_t)reps * sizeof *a), *b = a ? a + reps : NULL;
    if (!a)
        bench_cld_fail("out of memory");
    cld_times t = {0, 0, 0, 0, {0, 0, 0, 0}};
    for (int r = 0; r < reps; r++) {
        bench_cld_run(cfg, set, own_frequency, &t);
        a[r] = t.modes_mse;
        b[r] = t.cplx;
    }
    t.modes_mse = bench_median(a, reps);
    t.cplx = bench_median(b, reps);
    free(a);
    hda_config_free(cfg);
    return t;
}

void bench_cld(void);
void bench_cld(void)
{
    char dir[512], file[1024], datadir[512];
    bench_paths(dir, datadir, sizeof dir);
    snprintf(file, sizeof file, "%s/cld.so", dir);
    hda_plugins set = {0};
    if (hda_plugins_load_file(&set, file))
        bench_cld_fail("plugin");

    /* Doublings up to the 1000 elements a config may have. */
    const int sizes[] = {62, 125, 250, 500, 1000};
    const int ns = sizeof sizes / sizeof *sizes;
    cld_times t[5];
    printf("\nCLD: cantilever with one patch (ISD112 0.254 mm / Al 0.5 mm at x/L 0.38-0.64)\n");
    printf("%8s %6s %4s %22s %8s %20s %8s\n", "elements", "DOFs", "kd", "model+4 modes+MSE [ms]",
           "ratio", "complex eta x4 [ms]", "ratio");
    for (int k = 0; k < ns; k++) {
        t[k] = bench_cld_case(&set, datadir, sizes[k], "ISD112", 0, sizes[k] <= 250 ? 31 : 9);
        char r1[16] = "", r2[16] = "";
        if (k) {
            snprintf(r1, sizeof r1, "%.2f", t[k].modes_mse / t[k - 1].modes_mse);
            snprintf(r2, sizeof r2, "%.2f", t[k].cplx / t[k - 1].cplx);
        }
        printf("%8d %6d %4d %22.3f %8s %20.3f %8s\n", sizes[k], t[k].ndof, t[k].kd,
               1e3 * t[k].modes_mse, r1, 1e3 * t[k].cplx, r2);
    }
    cld_times t100 = bench_cld_case(&set, datadir, 100, "ISD112", 0, 31);
    printf("N = 100: %.3f ms (target <= 0.7 ms), complex eta of 4 modes %.3f ms (target <= "
           "5 ms); growth per doubling %d -> %d: %.2fx and %.2fx\n", 1e3 * t100.modes_mse,
           1e3 * t100.cplx, sizes[0], sizes[ns - 1], pow(t[ns - 1].modes_mse / t[0].modes_mse, 1.0 / (ns - 1)),
           pow(t[ns - 1].cplx / t[0].cplx, 1.0 / (ns - 1)));
    printf("  complex eta, modes 1-4: %.4f %.4f %.4f %.4f\n", t100.eta[0], t100.eta[1],
           t100.eta[2], t100.eta[3]);
    /* A frequency-dependent core: every mode iterates to its own frequency. */
    cld_times mc = bench_cld_case(&set, datadir, 100, "ISD112-master", 1, 31);
    printf("N = 100, ISD112 master curve (modes at their own frequencies): %.3f ms, complex "
           "eta x4 %.3f ms\n", 1e3 * mc.modes_mse, 1e3 * mc.cplx);
    hda_plugins_unload(&set);
}

#ifdef BENCH_CLD_MAIN
/* Standalone: cc -DBENCH_CLD_MAIN bench/bench_cld.c ... */
int main(void)
{
    hda_set_verbosity(-1);
    bench_cld();
    return 0;
}
#endif
