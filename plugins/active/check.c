/* What patch_check does for the active patches of an assembled model:
 * polarity from the target mode, controller tuning (App. L) from the highest
 * target to the lowest, gain reduction for saturation (§3.3), the static and
 * dynamic stability of the closed loop, and the figures the report prints. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "active.h"

/* ---- Context: the patches, the reduced model, the modal loop data ------- */

void pz_ctx_free(pz_ctx *c)
{
    if (!c)
        return;
    pz_rom_free(c->rom);
    free(c->p);
    free(c->F);
    free(c->w);
    free(c->ctrl);
    free(c->loop_of);
    free(c);
}

/* How far a rigid mode's modal input or output may rise above round-off,
 * relative to the largest over the elastic modes, before the loop is taken
 * to drive or see it (the Lanczos vectors give about 1e-10). */
#define PZ_RIGID_TOL 1e-6

/* A piezo pair acts on the stretch of its layers between the patch ends:
 * the actuator's end forces and moments cancel over any rigid motion
 * (phi_R^T B = 0) and a rigid motion stretches no sensor (C phi_R = 0), so
 * rigid modes are neither controllable nor observable.  They stay in the
 * open loop as free-body double integrators (lambda = 0 twice), untouched by
 * any gain, and out of the closed-loop model: there their round-off inputs
 * and outputs would couple a Jordan block at lambda = 0, whose eigenvalues
 * move by the square root of the coupling and look unstable at any gain.
 * Checks that this holds; HDA_ENUMERIC names the loop that breaks it. */
static int rigid_decoupled(const pz_ctx *c)
{
    const pz_rom *rom = c->rom;
    const hda_modes *md = rom->modes;
    const int n = rom->n;
    for (int j = 0; j < c->nl; j++) {
        const int lj = c->loop_of[j];
        const double *pB = rom->pB + (size_t)lj * n, *pC = rom->pC + (size_t)lj * n;
        double bmax = 0, cmax = 0, brig = 0, crig = 0;
        for (int k = 0; k < n; k++) {
            if (md->kind[k] == HDA_MODE_RIGID) {
                brig = fmax(brig, fabs(pB[k]));
                crig = fmax(crig, fabs(pC[k]));
            } else {
                bmax = fmax(bmax, fabs(pB[k]));
                cmax = fmax(cmax, fabs(pC[k]));
            }
        }
        if (brig > PZ_RIGID_TOL * bmax || crig > PZ_RIGID_TOL * cmax)
            return pz_host->error(HDA_ENUMERIC, "patch %d (%s): the pair drives or senses "
                                  "a rigid-body mode (%.3g and %.3g of its largest elastic input "
                                  "and output): its loop vectors are not self-equilibrated",
                                  c->p[j]->index + 1, c->p[j]->method, bmax > 0 ? brig / bmax : 0,
                                  cmax > 0 ? crig / cmax : 0);
    }
    return HDA_OK;
}

/* Modal frequencies and damping of the elastic modes (rigid_decoupled says
 * why rigid ones stay out), the inputs and outputs of this plugin's loops,
 * and their static residual, for the state-space model. */
static int modal_data(pz_ctx *c)
{
    const pz_rom *rom = c->rom;
    const hda_model *m = c->m;
    const int nall = rom->n, nl = c->nl;
    int rc = rigid_decoupled(c);
    if (rc)
        return rc;
    c->w = malloc(((size_t)2 * nall + 2 * (size_t)nall * nl + (size_t)nl * nl + 1) *
                  sizeof *c->w);
    if (!c->w)
        return pz_host->error(HDA_ENOMEM, "out of memory for the modal loop data");
    int n = 0;
    for (int k = 0; k < nall; k++)
        n += rom->modes->kind[k] != HDA_MODE_RIGID;
    c->zeta = c->w + n;
    c->b = c->zeta + n;
    c->c = c->b + (size_t)n * nl;
    c->D = c->c + (size_t)n * nl;
    for (int k = 0, e = 0; k < nall; k++) {
        if (rom->modes->kind[k] == HDA_MODE_RIGID)
            continue;
        c->w[e] = sqrt(fmax(rom->w2[k], 0));
        /* The modal loss factor at the mode's own frequency, as an
         * equivalent viscous damping ratio eta / 2. */
        double complex lam = 0;
        const double f = c->w[e] / (2 * M_PI);
        for (int t = 0; t < m->nterm; t++) {
            double complex mod;
            if ((rc = m->term[t].modulus(m->term[t].data, f > 0 ? f : rom->f_ref,
                                         m->temperature, &mod)))
                return rc;
            lam += mod * rom->kt[k + (size_t)t * nall];
        }
        c->zeta[e] = creal(lam) > 0 ? 0.5 * cimag(lam) / creal(lam) : 0;
        for (int j = 0; j < nl; j++) {
            const int lj = c->loop_of[j];
            c->b[e + (size_t)j * n] = rom->pB[k + (size_t)lj * nall];
            c->c[j + (size_t)e * nl] = rom->pC[k + (size_t)lj * nall];
        }
        e++;
    }
    for (int j = 0; j < nl; j++)
        for (int i = 0; i < nl; i++)
            c->D[i + (size_t)j * nl] = rom->RCB[c->loop_of[i] + (size_t)c->loop_of[j] * rom->nl];
    c->modal = (pz_modal){n, nl, c->w, c->zeta, c->b, c->c, c->D, c->ctrl, &c->warm};
    return HDA_OK;
}

/* Frequency (Hz) of bending mode r of the reduced model, 0 if absent. */
static double bending_hz(const pz_rom *rom, int r)
{
    if (r < 1 || r > rom->nbend)
        return 0;
    const double w2 = rom->w2[rom->bend[r]];
    return w2 > 0 ? sqrt(w2) / (2 * M_PI) : 0;
}

/* pz_ctx_new with nb bending modes in the reduced model, or, for nb <= 0,
 * the default: six beyond the highest target or reported mode. */
