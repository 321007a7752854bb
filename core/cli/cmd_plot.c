/* `hda plot` and `--plot DIR`: the receptance of the bare beam, of each patch
 * alone and of all patches together; per mode the strain energy per layer
 * along the beam with the mode shape; the layout drawn to scale. */
#include <getopt.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "measured.h"
#include "plot.h"

#define USAGE                                                                                 \
    "Usage: hda plot [--dir DIR] [--format svg|png|both] [--only LIST] [--modes N]\n"         \
    "                [--points N] [--size WxH] [--measured FILE.csv] [--json] [-o FILE]\n"  \
    "                beam.yaml\n"                                                            \
    "\nWrites into DIR (default: the current directory; created when missing):\n"             \
    "  frf.EXT           receptance |w/F| (m/N, log-log) between analysis.force_at and\n"     \
    "                    response_at: the bare beam, each patch alone, all patches (loops\n"  \
    "                    closed)\n"                                                           \
    "  energy-modeR.EXT  mode R: strain-energy density per layer along the beam, with the\n"  \
    "                    mode shape (and the bare beam's) on the right-hand axis\n"           \
    "  layout.EXT        the beam to scale with each patch on its face, labelled\n"           \
    "  temperature.EXT   with analysis.temperature a range [low, high]: each mode's\n"       \
    "                    half-power loss factor against temperature\n"                       \
    "and prints one line per file: its name, what it shows and the number of curves or\n"    \
    "patches drawn.\n"                                                                        \
    "\n  --dir DIR        output directory\n"                                                 \
    "  --format F       svg (default), png or both\n"                                        \
    "  --only LIST      comma-separated subset of frf,energy,layout,temperature\n"           \
    "  --modes N        modes of the energy plots (default analysis.modes)\n"                \
    "  --points N       frequency points of the FRF grid (default 600), refined at each\n"   \
    "                   resonance\n"                                                         \
    "  --size WxH       pixels (points in SVG), default 960x600\n"                           \
    "  --measured FILE.csv  a measured FRF drawn as dots on frf.EXT (the columns of hda\n"   \
    "                   frf --measured)\n"                                                   \
    "  --json           list the files as {\"plots\": [{\"file\", \"kind\", \"curves\" or\n"    \
    "                   \"patches\"}]}\n"                                                  \
    "  -o FILE          write that listing to FILE\n"

enum { WANT_FRF = 1, WANT_ENERGY = 2, WANT_LAYOUT = 4, WANT_TEMPERATURE = 8, WANT_ALL = 15 };

typedef struct plot_job {
    const char *dir;      /* DIR as the listing names it */
    cli_outdir *out;      /* where the files are drawn until they are complete */
    int svg, png;
    unsigned want;
    int modes;     /* 0: analysis.modes */
    long points;
    int width, height;
    FILE *list;    /* NULL: write silently */
    int json;
    int listed;    /* files listed so far (JSON commas) */
    int step, steps; /* the progress bar: models computed of all */
    const char *measured_file;  /* --measured FILE.csv, or NULL */
    const cli_measured *measured; /* its samples, drawn on frf.EXT */
    cli_plot_sink sink; /* not NULL: every plot goes to it as SVG, no file */
    void *sink_ctx;
} plot_job;

/* One more model of the job computed, on the progress bar. */
static void plot_step(plot_job *j)
{
    hda_progress("plot", ++j->step, j->steps);
}

/* ---- Option parsing ------------------------------------------------------ */

static int plot_opt(hda_cli *cli, int opt, const char *arg, void *data)
{
    plot_job *j = data;
    char *end;
    switch (opt) {
    case 'd':
        j->dir = arg;
        return 0;
    case 'f':
        if (!strcmp(arg, "svg"))
            j->svg = 1, j->png = 0;
        else if (!strcmp(arg, "png"))
            j->svg = 0, j->png = 1;
        else if (!strcmp(arg, "both"))
            j->svg = j->png = 1;
        else {
            fprintf(stderr, "hda plot: --format expects svg, png or both, got '%s'\n", arg);
            return -1;
        }
        return 0;
    case 'O': {
        j->want = 0;
        const char *p = arg;
        while (*p) {
            size_t n = strcspn(p, ",");
            if (n == 3 && !strncmp(p, "frf", 3))
                j->want |= WANT_FRF;
            else if (n == 6 && !strncmp(p, "energy", 6))
                j->want |= WANT_ENERGY;
            else if (n == 6 && !strncmp(p, "layout", 6))
                j->want |= WANT_LAYOUT;
            else if (n == 11 && !strncmp(p, "temperature", 11))
                j->want |= WANT_TEMPERATURE;
            else {
                fprintf(stderr, "hda plot: --only expects a comma-separated list of frf, "
                        "energy, layout and temperature, got '%s'\n", arg);
                return -1;
            }
            p += n + (p[n] == ',');
        }
        if (!j->want) {
            fprintf(stderr, "hda plot: --only needs at least one of frf, energy, layout, "
                    "temperature\n");
            return -1;
        }
        return 0;
    }
    case 'n': {
        long v;
        if (cli_int_option("plot", "--modes", arg, 1, HDA_MAX_MODES, &v))
            return -1;
        j->modes = (int)v;
        return 0;
    }
    case 'p':
        return cli_int_option("plot", "--points", arg, 10, CLI_MAX_CURVE_POINTS, &j->points);
    case 'M':
        j->measured_file = arg;
        return 0;
    case 's': {
        long w = strtol(arg, &end, 10), h = 0;
        if (*end == 'x')
            h = strtol(end + 1, &end, 10);
        if (*end || w < 200 || h < 150 || w > 10000 || h > 10000) {
            fprintf(stderr, "hda plot: --size expects WIDTHxHEIGHT from 200x150 to "
                    "10000x10000, got '%s'\n", arg);
            return -1;
        }
        j->width = (int)w;
        j->height = (int)h;
        return 0;
    }
    }
    return -1;
}

