/* hda's benchmark: assembly plus the four lowest bending modes against mesh
 * size, and a 2000-point FRF, as medians of repeated runs; then the plugins'
 * parts.  Prints figures and growth ratios, asserts nothing. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include "hda/hda.h"
#include "bench.h"

static const hda_beam cantilever = {0.2868, 0.040, 0.002, 70e9, 2700, 1e-4,
                                    {HDA_BC_CLAMPED, HDA_BC_FREE}, HDA_CLAMP_BASE};

static double exact_f1(void)
{
    const hda_beam *b = &cantilever;
    const double bl = 1.875104069, EI = b->youngs_modulus * b->width * pow(b->thickness, 3) / 12;
    return bl * bl / (2 * M_PI * b->length * b->length) * sqrt(EI / (b->density * b->width * b->thickness));
}

/* One run: new model, mesh, assemble, 4 modes; returns seconds. */
static double modes_run(int ne, double *f1)
{
    double t0 = bench_now();
    hda_model *m;
    hda_modes *md;
    if (hda_model_new(&cantilever, 293.15, &m) || hda_model_mesh(m, ne) || hda_model_assemble(m) ||
        hda_modes_solve(m, 100.0, 4, &md)) {
        fprintf(stderr, "bench: %s\n", hda_errmsg());
        exit(3);
    }
    double t = bench_now() - t0;
    *f1 = md->freq_hz[hda_modes_bending(md, 1)];
    hda_modes_free(md);
    hda_model_free(m);
    return t;
}

static void bench_modes(void)
{
    const int sizes[] = {100, 200, 400, 800, 1600, 3200};
    const int ns = sizeof sizes / sizeof *sizes;
    double med[6];
    printf("assembly + 4 lowest bending modes (cantilever, w/theta/u_b per node)\n");
    printf("%8s %8s %12s %8s %14s\n", "elements", "DOFs", "median [ms]", "ratio", "f1 error");
    for (int k = 0; k < ns; k++) {
        const int reps = sizes[k] <= 400 ? 51 : 11;
        double t[51], f1 = 0;
        for (int r = 0; r < reps; r++)
            t[r] = modes_run(sizes[k], &f1);
        med[k] = bench_median(t, reps);
        char ratio[16] = "";
        if (k)
            snprintf(ratio, sizeof ratio, "%.2f", med[k] / med[k - 1]);
        printf("%8d %8d %12.3f %8s %14.2e\n", sizes[k], 3 * sizes[k], 1e3 * med[k], ratio,
               (f1 - exact_f1()) / exact_f1());
    }
    printf("mean growth per doubling 100 -> 3200: %.2fx (target <= 2.1x)\n",
           pow(med[ns - 1] / med[0], 1.0 / (ns - 1)));
}

static void bench_frf(void)
{
    const int nf = 2000, reps = 15;
    hda_model *m;
    if (hda_model_new(&cantilever, 293.15, &m) || hda_model_mesh(m, 100) || hda_model_assemble(m)) {
        fprintf(stderr, "bench: %s\n", hda_errmsg());
        exit(3);
    }
    double *f = malloc(nf * sizeof *f), t[15];
    double complex *H = malloc(nf * sizeof *H);
    for (int k = 0; k < nf; k++)
        f[k] = 1.0 * pow(1000.0, (double)k / (nf - 1));
    for (int r = 0; r < reps; r++) {
        double t0 = bench_now();
        if (hda_frf_point(m, 0, 0.02 * 0.2868, 0.2868, nf, f, H)) {
            fprintf(stderr, "bench: %s\n", hda_errmsg());
            exit(3);
        }
        t[r] = bench_now() - t0;
    }
    double med = bench_median(t, reps);
    printf("\n2000-point FRF, N = 100 (%d DOFs, half-bandwidth %d), complex symmetric LDL^T:\n"
           "  median %.2f ms (%.1f us a frequency; target <= 50 ms)\n", m->ndof, m->kd, 1e3 * med,
           1e6 * med / nf);
    free(f);
    free(H);
    hda_model_free(m);
}

void bench_paths(char *plugins, char *data, size_t len)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    const char *env_data = getenv("HDA_DATADIR");
    snprintf(plugins, len, "%s/lib/hda/plugins", build);
    if (env_data)
        snprintf(data, len, "%s", env_data);
    else
        snprintf(data, len, "%s/share/hda", build);
}

int bench_load(const char *file, struct hda_plugins *plugins, struct hda_config **cfg,
               char *data, size_t len)
{
    char dir[1024];
    bench_paths(dir, data, len < sizeof dir ? len : sizeof dir);
    if (hda_plugins_load_dirs(plugins, dir) || hda_config_load(file, data, cfg)) {
        fprintf(stderr, "bench: %s\n", hda_errmsg());
        hda_plugins_unload(plugins);
        return -1;
    }
    return 0;
}

int main(void)
{
    hda_set_verbosity(-1); /* the 1600/3200-element meshes warn about round-off */
    hda_malloc_retain();   /* as the hda CLI runs */
    bench_modes();
    bench_frf();
    if (bench_cld)
        bench_cld();
    if (bench_piezo)
        bench_piezo();
    if (bench_design)
        bench_design();
    if (bench_sweep)
        bench_sweep();
    if (bench_acld)
        bench_acld();
    return 0;
}