static int ctx_new_modes(const hda_model *m, const hda_method *self, int nb, pz_ctx **out)
{
    *out = NULL;
    pz_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return pz_host->error(HDA_ENOMEM, "out of memory checking %s patches",
                              self->name);
    c->m = m;
    c->self = self;
    const hda_config *cfg = m->cfg;
    c->x_in = (cfg ? cfg->analysis.force_at : 0.02) * m->beam.length;
    c->x_out = (cfg ? cfg->analysis.response_at : 1.0) * m->beam.length;
    c->band[0] = cfg ? cfg->analysis.band[0] : 1.0;
    c->band[1] = cfg ? cfg->analysis.band[1] : 1000.0;
    if (!(c->band[0] > 0 && c->band[1] > c->band[0])) {
        c->band[0] = 1.0;
        c->band[1] = 1000.0;
    }
    c->p = calloc((size_t)m->npatch + 1, sizeof *c->p);
    c->F = malloc(2 * (size_t)m->ndof * sizeof *c->F);
    c->ctrl = calloc((size_t)m->nloop + 1, sizeof *c->ctrl);
    c->loop_of = calloc((size_t)m->nloop + 1, sizeof *c->loop_of);
    if (!c->p || !c->F || !c->ctrl || !c->loop_of) {
        pz_ctx_free(c);
        return pz_host->error(HDA_ENOMEM, "out of memory checking %s patches",
                              self->name);
    }
    c->r = c->F + m->ndof;
    int maxmode = cfg ? cfg->analysis.modes : 4;
    for (int q = 0; q < m->npatch; q++) {
        if (m->patch[q].method != self && !pz_method_shared(m->patch[q].method))
            continue;
        pz_patch *p = m->patch[q].state;
        if (p->loop < 0 || p->loop >= m->nloop)
            continue;
        p->index = q;
        c->p[c->np++] = p;
        c->ctrl[c->nl] = &p->ctrl;
        c->loop_of[c->nl++] = p->loop;
        if (p->ctrl.mode > maxmode)
            maxmode = p->ctrl.mode;
    }
    pz_host->point_force(m, c->x_in, c->F);
    pz_host->point_force(m, c->x_out, c->r);
    /* Modes beyond the targets and the band keep the reduced response close
     * to the full one; the static correction covers the rest. */
    const double f_ref = sqrt(c->band[0] * c->band[1]);
    if (nb <= 0)
        nb = maxmode + 6;
    if (nb > m->ndof / 3 && m->ndof / 3 >= maxmode)
        nb = m->ndof / 3; /* a coarse mesh has only so many bending modes */
    int rc = pz_rom_new(m, f_ref, nb, c->F, c->r, &c->rom);
    if (!rc)
        rc = modal_data(c);
    if (rc) {
        pz_ctx_free(c);
        return rc;
    }
    for (int k = 1; k <= c->rom->nbend; k++) {
        const double f = bending_hz(c->rom, k);
        if (f >= c->band[0] && f <= c->band[1])
            c->nband++;
    }
    *out = c;
    return HDA_OK;
}

int pz_method_shared(const hda_method *method)
{
    /* The plugins built on this code, whose patches all begin with a
     * pz_patch (plugins/piezo-ad, plugins/acld). */
    static const char *const shared[] = {"piezo-ad", "acld"};
    for (size_t k = 0; method && method->name && k < sizeof shared / sizeof *shared; k++)
        if (!strcmp(method->name, shared[k]))
            return 1;
    return 0;
}

int pz_ctx_new(const hda_model *m, const hda_method *self, pz_ctx **out)
{
    return ctx_new_modes(m, self, 0, out);
}

/* Neighbourhood of bending mode r: between the geometric means with its
 * neighbours (a ratio of the spacing beyond the first and last mode). */
static void neighbourhood(const pz_ctx *c, int r, double *lo, double *hi)
{
    const double f = bending_hz(c->rom, r);
    const double fp = bending_hz(c->rom, r - 1), fn = bending_hz(c->rom, r + 1);
    *hi = fn > f ? sqrt(f * fn) : 1.5 * f;
    *lo = fp > 0 ? sqrt(f * fp) : f * f / *hi;
}

/* ---- Static stability and gain limits ---------------------------------- */

/* Determinant of the nl x nl matrix a (column-major, destroyed). */
static double det(int n, double *a)
{
    double d = 1;
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(a[i + k * n]) > fabs(a[p + k * n]))
                p = i;
        if (a[p + k * n] == 0)
            return 0;
        if (p != k) {
            d = -d;
            for (int j = 0; j < n; j++) {
                double t = a[k + j * n];
                a[k + j * n] = a[p + j * n];
                a[p + j * n] = t;
            }
        }
        d *= a[k + k * n];
        for (int i = k + 1; i < n; i++) {
            double f = a[i + k * n] / a[k + k * n];
            for (int j = k + 1; j < n; j++)
                a[i + j * n] -= f * a[k + j * n];
        }
    }
    return d;
}

/* Entry (q, j) of the static loop matrix P0 = C G_e B, sensor q's response
 * to actuator j through the elastic static flexibility G_e: the kept modes
 * plus the static residual of the ones left out. */
static double static_compliance(const pz_ctx *c, int q, int j)
{
    const int nl = c->nl, n = c->modal.n;
    double p0 = c->D[q + (size_t)j * nl];
    for (int k = 0; k < n; k++)
        p0 += c->c[q + (size_t)k * nl] * c->b[k + (size_t)j * n] / (c->w[k] * c->w[k]);
    return p0;
}

/* det(I - G P0) with P0 = C G_e B the static loop matrix and
 * G = diag(s_j G_a,j g_j), controller i's gain replaced by gi.  The static
 * closed-loop stiffness K - sum_j s_j g_j G_a,j B_j C_j^T stays nonsingular
 * along the way up from zero gain exactly while this is positive. */
static double static_det(const pz_ctx *c, int i, double gi)
{
    const int nl = c->nl;
    double a[64 * 64];
    if (nl > 64)
        return NAN;
    for (int q = 0; q < nl; q++)
        for (int j = 0; j < nl; j++) {
            const pz_ctrl *cq = c->ctrl[q];
            const double g = (q == i ? gi : cq->g) * cq->amp.gain * cq->polarity;
            a[q + j * nl] = (q == j) - g * static_compliance(c, q, j);
        }
    return det(nl, a);
}

/* The gain of controller i at which the static condition fails with the
 * others as set: the determinant is affine in one controller's gain. */
static double static_limit(const pz_ctx *c, int i)
{
    const double d0 = static_det(c, i, 0), d1 = static_det(c, i, 1);
    const double slope = d1 - d0;
    if (!(d0 > 0))
        return 0;
    return slope < 0 ? -d0 / slope : INFINITY;
}

/* The highest gain gain_limit tries when no static limit bounds it. */
static double gain_search_top(double g0) { return fmax(1e4 * g0, 1e4); }

/* 1 stable, 0 unstable, negative -status on failure; *worst (may be NULL)
 * receives the largest Re lambda / |lambda| (pz_ss_worst). */
static int dyn_stable_worst(const pz_ctx *c, double *worst)
{
    return pz_ss_stable(&c->modal, worst);
}

static int dyn_stable(const pz_ctx *c) { return dyn_stable_worst(c, NULL); }

/* One end of a bracket on a root of f: the abscissa x and f there (NAN
 * when not computed); f <= 0 at the lower end, f > 0 at the upper. */
typedef struct root_end {
    double x, f;
} root_end;