/* ---- Files --------------------------------------------------------------- */

/* Lists one written file: a text line, or a member of the JSON array. */
static void list_file(plot_job *j, const char *file, const char *kind, const char *noun,
                      int n, const char *const *labels)
{
    if (!j->list)
        return;
    if (j->json) {
        fputs(j->listed ? ",\n  " : "\n  ", j->list);
        fputs("{\"file\": ", j->list);
        hda_json_string(j->list, file);
        fprintf(j->list, ", \"kind\": \"%s\", \"%s\": [", kind, noun);
        for (int i = 0; i < n; i++) {
            fputs(i ? ", " : "", j->list);
            hda_json_string(j->list, labels[i]);
        }
        fputs("]}", j->list);
    } else {
        fprintf(j->list, "%s: %s, %d %s%s", file, kind, n,
                n == 1 ? (strcmp(noun, "patches") ? "curve" : "patch") : noun, n ? ": " : "");
        for (int i = 0; i < n; i++)
            fprintf(j->list, "%s%s", i ? "; " : "", labels[i]);
        fputc('\n', j->list);
    }
    j->listed++;
}

/* The file stem.EXT of format f (0 SVG, 1 PNG): returns the path to draw
 * it to (NULL after an error) and puts the name it is listed by,
 * DIR/stem.EXT, into listed. */
static const char *plot_file(plot_job *j, const char *stem, int f, char *listed, size_t len)
{
    char name[256];
    snprintf(name, sizeof name, "%s.%s", stem, f == 0 ? "svg" : "png");
    snprintf(listed, len, "%s/%s", j->dir, name);
    return cli_outdir_file(j->out, name);
}

/* Draws the line plot p or else the layout l as an SVG document in memory
 * and hands it to the job's sink. */
static int emit_svg(plot_job *j, const char *stem, const plot_line *p, const plot_layout *l)
{
    char *svg = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&svg, &len);
    if (!mem)
        return hda_error(HDA_ENOMEM, "out of memory drawing %s", stem);
    int rc = p ? plot_line_svg(p, mem, j->width, j->height)
               : plot_layout_svg(l, mem, j->width, j->height);
    if (fclose(mem) && !rc)
        rc = hda_error(HDA_ENOMEM, "out of memory drawing %s", stem);
    if (!rc)
        rc = j->sink(j->sink_ctx, stem, svg, len);
    free(svg);
    return rc;
}

/* Writes a line plot in each chosen format as DIR/stem.EXT and lists it. */
static int emit_line(plot_job *j, const char *stem, const char *kind, const plot_line *p)
{
    if (j->sink)
        return emit_svg(j, stem, p, NULL);
    const char *labels[PLOT_MAX_CURVES];
    for (int c = 0; c < p->ncurve; c++)
        labels[c] = p->curve[c].label;
    for (int f = 0; f < 2; f++) {
        if (!(f == 0 ? j->svg : j->png))
            continue;
        char file[1200];
        const char *draw = plot_file(j, stem, f, file, sizeof file);
        int rc = draw ? plot_line_write(p, draw, j->width, j->height) : hda_errstatus();
        if (rc)
            return cli_outdir_error(j->out, rc);
        list_file(j, file, kind, "curves", p->ncurve, labels);
    }
    return HDA_OK;
}

/* ---- Models -------------------------------------------------------------- */

/* The mode a patch damps, where the layout says it: its `target:`, else an
 * active patch's `controller.mode`; 0 when neither is given. */
static int patch_target(const hda_patch_cfg *pc)
{
    if (pc->target > 0)
        return pc->target;
    const char *s = hda_node_scalar(hda_node_get(hda_node_get(pc->node, "controller"), "mode"));
    long mode = s ? strtol(s, NULL, 10) : 0;
    return mode > 0 && mode < 1000 ? (int)mode : 0;
}

/* A patch's description for legends: "patch 2 (cld, mode 2, 109.0-183.6 mm)",
 * the mode where the layout names the patch's target. */
static void patch_name(const hda_config *cfg, int p, char *buf, size_t len)
{
    const hda_patch_cfg *pc = &cfg->patch[p];
    const double L = 1e3 * cfg->beam.length;
    char target[24] = "";
    const int mode = patch_target(pc);
    if (mode > 0)
        snprintf(target, sizeof target, "mode %d, ", mode);
    snprintf(buf, len, "patch %d (%s, %s%.1f\u2013%.1f mm)", p + 1, pc->method, target,
             pc->span[0] * L, pc->span[1] * L);
}

/* The bending modes of m up to the top of the band (at most 60), for the
 * refinement at each resonance: starts from analysis.modes and doubles the
 * count until the highest mode found lies above the band.  The caller frees
 * *out. */