/* The next x a bracketed root search tries inside (lo.x, hi.x): regula
 * falsi, with the Illinois halving of the stale end's value once the same
 * end (side: -1 lo, +1 hi) moved twice in a row, and the midpoint when an
 * end's value is unknown or not finite or one end moved four times.  The
 * root searches of gain_limit and saturate. */
static double root_next(const root_end *lo, const root_end *hi, int same, int side)
{
    if (!isfinite(lo->f) || !isfinite(hi->f) || same >= 3 || !(hi->f > 0 && lo->f <= 0))
        return 0.5 * (lo->x + hi->x);
    const double flo = side == 1 && same >= 1 ? 0.5 * lo->f : lo->f;
    const double fhi = side == -1 && same >= 1 ? 0.5 * hi->f : hi->f;
    const double x = lo->x + (hi->x - lo->x) * (-flo) / (fhi - flo);
    return x > lo->x && x < hi->x ? x : 0.5 * (lo->x + hi->x);
}

/* Moves the end of the bracket that x (where f is fx, fx <= 0 meaning the
 * lower side) replaces, and counts the moves of one end in a row. */
static void root_move(root_end *lo, root_end *hi, double x, double fx, int below, int *same,
                      int *side)
{
    const int moved = below ? -1 : 1;
    *same = moved == *side ? *same + 1 : 0;
    *side = moved;
    if (below)
        *lo = (root_end){x, fx};
    else
        *hi = (root_end){x, fx};
}

/* First gain of controller i at which the closed loop is unstable, static
 * or dynamic (amplifier lag and delay can make it flutter first), with the
 * other loops as set, searched upwards from its gain when that is stable,
 * from zero when not, to 1e-6 of the limit.  *g_max is 0 when the loop is
 * unstable even with this controller off (another loop's doing), INFINITY
 * when no limit exists.  Bisection in ln g took about 24 eigenproblems on a
 * bracket of four decades; once the bracket is within a factor 2, regula
 * falsi on the worst pole's Re lambda / |lambda| (which crosses smoothly)
 * takes the rest in a few. */
static int gain_limit(pz_ctx *c, int i, double *g_static, double *g_max)
{
    pz_ctrl *ct = (pz_ctrl *)c->ctrl[i];
    const double g0 = ct->g;
    const double gs = *g_static = static_limit(c, i);
    double w = NAN;
    int s = g0 < gs ? dyn_stable_worst(c, &w) : 0;
    root_end lo, hi = {0, NAN};
    if (s < 0)
        goto done;
    if (s) {
        lo = (root_end){g0, w - PZ_STABLE_TOL};
    } else {
        hi.f = isnan(w) ? NAN : w - PZ_STABLE_TOL;
        ct->g = 0;
        w = NAN;
        s = gs > 0 ? dyn_stable_worst(c, &w) : 0;
        if (s <= 0) {
            *g_max = 0;
            goto done;
        }
        lo = (root_end){0, w - PZ_STABLE_TOL};
    }
    if (s && lo.x == g0) {
        hi.x = isfinite(gs) ? gs : gain_search_top(g0);
        /* Stable just below the static limit: that is the limit. */
        ct->g = isfinite(gs) ? hi.x * (1 - 1e-9) : hi.x;
        if ((s = dyn_stable_worst(c, &w)) < 0)
            goto done;
        if (s) {
            *g_max = isfinite(gs) ? gs : INFINITY;
            goto done;
        }
        hi.f = w - PZ_STABLE_TOL;
    } else {
        hi.x = g0;
    }
    int same = 0, side = 0;
    for (int it = 0; it < 80 && hi.x - lo.x > 1e-6 * hi.x; it++) {
        const double g = lo.x > 0 && hi.x > 2 * lo.x ? sqrt(lo.x * hi.x)
                                                     : root_next(&lo, &hi, same, side);
        ct->g = g;
        if ((s = dyn_stable_worst(c, &w)) < 0)
            goto done;
        root_move(&lo, &hi, g, w - PZ_STABLE_TOL, s, &same, &side);
    }
    *g_max = 0.5 * (lo.x + hi.x);
done:
    ct->g = g0;
    return s < 0 ? -s : HDA_OK;
}

/* Closed-loop poles of the current settings: *stable (1/0), and up to two
 * poles (upper half plane) nearest the open-loop target frequency f_open,
 * the structural mode and the PPF filter it couples with. */
static int poles_near(pz_ctx *c, double f_open, int *stable, pz_pole *pole, int *npole)
{
    const int N = pz_ss_size(&c->modal);
    double complex *lam = malloc((size_t)N * sizeof *lam);
    if (!lam)
        return pz_host->error(HDA_ENOMEM, "out of memory for the closed-loop poles");
    int rc = pz_ss_poles(&c->modal, lam);
    *stable = 0;
    if (!rc)
        *stable = pz_ss_worst(&c->modal, lam, N) <= PZ_STABLE_TOL;
    *npole = 0;
    const double wr = 2 * M_PI * f_open;
    for (int pass = 0; pass < 2 && !rc; pass++) {
        int best = -1;
        double bd = INFINITY;
        for (int k = 0; k < N; k++) {
            if (!(cimag(lam[k]) > 0))
                continue;
            const double d = fabs(log(cabs(lam[k]) / wr));
            if (d < bd) {
                bd = d;
                best = k;
            }
        }
        if (best < 0)
            break;
        const double a = cabs(lam[best]);
        pole[(*npole)++] = (pz_pole){a / (2 * M_PI), -creal(lam[best]) / a};
        lam[best] = 0;
    }
    free(lam);
    return rc;
}

/* A loop adds damping when its target's loss factor exceeds the one with
 * the loop off by PZ_MIN_ADDED (the reduced model's half-power figure is
 * good to about 0.1 %); without that figure any loss factor does. */
static int adds_damping(double eta, const pz_result *res)
{
    return eta > (1 + PZ_MIN_ADDED) * (res->has_eta_off ? res->eta_off : 0);
}

/* The target's peak and loss factor on the reduced model with loop i off
 * and the others as set: what loop i's shift and added damping are measured
 * against.  Alone on the beam that is the open loop; beside a tuned higher
 * loop it is not, since a PPF filter softens the modes below its cut-off. */
static void loop_off_figures(pz_ctx *c, pz_patch *p, int i)
{
    pz_ctrl *ct = (pz_ctrl *)c->ctrl[i];
    const double g = ct->g;
    double lo, hi;
    neighbourhood(c, p->ctrl.mode, &lo, &hi);
    hda_half_power hp;
    ct->g = 0;
    p->res.has_eta_off = !pz_rom_half_power(c->rom, 1, lo, hi, &hp);
    ct->g = g;
    p->res.f_off = p->res.has_eta_off ? hp.f_peak : p->res.f_open;
    p->res.eta_off = p->res.has_eta_off ? hp.eta : 0;
}

/* ---- Tuning (App. L) ---------------------------------------------------- */

typedef struct tune_eval {
    int ok;
    double eta, f_peak, shift;
} tune_eval;

/* 1 when loop j stays stable at PZ_TUNE_MARGIN times its gain with the
 * others as set, 0 when not, -status on failure. */
static int keeps_margin(pz_ctx *c, int j)
{
    pz_ctrl *ct = (pz_ctrl *)c->ctrl[j];
    const double g = ct->g;
    if (!(PZ_TUNE_MARGIN * g < static_limit(c, j)))
        return 0;
    ct->g = PZ_TUNE_MARGIN * g;
    const int s = dyn_stable(c);
    ct->g = g;
    return s;
}

/* Reduced-model loss factor of patch p's target with the settings in
 * place, and whether the controller is admissible: stable, every tuned loop
 * (this one and those tuned before it) keeping its gain margin, one peak at
 * the target, no new peak in the band, the shift within the bound, and more
 * damping than the open loop.  The loss factor comes first: below floor,
 * the best admissible one so far, the setting cannot win, and the pole and
 * peak checks (most of a trial's cost) are skipped; ev->eta still says how
 * good it was, for the search. */
static int evaluate(pz_ctx *c, const pz_patch *p, int i, double floor, const tune_eval *known,
                    tune_eval *ev)
{
    memset(ev, 0, sizeof *ev);
    const int r = p->ctrl.mode;
    const double f0 = p->res.f_off;
    double lo, hi;
    neighbourhood(c, r, &lo, &hi);
    hda_half_power hp = {0};
    if (known) {
        /* The loss factor of these very settings, already scored. */
        if (!(known->eta > 0))
            return HDA_OK;
        hp.eta = known->eta;
        hp.f_peak = known->f_peak;
    } else if (pz_rom_half_power(c->rom, 1, lo, hi, &hp)) {
        return HDA_OK; /* no clear peak: not a candidate */
    }
    ev->eta = hp.eta;
    ev->f_peak = hp.f_peak;
    if (hp.eta < floor)
        return HDA_OK;
    /* The conditions in rising order of cost, each ending the trial when it
     * fails: the loss factor and the peak's shift are known, a peak count
     * is a few hundred reduced-model evaluations, each pole computation a
     * dense eigenproblem (most of a trial's cost).  The verdict is the same
     * in any order. */
    ev->shift = fabs(hp.f_peak - f0) / f0;
    if (!adds_damping(ev->eta, &p->res) || !(ev->shift <= p->shift_bound))
        return HDA_OK;
    /* A peak count that fails (the loop singular at a frequency) is an
     * error of a stable loop only, as when it came after the poles. */
    const int np = pz_rom_count_peaks(c->rom, lo, hi, 100);
    if (np >= 0 && np != 1)
        return HDA_OK;
    const int nb = np < 0 ? np : pz_rom_count_peaks(c->rom, c->band[0], c->band[1], 160);
    if (nb >= 0 && nb > c->nband)
        return HDA_OK;
    int stable, npole;
    pz_pole pole[2];
    int rc = poles_near(c, f0, &stable, pole, &npole);
    if (rc || !stable)
        return rc;
    if (nb < 0)
        return -nb;
    /* The shift of the coupled pole pair beside the response peak's: once
     * the PPF filter pulls its pole and the mode's apart, the controller
     * dominates the local dynamics (App. L, Fig. 27). */
    for (int k = 0; k < npole; k++)
        ev->shift = fmax(ev->shift, fabs(pole[k].f_hz - f0) / f0);
    if (!(ev->shift <= p->shift_bound))
        return HDA_OK;
    /* The tuned point must not be the edge of instability, for this loop
     * nor for the higher ones it now shares the beam with: one more
     * eigenproblem per loop, so last (on the paper cantilever's design the
     * poles' shift fails a trial 25 times as often as a margin does). */
    for (int j = 0; j < c->nl; j++) {
        if (j != i && !(c->p[j]->tune && c->ctrl[j]->g > 0))
            continue;
        const int s = keeps_margin(c, j);
        if (s <= 0)
            return s < 0 ? -s : HDA_OK;
    }
    ev->ok = 1;
    return HDA_OK;
}

/* One trial of tune_one: sets *x = value, evaluates, keeps the best
 * admissible point in best / *bx; *f is the objective: the loss factor of
 * an admissible point, or of one that is worse than the best anyway, -1 for
 * the rest. */
static int trial(pz_ctx *c, pz_patch *p, int i, double *x, double value, double *f,
                 tune_eval *best, double *bx)
{
    tune_eval ev;
    *x = value;
    const double floor = best->ok ? best->eta : -INFINITY;
    int rc = evaluate(c, p, i, floor, NULL, &ev);
    if (rc)
        return rc;
    *f = ev.ok || (ev.eta > 0 && ev.eta < floor) ? ev.eta : -1;
    if (ev.ok && (!best->ok || ev.eta > best->eta)) {
        *best = ev;
        *bx = value;
    }
    return HDA_OK;
}

/* What one trial of tune_one needs: the setting it varies and the best
 * admissible point so far. */
typedef struct tune_run {
    pz_ctx *c;
    pz_patch *p;
    int i;
    double *x;
    tune_eval *best;
    double *bx;
} tune_run;

/* The objective in u = ln x, for the core's maximiser. */
static int tune_objective(void *data, double u, double *f)
{
    tune_run *t = data;
    return trial(t->c, t->p, t->i, t->x, exp(u), f, t->best, t->bx);
}

/* Maximises the loss factor over one setting *x in [lo, hi]: a log grid,
 * then Brent's method (hda_maximize) on the grid cells beside the best
 * admissible grid point, to 1e-5 in ln x.  The grid's best admissible point
 * is found by scoring every point on the reduced model first (cheap), then
 * checking them fully in falling order of loss factor until one is
 * admissible: the point the grid in order would have found, with the pole
 * and peak checks of the points it dominates skipped.  *x keeps its value
 * when no admissible point exists. */