static int modes_in_band(const hda_config *cfg, const hda_model *m, hda_modes **out)
{
    const double lo = cfg->analysis.band[0], hi = cfg->analysis.band[1];
    for (int n = cfg->analysis.modes + 2;; n *= 2) {
        if (n > 60)
            n = 60;
        int rc = hda_modes_solve(m, sqrt(lo * hi), n, out);
        if (rc || n == 60 || (*out)->n == 0 || (*out)->freq_hz[(*out)->n - 1] > hi)
            return rc;
        hda_modes_free(*out);
        *out = NULL;
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The receptance of model m over the band: a logarithmic grid of points
 * frequencies plus a cluster at each resonance, so that a lightly damped
 * peak is drawn at its height rather than wherever the grid happens to fall.
 * On success *f and *mag (caller frees both) hold *n values. */
static int frf_curve(const hda_config *cfg, const hda_model *m, long points, double **f,
                     double **mag, int *n)
{
    static const double around[] = {0,     1e-4,  -1e-4, 3e-4,  -3e-4, 1e-3,  -1e-3,
                                    3e-3,  -3e-3, 1e-2,  -1e-2, 3e-2,  -3e-2};
    const int na = (int)(sizeof around / sizeof *around);
    const double lo = cfg->analysis.band[0], hi = cfg->analysis.band[1];
    *f = *mag = NULL;
    hda_modes *md = NULL;
    int rc = modes_in_band(cfg, m, &md);
    if (rc)
        return rc;
    const int cap = (int)points + na * md->n;
    double *fr = malloc((size_t)cap * sizeof *fr);
    double complex *H = malloc((size_t)cap * sizeof *H);
    double *out = malloc((size_t)cap * sizeof *out);
    if (!fr || !H || !out) {
        rc = hda_error(HDA_ENOMEM, "out of memory computing a receptance");
        goto done;
    }
    int k = 0;
    for (long i = 0; i < points; i++)
        fr[k++] = lo * pow(hi / lo, (double)i / (double)(points - 1));
    for (int r = 0; r < md->n; r++) {
        if (md->kind[r] != HDA_MODE_BENDING)
            continue;
        for (int a = 0; a < na; a++) {
            double v = md->freq_hz[r] * (1 + around[a]);
            if (v > lo && v < hi)
                fr[k++] = v;
        }
    }
    qsort(fr, (size_t)k, sizeof *fr, cmp_double);
    int u = 0;
    for (int i = 0; i < k; i++)
        if (u == 0 || fr[i] > fr[u - 1])
            fr[u++] = fr[i];
    const double L = cfg->beam.length;
    if ((rc = hda_frf_point(m, 1, cfg->analysis.force_at * L, cfg->analysis.response_at * L, u,
                            fr, H)))
        goto done;
    double peak = 0;
    for (int i = 0; i < u; i++) {
        out[i] = cabs(H[i]);
        if (!isfinite(out[i])) {
            rc = hda_error(HDA_ENUMERIC, "the receptance is not finite at %g Hz", fr[i]);
            goto done;
        }
        peak = fmax(peak, out[i]);
    }
    /* A log axis cannot show a receptance that is zero throughout. */
    if (!(peak > 0)) {
        rc = hda_error(HDA_EINPUT, "the receptance from x/L %g to x/L %g is zero at every "
                       "frequency (a point held by a support?); move analysis.force_at or "
                       "analysis.response_at", cfg->analysis.force_at, cfg->analysis.response_at);
        goto done;
    }
    *f = fr;
    *mag = out;
    *n = u;
    fr = out = NULL;
done:
    free(fr);
    free(H);
    free(out);
    hda_modes_free(md);
    return rc;
}

/* frf.EXT: bare beam, each patch alone (when there are several), all
 * patches with their loops closed. */
static int plot_frf(hda_cli *cli, const hda_config *cfg, plot_job *j)
{
    const int np = cfg->npatch;
    const int nvar = 1 + (np > 1 ? np : 0) + (np > 0);
    if (nvar + (j->measured != NULL) > PLOT_MAX_CURVES)
        return hda_error(HDA_EINPUT, "an FRF plot shows at most %d patches one by one; this "
                         "config has %d", PLOT_MAX_CURVES - 2, np);
    plot_line *p = calloc(1, sizeof *p);
    double *f[PLOT_MAX_CURVES] = {0}, *mag[PLOT_MAX_CURVES] = {0};
    if (!p)
        return hda_error(HDA_ENOMEM, "out of memory plotting");
    int rc = HDA_OK, any_loop = 0;
    for (int v = 0; v < nvar && !rc; v++) {
        /* Variant 0 is the bare beam, the last one every patch, the ones
         * between a single patch each. */
        unsigned char keep[PLOT_MAX_CURVES] = {0};
        if (v > 0 && v < nvar - 1)
            keep[v - 1] = 1;
        hda_model *m = NULL;
        int n = 0;
        plot_curve *c = &p->curve[v];
        rc = hda_model_from_config_subset(cfg, &cli->plugins, v == nvar - 1 ? NULL : keep, 1, &m);
        if (rc == HDA_ENUMERIC && v > 0 && v < nvar - 1) {
            /* A patch whose loop is unstable without the others has no
             * curve of its own; the legend says why and the rest is drawn. */
            char name[96];
            patch_name(cfg, v - 1, name, sizeof name);
            snprintf(c->label, sizeof c->label, "%.60s alone: unstable, not drawn", name);
            hda_warn("plot: %s alone is not drawn: %s", name, hda_errmsg());
            c->color = (v - 1) % PLOT_NCOLOR_CYCLE;
            hda_error_clear();
            rc = HDA_OK;
            plot_step(j);
            continue;
        }
        if (rc || (rc = frf_curve(cfg, m, j->points, &f[v], &mag[v], &n))) {
            hda_model_free(m);
            break;
        }
        c->x = f[v];
        c->y = mag[v];
        c->n = n;
        if (v == 0) {
            snprintf(c->label, sizeof c->label, "bare beam");
            c->color = PLOT_GREY;
            c->dashed = 1;
        } else if (v == nvar - 1) {
            if (np == 1)
                patch_name(cfg, 0, c->label, sizeof c->label);
            else
                snprintf(c->label, sizeof c->label, "all patches");
            if (m->nloop)
                strncat(c->label, np == 1 ? ", loop closed" : ", loops closed",
                        sizeof c->label - strlen(c->label) - 1);
            c->color = np > 1 ? PLOT_BLACK : PLOT_BLUE;
            any_loop |= m->nloop > 0;
        } else {
            char name[96];
            patch_name(cfg, v - 1, name, sizeof name);
            snprintf(c->label, sizeof c->label, "%.70s alone%s", name,
                     m->nloop ? ", loop closed" : "");
            c->color = (v - 1) % PLOT_NCOLOR_CYCLE;
        }
        hda_model_free(m);
        plot_step(j);
    }
    if (!rc) {
        p->ncurve = nvar;
        if (j->measured) {
            /* Dots, not a line: the samples as measured, noise and all. */
            plot_curve *c = &p->curve[p->ncurve++];
            const char *base = strrchr(hda_table_file(j->measured->table), '/');
            c->x = j->measured->f;
            c->y = j->measured->mag;
            c->n = j->measured->n;
            c->color = PLOT_VERMILLION;
            c->markers = PLOT_MARKERS_ONLY;
            snprintf(c->label, sizeof c->label, "measured (%.60s)",
                     base ? base + 1 : hda_table_file(j->measured->table));
        }
        const double L = cfg->beam.length;
        snprintf(p->title, sizeof p->title, "Receptance w(%.1f mm) / F(%.1f mm)%s",
                 1e3 * cfg->analysis.response_at * L, 1e3 * cfg->analysis.force_at * L,
                 any_loop ? ", loops closed" : "");
        snprintf(p->x.label, sizeof p->x.label, "frequency [Hz]");
        p->x.log = 1;
        p->x.lo = cfg->analysis.band[0];
        p->x.hi = cfg->analysis.band[1];
        snprintf(p->y.label, sizeof p->y.label, "receptance |w/F| [m/N]");
        p->y.log = 1;
        rc = emit_line(j, "frf", "frf", p);
    }
    for (int v = 0; v < nvar; v++) {
        free(f[v]);
        free(mag[v]);
    }
    free(p);
    return rc;
}

/* Samples w(x) of vector u at n points spread over the beam into w, with x
 * in mm into xs (either may be shared between calls on equal beams). */
static int sample_shape(const hda_model *m, const double *u, int n, double *xs, double *w)
{
    double *r = malloc((size_t)m->ndof * sizeof *r);
    if (!r)
        return hda_error(HDA_ENOMEM, "out of memory sampling a mode shape");
    for (int i = 0; i < n; i++) {
        const double x = m->beam.length * i / (n - 1);
        hda_model_point_output(m, x, r);
        double s = 0;
        for (int k = 0; k < m->ndof; k++)
            s += r[k] * u[k];
        xs[i] = 1e3 * x;
        w[i] = s;
    }
    free(r);
    return HDA_OK;
}

/* Scales w to a largest magnitude of one, with the sign that makes its dot
 * product with ref positive (ref NULL: the largest value positive). */
static void normalise_shape(double *w, int n, const double *ref)
{
    double big = 0, dot = 0;
    int at = 0;
    for (int i = 0; i < n; i++) {
        if (fabs(w[i]) > big) {
            big = fabs(w[i]);
            at = i;
        }
        if (ref)
            dot += w[i] * ref[i];
    }
    if (!(big > 0))
        return;
    double s = (ref ? dot < 0 : w[at] < 0) ? -1 / big : 1 / big;
    for (int i = 0; i < n; i++)
        w[i] *= s;
}

/* Whether layer l has an element matrix on element e. */
static int layer_on(const hda_model *m, int l, int e)
{
    for (int t = 0; t < m->nterm; t++) {
        if (m->term[t].layer != l)
            continue;
        for (int k = 0; k < m->term[t].nrec; k++)
            if (m->term[t].rec[k].element == e)
                return 1;
    }
    return 0;
}

/* The first of the staircases 0..k-1 (each n values of ys) that lies within
 * tol of staircase k wherever either is drawn, or -1. */
static int same_as_earlier(const double *ys, int n, int k, double tol)
{
    const double *b = ys + (size_t)k * n;
    for (int j = 0; j < k; j++) {
        const double *a = ys + (size_t)j * n;
        int equal = 1;
        for (int i = 0; i < n && equal; i++)
            if (isnan(a[i]) != isnan(b[i]) || (!isnan(a[i]) && fabs(a[i] - b[i]) > tol))
                equal = 0;
        if (equal)
            return j;
    }
    return -1;
}

#define SHAPE_POINTS 401

/* energy-modeR.EXT for r = 1..modes: per distinct layer name the strain-
 * energy density as a staircase over the elements (absent where the layer
 * is), the mode shape of the patched beam and that of the bare beam. */
static int plot_energy(hda_cli *cli, const hda_config *cfg, plot_job *j)
{
    const int nmodes = j->modes ? j->modes : cfg->analysis.modes;
    hda_model *m = NULL, *bare = NULL;
    hda_modes *bm = NULL;
    int rc;
    if ((rc = hda_model_from_config_subset(cfg, &cli->plugins, NULL, 1, &m)) ||
        (rc = hda_model_bare(cfg, &bare)) ||
        (rc = hda_modes_solve(bare, 100.0, nmodes, &bm))) {
        hda_model_free(m);
        hda_model_free(bare);
        return rc;
    }
    const int ne = m->ne, nl = m->nlayer;
    plot_line *p = calloc(1, sizeof *p);
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    double *U = malloc((size_t)ne * nl * sizeof *U);
    double *sx = malloc(2 * (size_t)ne * sizeof *sx);
    double *sy = malloc(2 * (size_t)ne * nl * sizeof *sy);
    double *xs = malloc(SHAPE_POINTS * sizeof *xs), *w = malloc(SHAPE_POINTS * sizeof *w);
    double *wb = malloc(SHAPE_POINTS * sizeof *wb);
    const char **names = malloc((size_t)nl * sizeof *names);
    int *name_of = malloc((size_t)nl * sizeof *name_of);
    if (!p || !phi || !U || !sx || !sy || !xs || !w || !wb || !names || !name_of)
        rc = hda_error(HDA_ENOMEM, "out of memory plotting energies");
    int nn = 0;
    for (int l = 0; !rc && l < nl; l++) {
        int k = 0;
        while (k < nn && strcmp(names[k], m->layer[l].name))
            k++;
        if (k == nn)
            names[nn++] = m->layer[l].name;
        name_of[l] = k;
    }
    if (!rc && nn + 2 > PLOT_MAX_CURVES)
        rc = hda_error(HDA_EINPUT, "an energy plot shows at most %d layers; this model has %d",
                       PLOT_MAX_CURVES - 2, nn);
    for (int e = 0; !rc && e < ne; e++) {
        sx[2 * e] = 1e3 * m->x[e];
        sx[2 * e + 1] = 1e3 * m->x[e + 1];
    }
    for (int r = 1; !rc && r <= nmodes; r++) {
        const int ib = hda_modes_bending(bm, r);
        if (ib < 0) {
            rc = hda_error(HDA_ENUMERIC, "the bare beam has no bending mode %d", r);
            break;
        }
        double f;
        if ((rc = hda_mode_at_own_frequency(m, r, bm->freq_hz[ib], &f, phi)) ||
            (rc = hda_energy_elements(m, f, phi, U)))
            break;
        double total = 0;
        for (int i = 0; i < ne * nl; i++)
            total += U[i];
        if (!(total > 0)) {
            rc = hda_error(HDA_ENUMERIC, "mode %d has no strain energy", r);
            break;
        }
        /* Density in % of the mode's strain energy per mm, per layer name. */
        for (int i = 0; i < 2 * ne * nn; i++)
            sy[i] = NAN;
        for (int e = 0; e < ne; e++) {
            const double le = 1e3 * (m->x[e + 1] - m->x[e]);
            for (int l = 0; l < nl; l++) {
                if (!layer_on(m, l, e))
                    continue;
                double *y = &sy[(size_t)name_of[l] * 2 * ne + 2 * e];
                const double d = 100 * U[e * nl + l] / total / le;
                y[0] = y[1] = (isnan(y[0]) ? 0 : y[0]) + d;
            }
        }
        if ((rc = sample_shape(bare, bm->phi + (size_t)ib * bm->ndof, SHAPE_POINTS, xs, wb)) ||
            (rc = sample_shape(m, phi, SHAPE_POINTS, xs, w)))
            break;
        normalise_shape(wb, SHAPE_POINTS, NULL);
        normalise_shape(w, SHAPE_POINTS, wb);

        /* The density axis starts at zero: it is a share, never negative. */
        double ymax = 0;
        for (int i = 0; i < 2 * ne * nn; i++)
            if (isfinite(sy[i]))
                ymax = fmax(ymax, sy[i]);
        memset(p, 0, sizeof *p);
        for (int k = 0; k < nn; k++) {
            plot_curve *c = &p->curve[p->ncurve++];
            c->x = sx;
            c->y = &sy[(size_t)k * 2 * ne];
            c->n = 2 * ne;
            snprintf(c->label, sizeof c->label, "energy: %s", names[k]);
            c->color = k % PLOT_NCOLOR_CYCLE;
            /* Layers with nearly equal energies (a collocated actuator and
             * sensor) would hide one another: closer than about a pixel,
             * the later one is dashed and says so. */
            const int same = same_as_earlier(sy, 2 * ne, k, 3e-3 * ymax);
            if (same >= 0) {
                c->dashed = 1;
                snprintf(c->label, sizeof c->label, "energy: %.40s (\u2248 %.40s)", names[k],
                         names[same]);
            }
        }
        plot_curve *c = &p->curve[p->ncurve++];
        *c = (plot_curve){.x = xs, .y = w, .n = SHAPE_POINTS, .color = PLOT_BLACK, .right = 1};
        snprintf(c->label, sizeof c->label, "mode shape%s (right axis)",
                 cfg->npatch ? ", with patches" : "");
        if (cfg->npatch) {
            c = &p->curve[p->ncurve++];
            *c = (plot_curve){.x = xs, .y = wb, .n = SHAPE_POINTS, .color = PLOT_GREY,
                              .dashed = 1, .right = 1};
            snprintf(c->label, sizeof c->label, "mode shape, bare beam (right axis)");
        }
        for (int q = 0; q < m->npatch && p->nband < PLOT_MAX_BANDS; q++)
            p->band[p->nband++] = (plot_band){1e3 * m->x[m->patch[q].e0],
                                              1e3 * m->x[m->patch[q].e1]};
        snprintf(p->title, sizeof p->title, "Mode %d, undamped %.2f Hz: strain energy per layer%s", r,
                 f, cfg->npatch ? " (patches shaded)" : "");
        snprintf(p->x.label, sizeof p->x.label, "position along the beam x [mm]");
        p->x.lo = 0;
        p->x.hi = 1e3 * m->beam.length;
        snprintf(p->y.label, sizeof p->y.label, "strain-energy density [%% of the mode per mm]");
        snprintf(p->y2.label, sizeof p->y2.label, "mode shape w / max|w| [\u2013]");
        p->y2.lo = -1.1;
        p->y2.hi = 1.1;
        p->y.lo = 0;
        p->y.hi = ymax > 0 ? 1.08 * ymax : 1;
        char stem[32];
        snprintf(stem, sizeof stem, "energy-mode%d", r);
        rc = emit_line(j, stem, "energy", p);
        if (!rc)
            plot_step(j);
    }
    free(p);
    free(phi);
    free(U);
    free(sx);
    free(sy);
    free(xs);
    free(w);
    free(wb);
    free(names);
    free(name_of);
    hda_modes_free(bm);
    hda_model_free(m);
    hda_model_free(bare);
    return rc;
}

/* The faces a patch covers, as its method tells (patch_faces); the top
 * face when it does not say. */
static int patch_faces(hda_cli *cli, const hda_patch_cfg *pc, int *top, int *bottom)
{
    unsigned faces = 1;
    const hda_method *m = hda_plugins_find(&cli->plugins, pc->method);
    void *state = NULL;
    for (int k = 0; m && k < cli->plugins.n; k++)
        if (cli->plugins.plugin[k].method == m)
            state = cli->plugins.plugin[k].state;
    int rc = HDA_OK;
    if (m && m->size >= offsetof(hda_method, patch_faces) + sizeof m->patch_faces &&
        m->patch_faces)
        rc = m->patch_faces(state, pc->node, &faces);
    *top = (faces & 1u) || !(faces & 2u);
    *bottom = (faces & 2u) != 0;
    return rc;
}

/* layout.EXT: the beam to scale, each patch on its face(s). */
static int plot_layout_file(hda_cli *cli, const hda_config *cfg, plot_job *j)
{
    const int np = cfg->npatch;
    plot_patch *pt = calloc((size_t)np + 1, sizeof *pt);
    const char **labels = calloc((size_t)np + 1, sizeof *labels);
    char (*text)[128] = calloc((size_t)np + 1, sizeof *text);
    if (!pt || !labels || !text) {
        free(pt);
        free(labels);
        free(text);
        return hda_error(HDA_ENOMEM, "out of memory drawing the layout");
    }
    const double L = cfg->beam.length;
    for (int p = 0; p < np; p++) {
        const hda_patch_cfg *pc = &cfg->patch[p];
        pt[p].x0 = pc->span[0] * L;
        pt[p].x1 = pc->span[1] * L;
        int rc = patch_faces(cli, pc, &pt[p].top, &pt[p].bottom);
        if (rc) {
            free(pt);
            free(labels);
            free(text);
            return rc;
        }
        snprintf(pt[p].method, sizeof pt[p].method, "%s", pc->method);
        pt[p].color = PLOT_BLACK;
        for (int k = 0; k < cli->plugins.n; k++)
            if (!strcmp(cli->plugins.plugin[k].method->name, pc->method))
                pt[p].color = plot_method_color(k);
        const int mode = patch_target(pc);
        if (mode > 0)
            snprintf(pt[p].note, sizeof pt[p].note, "mode %d", mode);
        snprintf(text[p], sizeof text[p], "%s%s%s, %.1f\u2013%.1f mm, %s%s", pc->method,
                 mode > 0 ? ", " : "", pt[p].note, 1e3 * pt[p].x0, 1e3 * pt[p].x1,
                 pt[p].top && pt[p].bottom ? "both faces" : pt[p].top ? "top" : "bottom",
                 pt[p].top && pt[p].bottom ? "" : " face");
        labels[p] = text[p];
    }
    plot_layout lay = {.length = L, .bc = {cfg->beam.bc[0], cfg->beam.bc[1]}, .npatch = np,
                       .patch = pt};
    snprintf(lay.title, sizeof lay.title, "%.120s: layout", cfg->name);
    int rc = j->sink ? emit_svg(j, "layout", NULL, &lay) : HDA_OK;
    for (int f = 0; f < 2 && !rc && !j->sink; f++) {
        if (!(f == 0 ? j->svg : j->png))
            continue;
        char file[1200];
        const char *draw = plot_file(j, "layout", f, file, sizeof file);
        rc = draw ? plot_layout_write(&lay, draw, j->width, j->height) : hda_errstatus();
        rc = cli_outdir_error(j->out, rc);
        if (!rc)
            list_file(j, file, "layout", "patches", np, labels);
    }
    free(pt);
    free(labels);
    free(text);
    return rc;
}

/* Whether the job draws the temperature figure: asked for, and the config
 * has a range (--only temperature without one is refused in plot_open). */
static int temperature_wanted(const plot_job *j, const hda_config *cfg)
{
    double t[HDA_MAX_TEMPERATURES];
    return (j->want & WANT_TEMPERATURE) &&
           hda_config_temperatures(cfg, t, HDA_MAX_TEMPERATURES) > 1;
}

/* Each mode's half-power loss factor against temperature over the config's
 * range (loops closed; modes and controllers as at the range's middle). */
static int plot_temperature(hda_cli *cli, const hda_config *cfg, plot_job *j)
{
    hda_analysis_opts ao = hda_analysis_defaults();
    ao.modes = j->modes ? j->modes : cfg->analysis.modes;
    ao.what = HDA_ANALYSIS_HALF_POWER;
    ao.progress = NULL;
    hda_analysis *an = NULL;
    plot_line *p = calloc(1, sizeof *p);
    double x[HDA_MAX_TEMPERATURES], y[PLOT_MAX_CURVES][HDA_MAX_TEMPERATURES];
    int rc = p ? hda_analysis_new(cfg, &cli->plugins, &ao, &an)
               : hda_error(HDA_ENOMEM, "out of memory plotting");
    if (!rc)
        rc = hda_analysis_run(an);
    for (int r = 1; !rc && r <= ao.modes && p->ncurve < PLOT_MAX_CURVES; r++) {
        const double *t;
        const hda_half_power *hp;
        const unsigned char *ok;
        const int n = hda_analysis_over_temperature(an, r, &t, &hp, &ok);
        if (!n) {
            hda_warn("plot: mode %d has no half-power loss factor to draw against temperature",
                     r);
            continue;
        }
        plot_curve *c = &p->curve[p->ncurve];
        for (int k = 0; k < n; k++) {
            x[k] = t[k] - 273.15;
            y[p->ncurve][k] = ok[k] ? hp[k].eta : NAN; /* no peak: a gap in the line */
        }
        c->x = x;
        c->y = y[p->ncurve];
        c->n = n;
        c->markers = 1;
        c->color = p->ncurve % PLOT_NCOLOR_CYCLE;
        snprintf(c->label, sizeof c->label, "mode %d", r);
        p->ncurve++;
    }
    if (!rc && !p->ncurve)
        rc = hda_error(HDA_ENUMERIC, "plot: no mode has a loss factor over the temperature range");
    if (!rc) {
        snprintf(p->title, sizeof p->title, "Half-power loss factor over temperature (modes and "
                 "controllers as at %g \u00B0C)", cfg->analysis.temperature - 273.15);
        snprintf(p->x.label, sizeof p->x.label, "temperature [\u00B0C]");
        snprintf(p->y.label, sizeof p->y.label, "loss factor (half-power)");
        rc = emit_line(j, "temperature", "temperature", p);
    }
    hda_analysis_free(an);
    free(p);
    return rc;
}

/* Every plot the job asks for; returns an hda status. */
static int plot_config(hda_cli *cli, const hda_config *cfg, plot_job *j)
{
    int rc = HDA_OK;
    /* Steps: each FRF variant's model and curve, each mode's energies, the
     * layout drawing. */
    const int np = cfg->npatch;
    j->step = 0;
    j->steps = (j->want & WANT_FRF ? 1 + (np > 1 ? np : 0) + (np > 0) : 0) +
               (j->want & WANT_ENERGY ? (j->modes ? j->modes : cfg->analysis.modes) : 0) +
               (j->want & WANT_LAYOUT ? 1 : 0) + temperature_wanted(j, cfg);
    hda_progress("plot", 0, j->steps);
    if (j->want & WANT_FRF)
        rc = plot_frf(cli, cfg, j);
    if (!rc && (j->want & WANT_ENERGY))
        rc = plot_energy(cli, cfg, j);
    if (!rc && (j->want & WANT_LAYOUT) && !(rc = plot_layout_file(cli, cfg, j)))
        plot_step(j);
    if (!rc && temperature_wanted(j, cfg) && !(rc = plot_temperature(cli, cfg, j)))
        plot_step(j);
    if (rc)
        hda_progress(NULL, 0, 0);
    plot_cleanup();
    return rc;
}

/* Opens DIR for the job's files and refuses, before anything is computed,
 * every file name the job will write that is one of in. */
static int plot_open(plot_job *j, const hda_config *cfg, cli_outdir *d, const cli_inputs *in)
{
    /* --only temperature on one temperature: nothing it could draw. */
    if (j->want == WANT_TEMPERATURE && !temperature_wanted(j, cfg)) {
        hda_node at = hda_node_get(hda_doc_root(cfg->doc), "analysis");
        if (hda_node_present(hda_node_get(at, "temperature")))
            at = hda_node_get(at, "temperature");
        return hda_node_error(at, "plot --only temperature needs analysis.temperature as a "
                              "range [low, high]");
    }
    int rc = cli_outdir_open(d, j->dir);
    const int modes = j->modes ? j->modes : cfg->analysis.modes;
    for (int f = 0; f < 2 && !rc; f++) {
        if (!(f == 0 ? j->svg : j->png))
            continue;
        const char *ext = f == 0 ? "svg" : "png";
        char name[64];
        if (j->want & WANT_FRF) {
            snprintf(name, sizeof name, "frf.%s", ext);
            rc = cli_outdir_refuse(d, name, in);
        }
        for (int r = 1; !rc && (j->want & WANT_ENERGY) && r <= modes; r++) {
            snprintf(name, sizeof name, "energy-mode%d.%s", r, ext);
            rc = cli_outdir_refuse(d, name, in);
        }
        if (!rc && (j->want & WANT_LAYOUT)) {
            snprintf(name, sizeof name, "layout.%s", ext);
            rc = cli_outdir_refuse(d, name, in);
        }
        if (!rc && temperature_wanted(j, cfg)) {
            snprintf(name, sizeof name, "temperature.%s", ext);
            rc = cli_outdir_refuse(d, name, in);
        }
    }
    if (rc)
        cli_outdir_abort(d);
    j->out = d;
    return rc;
}

/* The job of --plot DIR: everything, SVG and PNG. */
static plot_job default_job(const char *dir)
{
    return (plot_job){.dir = dir, .svg = 1, .png = 1, .want = WANT_ALL, .points = 600,
                      .width = 960, .height = 600};
}

int cli_plot_begin(const hda_config *cfg, const char *dir, const cli_inputs *in, cli_outdir *d)
{
    plot_job j = default_job(dir);
    int rc = plot_open(&j, cfg, d, in);
    return rc ? cli_fail(rc) : 0;
}

int cli_plot_all(hda_cli *cli, const hda_config *cfg, cli_outdir *d)
{
    plot_job j = default_job(d->target);
    j.out = d;
    int rc = plot_config(cli, cfg, &j);
    return rc ? cli_fail(rc) : 0;
}

int cli_plot_svg(hda_cli *cli, const hda_config *cfg, cli_plot_sink sink, void *ctx)
{
    plot_job j = default_job(NULL);
    j.sink = sink;
    j.sink_ctx = ctx;
    return plot_config(cli, cfg, &j);
}

int cli_plot_end(int rc, cli_outdir *d, const cli_inputs *in)
{
    if (rc || !d->target) {
        cli_outdir_abort(d);
        return rc;
    }
    rc = cli_outdir_commit(d, in);
    return rc ? cli_fail(rc) : 0;
}

int cmd_plot(hda_cli *cli, int argc, char **argv)
{
    plot_job j = {.dir = ".", .svg = 1, .want = WANT_ALL, .points = 600, .width = 960,
                  .height = 600};
    static const struct option extra[] = {{"dir", required_argument, NULL, 'd'},
                                          {"format", required_argument, NULL, 'f'},
                                          {"only", required_argument, NULL, 'O'},
                                          {"modes", required_argument, NULL, 'n'},
                                          {"points", required_argument, NULL, 'p'},
                                          {"size", required_argument, NULL, 's'},
                                          {"measured", required_argument, NULL, 'M'},
                                          {NULL, 0, NULL, 0}};
    int first = cli_parse_file(cli, argc, argv, USAGE, extra, "", plot_opt, &j);
    if (first < 0)
        return cli->status;
    if (j.measured_file && !(j.want & WANT_FRF)) {
        fprintf(stderr, "hda plot: --measured draws on the FRF plot, which --only leaves "
                "out\n%s", USAGE);
        return HDA_EINPUT;
    }
    cli_inputs in;
    cli_out list;
    int rc = cli_begin_output(cli, argv[first], cli->output, &in, &list);
    if (rc)
        return rc;
    cli_measured meas = {0};
    if (j.measured_file && ((rc = cli_inputs_add(&in, j.measured_file)) ||
                            (cli->output && (rc = cli_inputs_refuse(&in, cli->output,
                                                                    "the listing"))) ||
                            (rc = cli_measured_load(j.measured_file, &meas)))) {
        cli_out_abort(&list);
        cli_inputs_free(&in);
        return cli_fail(rc);
    }
    j.measured = j.measured_file ? &meas : NULL;
    /* Loading the whole model first reports config and plugin errors exactly
     * as the other commands do, before any file is written. */
    hda_config *cfg = NULL;
    hda_model *m = NULL;
    cli_outdir d = {0};
    rc = cli_load_model(cli, argv[first], &cfg, &m);
    hda_model_free(m);
    if (!rc && (rc = plot_open(&j, cfg, &d, &in)))
        rc = cli_fail(rc);
    if (!rc) {
        j.list = list.fp;
        j.json = cli->json;
        if (j.json)
            fputs("{\"plots\": [", list.fp);
        if ((rc = plot_config(cli, cfg, &j)))
            rc = cli_fail(rc);
        if (j.json)
            fputs("]}\n", list.fp);
    }
    /* The files first: the listing names them as they are in DIR. */
    rc = cli_plot_end(rc, &d, &in);
    rc = cli_end_output(rc, &list);
    cli_inputs_free(&in);
    cli_measured_free(&meas);
    hda_config_free(cfg);
    return rc;
}