static int tune_one(pz_ctx *c, pz_patch *p, int i, double *x, double lo, double hi,
                    const tune_eval *start, tune_eval *best)
{
    enum { NG = 13 };
    const double x0 = *x;
    /* Point 0 is the start value, 1..NG the grid. */
    double v[NG + 1], eta[NG + 1], bx = x0;
    tune_eval scored[NG + 1];
    int order[NG + 1];
    memset(best, 0, sizeof *best);
    v[0] = x0;
    for (int k = 0; k < NG; k++)
        v[k + 1] = lo * pow(hi / lo, (double)k / (NG - 1));
    int rc = HDA_OK;
    for (int k = 0; k <= NG && !rc; k++) {
        *x = v[k];
        if (k == 0 && start)
            scored[0] = (tune_eval){0, start->eta, start->f_peak, 0};
        else
            rc = evaluate(c, p, i, INFINITY, NULL, &scored[k]); /* the loss factor alone */
        eta[k] = scored[k].eta > 0 ? scored[k].eta : -INFINITY;
        order[k] = k;
    }
    /* Falling loss factor; among equals the earlier point, as in order. */
    for (int a = 1; a <= NG; a++)
        for (int b = a; b > 0 && eta[order[b]] > eta[order[b - 1]]; b--) {
            const int t = order[b];
            order[b] = order[b - 1];
            order[b - 1] = t;
        }
    int ib = -1;
    for (int a = 0; a <= NG && !rc && eta[order[a]] > -INFINITY; a++) {
        tune_eval ev;
        *x = v[order[a]];
        if (order[a] == 0 && start)
            ev = *start;
        else if ((rc = evaluate(c, p, i, -INFINITY, &scored[order[a]], &ev)))
            continue;
        if (!ev.ok)
            continue;
        *best = ev;
        bx = v[order[a]];
        ib = order[a] - 1; /* -1 when the start value wins */
        break;
    }
    if (!rc && ib >= 0) {
        tune_run t = {c, p, i, x, best, &bx};
        double u, fu;
        rc = pz_host->maximize(tune_objective, &t, log(v[1 + (ib > 0 ? ib - 1 : 0)]),
                               log(v[1 + (ib < NG - 1 ? ib + 1 : NG - 1)]), log(v[1 + ib]),
                               best->eta, 1e-5, &u, &fu);
    }
    *x = best->ok ? bx : x0;
    return rc;
}

static int ctx_index(const pz_ctx *c, const pz_patch *p)
{
    for (int i = 0; i < c->nl; i++)
        if (c->ctrl[i] == &p->ctrl)
            return i;
    return -1;
}

int pz_tune(pz_ctx *c, pz_patch *p)
{
    const int i = ctx_index(c, p);
    if (i < 0)
        return pz_host->error(HDA_EINPUT, "the patch to tune has no loop in the model");
    pz_ctrl *ct = &p->ctrl;
    loop_off_figures(c, p, i);
    /* Start values where none are given: the cut-off just above the mode
     * (the filter's pole must stay within the shift bound), the paper's
     * damping factor, and a gain well inside both stability limits. */
    if (!p->has_cutoff)
        ct->fc = (1 + 0.5 * p->shift_bound) * p->res.f_off;
    if (!p->has_damping)
        ct->zeta = 0.3;
    const double gs = static_limit(c, i);
    if (!p->has_gain) {
        double g_static, g_max;
        ct->g = isfinite(gs) && gs > 0 ? 1e-3 * gs : 1e-3;
        int rc = gain_limit(c, i, &g_static, &g_max);
        if (rc)
            return rc;
        ct->g = fmin(isfinite(gs) ? 0.1 * gs : 1.0, isfinite(g_max) ? 0.25 * g_max : INFINITY);
    }
    const double gtop = isfinite(gs) ? 0.95 * gs : 100 * ct->g;
    tune_eval ev;
    int rc;
    /* Each search starts from the point the one before it left, whose full
     * evaluation it hands on when it found an admissible one (the same
     * settings give the same verdict). */
    tune_eval prev;
    if ((rc = tune_one(c, p, i, &ct->fc, 0.9 * p->res.f_off, 1.4 * p->res.f_off, NULL, &ev)))
        return rc;
    prev = ev;
    if ((rc = tune_one(c, p, i, &ct->g, 0.01 * gtop, gtop, prev.ok ? &prev : NULL, &ev)))
        return rc;
    prev = ev;
    if ((rc = tune_one(c, p, i, &ct->zeta, 0.05, 1.5, prev.ok ? &prev : NULL, &ev)))
        return rc;
    p->res.tuned = 1;
    p->res.tune_ok = ev.ok;
    p->res.tune_bound = p->shift_bound;
    p->res.tune_shift = ev.shift;
    p->res.tune_eta = ev.eta;
    return HDA_OK;
}

static int by_target_desc(const void *a, const void *b)
{
    const pz_patch *x = *(pz_patch *const *)a, *y = *(pz_patch *const *)b;
    return (x->res.f_open < y->res.f_open) - (x->res.f_open > y->res.f_open);
}

int pz_retune(pz_ctx *c)
{
    pz_patch **order = malloc((size_t)(c->np + 1) * sizeof *order);
    if (!order)
        return pz_host->error(HDA_ENOMEM, "out of memory ordering controllers");
    int n = 0;
    for (int k = 0; k < c->np; k++)
        if (c->p[k]->tune)
            order[n++] = c->p[k];
    /* A PPF filter softens everything below its cut-off, so a lower
     * controller tuned first would be detuned by the higher ones (§3.3,
     * App. G): highest target first. */
    qsort(order, (size_t)n, sizeof *order, by_target_desc);
    int rc = HDA_OK;
    for (int k = 0; k < n && !rc; k++)
        rc = pz_tune(c, order[k]);
    free(order);
    return rc;
}

/* ---- Polarity, saturation, results -------------------------------------- */

/* The least share of a loop's static authority its target mode must carry
 * for PPF to act on it (see set_polarity). */
#define PZ_AUTHORITY_MIN 1e-6

/* Sets each loop's polarity so that s b_r c_r > 0 for its target mode.
 *
 * A patch whose target mode hardly bends under it cannot damp that mode,
 * and the sign of a b_r c_r at round-off means nothing.  The measure is the
 * mode's share of the loop's static authority, kappa_r = b_r c_r / (omega_r^2
 * P0) with P0 = C G_e B the loop's own elastic static compliance: it depends
 * on the patch and the mode alone, not on how many modes the reduced model
 * keeps (a ratio to the largest b_k c_k over the kept modes grows with their
 * number, as b_k c_k ~ omega_k^2 for a short patch).  At the static limit
 * g s P0 = 1 the target's one-mode PPF gain (THEORY 10, stable below 1) is
 * kappa_r, so a mode with kappa_r below PZ_AUTHORITY_MIN can gain at most
 * about that loss factor: far below any beam's own. */
static int set_polarity(pz_ctx *c)
{
    const pz_rom *rom = c->rom;
    for (int k = 0; k < c->np; k++) {
        pz_patch *p = c->p[k];
        const int r = p->ctrl.mode;
        if (r > rom->nbend)
            return pz_host->node_error(p->node, "controller mode %d: the model has only %d "
                                       "bending modes", r, rom->nbend);
        const int q = rom->bend[r];
        p->res.f_open = bending_hz(rom, r);
        p->res.b_r = rom->pB[q + (size_t)p->loop * rom->n];
        p->res.c_r = rom->pC[q + (size_t)p->loop * rom->n];
        const double bc = p->res.b_r * p->res.c_r, P0 = static_compliance(c, k, k);
        p->res.authority = fabs(bc / (rom->w2[q] * P0));
        if (!(p->res.authority >= PZ_AUTHORITY_MIN))
            return pz_host->node_error(p->node, "the patch can neither drive nor sense mode %d "
                                       "(it sits where the mode hardly bends: the mode carries "
                                       "%.2g of the patch's static authority, below %.0e): PPF "
                                       "on it cannot damp it", r, p->res.authority,
                                       PZ_AUTHORITY_MIN);
        p->ctrl.polarity = bc > 0 ? 1 : -1;
        p->res.polarity = p->ctrl.polarity;
    }
    return HDA_OK;
}

/* ---- Saturation ---------------------------------------------------------- */

/* errmsg is a later host slot: read it only if the host's table has it. */
static const char *host_errmsg(void)
{
    const hda_host *h = pz_host;
    if (h->size >= offsetof(hda_host, errmsg) + sizeof h->errmsg && h->errmsg)
        return h->errmsg();
    return "";
}

/* Drive per response amplitude: the actuator voltage |s A H C u| per metre
 * of amplitude |r u| at the response point (analysis.response_at), at the
 * closed-loop peak of patch p's target (the largest response near it, when
 * the loop has flattened the peak), for a force at analysis.force_at.  The
 * peak is the reduced model's (golden section on it costs no banded solve),
 * the voltage and amplitude a full solve there: a_max = v_max / drive is
 * then one function of the model and the settings in use, shared by the
 * saturation cut and the report, so that re-reading a written layout gives
 * the same a_max and cuts nothing further.  *drive is 0 when the loop
 * drives nothing. */
static int drive_per_amplitude(pz_ctx *c, const pz_patch *p, hda_frf_ws *ws, double complex *u,
                               double *f_peak, double *drive)
{
    const hda_model *m = c->m;
    double lo, hi, fp;
    neighbourhood(c, p->ctrl.mode, &lo, &hi);
    int rc = pz_rom_largest(c->rom, 1, lo, hi, &fp);
    if (rc)
        return rc;
    for (int k = 0; k < m->ndof; k++)
        u[k] = c->F[k];
    if ((rc = pz_host->frf_solve(ws, fp, 1, u, u)))
        return rc;
    double complex w = 0, y = 0, g;
    for (int k = 0; k < m->ndof; k++) {
        w += c->r[k] * u[k];
        y += m->loop[p->loop].C[k] * u[k];
    }
    pz_gain_fn((void *)&p->ctrl, 2 * M_PI * fp, &g);
    *f_peak = fp;
    *drive = cabs(w) > 0 ? cabs(g * y) / cabs(w) : 0;
    return HDA_OK;
}

/* a_max (m) of a drive per amplitude; INFINITY when nothing is driven. */
static double a_max_of(const pz_patch *p, double drive)
{
    return drive > 0 ? p->ctrl.amp.v_max / drive : INFINITY;
}

/* Lowers the gain until a_max reaches the design amplitude A of the target:
 * bisection in log g for the largest gain with a_max >= A (1 + PZ_SAT_TOL).
 * A gain whose a_max falls short of A by less than PZ_SAT_TOL is kept.  The
 * two sides of that band let a layout written with the cut gain and read
 * back (its spans rounded) keep a_max >= A and go uncut.  Saturated even at
 * 1e-4 of its gain, the loop keeps that gain and a_max < A, and says so in
 * res.note. */
#define PZ_SAT_TOL 1e-6
static int saturate(pz_ctx *c, pz_patch *p, hda_frf_ws *ws, double complex *u)
{
    const hda_config *cfg = c->m->cfg;
    const int r = p->ctrl.mode;
    const double A = cfg && r <= HDA_MAX_TARGETS ? cfg->design.amplitude[r] : 0;
    p->res.amplitude = A;
    if (!(A > 0) || !(p->ctrl.g > 0))
        return HDA_OK;
    double f, drive;
    int rc = drive_per_amplitude(c, p, ws, u, &f, &drive);
    if (rc || a_max_of(p, drive) >= A * (1 - PZ_SAT_TOL))
        return rc;
    p->res.a_max_unsaturated = a_max_of(p, drive);
    const double g0 = p->ctrl.g, level = log(A * (1 + PZ_SAT_TOL));
    /* The root of ln a_max(g) = level in ln g: a_max is smooth in g but for
     * where the peak it is taken at jumps, so regula falsi (root_next) with
     * its midpoint fallback; to 1e-10 in ln g, where 40 bisections took
     * it to 1e-11 at four times the full solves. */
    root_end lo = {log(1e-4 * g0), NAN}, hi = {log(g0), level - log(a_max_of(p, drive))};
    int same = 0, side = 0;
    for (int it = 0; it < 60 && !rc && hi.x - lo.x > 1e-10; it++) {
        const double x = root_next(&lo, &hi, same, side);
        p->ctrl.g = exp(x);
        if ((rc = drive_per_amplitude(c, p, ws, u, &f, &drive)))
            break;
        const double a = a_max_of(p, drive);
        root_move(&lo, &hi, x, level - log(a), a >= A * (1 + PZ_SAT_TOL), &same, &side);
    }
    p->ctrl.g = exp(lo.x);
    if (!rc)
        rc = drive_per_amplitude(c, p, ws, u, &f, &drive);
    if (rc) {
        p->ctrl.g = g0;
        return rc;
    }
    if (a_max_of(p, drive) < A * (1 + PZ_SAT_TOL))
        snprintf(p->res.note, sizeof p->res.note, "even 1e-4 of the gain %.4g saturates the "
                 "amplifier below the design amplitude %.3g mm: the gain is cut to %.4g", g0,
                 1e3 * A, p->ctrl.g);
    p->res.saturated = 1;
    p->res.g_unsaturated = g0;
    return HDA_OK;
}

/* ---- Results ------------------------------------------------------------- */

/* Half-power loss factor of the target from the full model in the band and
 * between the points pz_prepare recorded. */
static void loss_figures(pz_patch *p, const hda_model *m)
{
    pz_result *res = &p->res;
    hda_half_power hp;
    res->has_eta = 0;
    if (pz_host->loss_half_power(m, 1, res->x_in, res->x_out, res->eta_band[0], res->eta_band[1],
                                 &hp)) {
        snprintf(res->eta_note, sizeof res->eta_note, "%s", host_errmsg());
    } else {
        res->has_eta = 1;
        res->eta = hp.eta;
        res->f_peak = hp.f_peak;
    }
}

/* The open-loop loss factor of each target from the reduced model, before
 * any tuning: the figure a loop must improve on. */
static void open_loop_figures(pz_ctx *c)
{
    for (int k = 0; k < c->np; k++) {
        pz_result *res = &c->p[k]->res;
        double lo, hi;
        neighbourhood(c, c->p[k]->ctrl.mode, &lo, &hi);
        hda_half_power ho;
        res->has_eta_open = !pz_rom_half_power(c->rom, 0, lo, hi, &ho);
        res->eta_open = res->has_eta_open ? ho.eta : 0;
    }
}

/* Loss factor, a_max and voltages per mm of amplitude at the response point
 * from the full model. */
static int full_figures(pz_ctx *c, pz_patch *p, hda_frf_ws *ws, double complex *u)
{
    const hda_model *m = c->m;
    pz_result *res = &p->res;
    neighbourhood(c, p->ctrl.mode, &res->eta_band[0], &res->eta_band[1]);
    res->x_in = c->x_in;
    res->x_out = c->x_out;
    /* Open-circuit voltages per mm of response amplitude in each open-loop
     * mode (Table 10), from the mode shapes: the sensor, and the actuator
     * patch read as a sensor. */
    const pz_rom *rom = c->rom;
    const hda_modes *md = rom->modes;
    const int nmodes = m->cfg ? m->cfg->analysis.modes : 4;
    res->nv = 0;
    for (int r = 1; r <= rom->nbend && r <= nmodes && r <= PZ_NV; r++) {
        const int q = rom->bend[r];
        const double amp = fabs(rom->pr[q]);
        const double *phi = md->phi + (size_t)q * m->ndof;
        double cs = 0, ca = 0;
        for (int k = 0; k < m->ndof; k++) {
            cs += m->loop[p->loop].C[k] * phi[k];
            ca += p->C_act[k] * phi[k];
        }
        res->v_sen_mode[r - 1] = amp > 0 ? 1e-3 * fabs(cs) / amp : 0;
        res->v_act_mode[r - 1] = amp > 0 ? 1e-3 * fabs(ca) / amp : 0;
        res->nv = r;
    }
    const int r = p->ctrl.mode;
    res->v_sensor_mm = r <= res->nv ? res->v_sen_mode[r - 1] : 0;
    res->v_actuator_mm = r <= res->nv ? res->v_act_mode[r - 1] : 0;
    res->a_max = INFINITY;
    res->v_drive_mm = 0;
    double f, drive;
    if (drive_per_amplitude(c, p, ws, u, &f, &drive)) {
        /* No closed-loop peak on the reduced model: no a_max to give. */
        snprintf(res->a_max_note, sizeof res->a_max_note, "%s", host_errmsg());
        return HDA_OK;
    }
    res->v_drive_mm = 1e-3 * drive;
    res->a_max = a_max_of(p, drive);
    return HDA_OK;
}

/* The verdict on patch p's loop once every figure is in.  An unstable loop
 * gets status HDA_ENUMERIC and the sentence in res.fail: patch_check fails.
 * A tuned loop that found no admissible setting, keeps a gain margin under
 * PZ_TUNE_MARGIN, or adds no damping is flagged instead, with the sentence
 * in res.note and the flags in the report (admissible, gain_margin,
 * adds_damping): the design engine weighs such a loop by its loss factor
 * and margin beside the other candidates, and a failed check would end the
 * whole design.  A controller given by hand is only flagged when it adds no
 * damping (res.adds_damping). */
static void verdict(pz_patch *p)
{
    pz_result *res = &p->res;
    if (res->others_unstable)
        return;
    if (!(res->margin > 1)) {
        snprintf(res->fail, sizeof res->fail, "the PPF loop on mode %d is unstable at gain %.4g: "
                 "it is stable only below g = %.4g (gain margin %.3g)", p->ctrl.mode, p->ctrl.g,
                 res->gain_max, res->margin);
        p->status = HDA_ENUMERIC;
    } else if (!p->tune || res->note[0]) {
        return;
    } else if (!res->tune_ok) {
        snprintf(res->note, sizeof res->note, "tuning found no PPF setting on mode %d that is "
                 "stable with a gain margin of %g, keeps one peak within a %.3g%% shift and adds "
                 "damping: the start values are kept", p->ctrl.mode, PZ_TUNE_MARGIN,
                 100 * p->shift_bound);
    } else if (pz_patch_gain_margin(p) < PZ_TUNE_MARGIN * (1 - 1e-6)) {
        snprintf(res->note, sizeof res->note, "the tuned loop keeps a gain margin of only %.3g, "
                 "under the %g tuning keeps", res->margin, PZ_TUNE_MARGIN);
    }
    /* Whether it adds damping needs the full model's loss factor: it is
     * judged with the report's figures (pz_patch_figures). */
}

/* The rest of verdict, once the full model's loss factor is in: whether the
 * loop adds damping, and the note of a tuned loop that does not (unless an
 * earlier note or failure says more). */
static void damping_verdict(pz_patch *p)
{
    pz_result *res = &p->res;
    res->adds_damping = res->has_eta && adds_damping(res->eta, res);
    if (p->status == HDA_OK && !res->others_unstable && res->margin > 1 && p->tune &&
        !res->note[0] && !res->adds_damping)
        snprintf(res->note, sizeof res->note, "the tuned loop adds no damping: loss factor "
                 "%s%.4g against %.4g with the loop off", res->has_eta ? "" : "(none) ",
                 res->has_eta ? res->eta : 0, res->eta_off);
}

void pz_patch_figures(pz_patch *p, const hda_model *m)
{
    pz_result *res = &p->res;
    if (res->figures_done || p->prepared != m)
        return;
    res->figures_done = 1;
    if (!res->valid)
        return;
    loss_figures(p, m);
    if (res->saturated) {
        /* The loss factor the gain before the cut would have given. */
        const double g = p->ctrl.g;
        hda_half_power hp;
        p->ctrl.g = res->g_unsaturated;
        res->eta_unsaturated = pz_host->loss_half_power(m, 1, res->x_in, res->x_out,
                                                        res->eta_band[0], res->eta_band[1], &hp)
                                   ? NAN : hp.eta;
        p->ctrl.g = g;
    }
    damping_verdict(p);
}

int pz_patch_status(const hda_patch *pt)
{
    const pz_patch *p = pt->state;
    if (!p->status)
        return HDA_OK;
    return pz_host->error(p->status, "patch %d (%s, x/L %.3f-%.3f): %s", p->index + 1,
                          pt->method->name,
                          pt->span[0], pt->span[1], p->res.fail);
}

double pz_patch_gain_margin(const pz_patch *p)
{
    const pz_result *r = &p->res;
    if (!p->prepared || r->others_unstable || isnan(r->margin))
        return 0;
    /* No limit found up to the highest gain tried: the margin is at least
     * that, and a finite number is what callers print. */
    return isfinite(r->margin) ? r->margin : r->gain_top / p->ctrl.g;
}

/* pz_prepare; with figures 0, only the settings: polarity, tuning and the
 * gain cut for saturation, without the stability and loss figures. */
static int prepare(const hda_model *m, const hda_method *self, int figures)
{
    pz_ctx *c = NULL;
    int rc = pz_ctx_new(m, self, &c);
    if (rc || !c)
        return rc ? rc : HDA_ENOMEM;
    for (int k = 0; k < c->np; k++) {
        memset(&c->p[k]->res, 0, sizeof c->p[k]->res);
        c->p[k]->ctrl = c->p[k]->given;
        c->p[k]->prepared = m;
        c->p[k]->status = HDA_OK;
        c->p[k]->derived_for = NULL;
    }
    if ((rc = set_polarity(c))) {
        pz_ctx_free(c);
        return rc;
    }
    open_loop_figures(c);
    /* A controller still to be tuned is off (g = 0) while those above it
     * are tuned; its filter sits at the mode so that nothing divides by 0. */
    for (int k = 0; k < c->np; k++) {
        pz_ctrl *ct = &c->p[k]->ctrl;
        if (!c->p[k]->tune)
            continue;
        if (!c->p[k]->has_cutoff)
            ct->fc = c->p[k]->res.f_open;
        if (!c->p[k]->has_damping)
            ct->zeta = 0.3;
        if (!c->p[k]->has_gain)
            ct->g = 0;
    }
    if ((rc = pz_retune(c))) {
        pz_ctx_free(c);
        return rc;
    }
    hda_frf_ws *ws = NULL;
    double complex *u = malloc((size_t)m->ndof * sizeof *u);
    if (!u)
        rc = pz_host->error(HDA_ENOMEM, "out of memory for the closed-loop figures");
    if (!rc)
        rc = pz_host->frf_ws_new(m, &ws);
    for (int k = 0; k < c->np && !rc; k++)
        rc = saturate(c, c->p[k], ws, u);
    for (int k = 0; k < c->np && !rc && figures; k++) {
        pz_patch *p = c->p[k];
        const int i = ctx_index(c, p);
        int stable;
        if ((rc = gain_limit(c, i, &p->res.gain_static_max, &p->res.gain_max)) ||
            (rc = poles_near(c, p->res.f_open, &stable, p->res.pole, &p->res.npole)))
            break;
        p->res.margin = p->res.gain_max / p->ctrl.g;
        p->res.gain_top = gain_search_top(p->ctrl.g);
        loop_off_figures(c, p, i);
        if (p->res.gain_max == 0) {
            /* Unstable with this controller off: another loop's doing. */
            p->res.others_unstable = 1;
            p->res.margin = NAN;
        } else if (p->res.margin > 1) {
            rc = full_figures(c, p, ws, u);
            p->res.valid = !rc;
        }
        verdict(p);
    }
    /* The loop as a whole must be stable; should no single controller be to
     * blame (each stable with the others off), the first one carries it. */
    int blamed = 0, s = rc || !figures ? 1 : dyn_stable(c);
    for (int k = 0; k < c->np; k++)
        blamed |= c->p[k]->status != HDA_OK;
    if (s < 0)
        rc = -s;
    else if (!s && !blamed && c->np) {
        c->p[0]->status = HDA_ENUMERIC;
        snprintf(c->p[0]->res.fail, sizeof c->p[0]->res.fail, "the PPF loops together are "
                 "unstable, though each is stable with the others off");
    }
    if (ws)
        pz_host->frf_ws_free(ws);
    free(u);
    pz_ctx_free(c);
    return rc;
}

int pz_prepare(const hda_model *m, const hda_method *self) { return prepare(m, self, 1); }

int pz_patch_retune(hda_patch *pt, const hda_model *m)
{
    pz_patch *p = pt->state;
    /* Checking a model tunes every tuned controller on it, highest target
     * first; a controller given by hand is tuned from its own settings.  A
     * loop that fails its verdict (unstable, no damping added, a margin
     * under 2, saturated) is not a failure of the re-tuning: patch_check on
     * the same model reports it, and the design engine leaves it out. */
    if (p->prepared == m && p->tune)
        return HDA_OK;
    p->tune = 1;
    return pz_prepare(m, pt->method);
}

/* Re-tunes every active loop of m from scratch (cut-off, gain and damping
 * not given), highest target first, records the settings that gives in each
 * patch's derived, and puts every patch back as it was. */
static int derive_tuning(const hda_model *m, const hda_method *self)
{
    pz_patch **p = malloc(((size_t)m->npatch + 1) * sizeof *p);
    pz_patch *saved = malloc(((size_t)m->npatch + 1) * sizeof *saved);
    int n = 0, rc = HDA_OK;
    if (!p || !saved)
        rc = pz_host->error(HDA_ENOMEM, "out of memory re-tuning the controllers");
    for (int q = 0; !rc && q < m->npatch; q++) {
        if (m->patch[q].method != self && !pz_method_shared(m->patch[q].method))
            continue;
        pz_patch *pq = m->patch[q].state;
        if (pq->loop < 0 || pq->loop >= m->nloop)
            continue;
        saved[n] = *pq;
        pq->tune = 1;
        pq->has_cutoff = pq->has_gain = pq->has_damping = 0;
        p[n++] = pq;
    }
    if (!rc)
        rc = prepare(m, self, 0);
    for (int k = 0; k < n; k++) {
        const pz_ctrl derived = p[k]->ctrl;
        *p[k] = saved[k];
        p[k]->derived = derived;
        p[k]->derived_for = rc ? NULL : m;
    }
    free(p);
    free(saved);
    return rc;
}

static double rel_gap(double a, double b)
{
    return a == b ? 0 : fabs(a - b) / fmax(fabs(a), fabs(b));
}

int pz_patch_tuning_gap(const hda_patch *pt, const hda_model *m, double *gap, char *derived,
                        size_t size)
{
    pz_patch *p = pt->state;
    *gap = INFINITY;
    if (p->derived_for != m) {
        int rc = derive_tuning(m, pt->method);
        if (rc)
            return rc;
    }
    snprintf(derived, size, "cut-off %.4g Hz, gain %.4g, damping %.2f", p->derived.fc,
             p->derived.g, p->derived.zeta);
    /* The settings the layout gives, before any gain cut for saturation (a
     * written gain is already cut); a tuned controller's, as tuned. */
    const pz_ctrl *c = p->tune ? &p->ctrl : &p->given;
    *gap = fmax(rel_gap(c->fc, p->derived.fc),
                fmax(rel_gap(c->g, p->derived.g), rel_gap(c->zeta, p->derived.zeta)));
    return HDA_OK;
}
