/* The CLD method's rules of thumb and its candidate proposals (paper §3.1.1,
 * §3.3, §5.1), free of the host so the rule engine and the tests can call
 * them on plain numbers. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include "hda/error.h"
#include "cld_rules.h"

static cld_rule_status finish(cld_rule_result *out, cld_rule_status st, double value,
                              double limit, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

/* Fills *out and returns st. */
static cld_rule_status finish(cld_rule_result *out, cld_rule_status st, double value,
                              double limit, const char *fmt, ...)
{
    out->status = st;
    out->value = value;
    out->limit = limit;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(out->message, sizeof out->message, fmt, ap);
    va_end(ap);
    return st;
}

cld_rule_status cld_rule_peak_coverage(const double span[2], const double peak[2], double centre,
                                       const cld_coverage_rule *rule, cld_rule_result *out)
{
    const double lp = peak[1] - peak[0];
    if (!(lp > 0) || !(span[1] > span[0]))
        return finish(out, CLD_RULE_NOT_APPLICABLE, 0, rule->target,
                      "no strain-energy peak to cover (peak x/L %.3g to %.3g)", peak[0], peak[1]);
    const double lo = fmax(span[0], peak[0]), hi = fmin(span[1], peak[1]);
    const double cov = hi > lo ? (hi - lo) / lp : 0.0;
    const double off = fabs(0.5 * (span[0] + span[1]) - centre) / lp;
    /* Fractions of x/L carry rounding: a bound met exactly (0.75 against 0.6
     * +- 0.15) must not fail in the last bit. */
    const double slack = 1e-9;
    if (off > rule->centre_tolerance + slack)
        return finish(out, CLD_RULE_FAIL, cov, rule->target,
                      "the patch's middle lies %.0f %% of the peak's length from its centre "
                      "(x/L %.3g); at most %.0f %% allowed", 100 * off, centre,
                      100 * rule->centre_tolerance);
    if (fabs(cov - rule->target) > rule->tolerance + slack)
        return finish(out, CLD_RULE_FAIL, cov, rule->target,
                      "the patch covers %.0f %% of the strain-energy peak (x/L %.3g to %.3g); "
                      "the rule asks %.0f %% +- %.0f %%", 100 * cov, peak[0], peak[1],
                      100 * rule->target, 100 * rule->tolerance);
    return finish(out, CLD_RULE_PASS, cov, rule->target,
                  "the patch is centred on the strain-energy peak and covers %.0f %% of it "
                  "(rule: %.0f %%)", 100 * cov, 100 * rule->target);
}

cld_rule_status cld_rule_core_thickness(double hv, double hc, cld_rule_result *out)
{
    /* Thicknesses come from unit strings: equal ones may differ in the last bit. */
    if (hv >= hc * (1 - 1e-12))
        return finish(out, CLD_RULE_PASS, hv, hc,
                      "the core (%.3g mm) is at least as thick as the constraining layer "
                      "(%.3g mm)", hv * 1e3, hc * 1e3);
    return finish(out, CLD_RULE_FAIL, hv, hc,
                  "the core (%.3g mm) is thinner than the constraining layer (%.3g mm); "
                  "h_v >= h_c gives the better damping for the thickness", hv * 1e3, hc * 1e3);
}

cld_rule_status cld_rule_shear_order(const cld_design *a, const cld_design *b,
                                     cld_rule_result *out)
{
    if (a->mode == b->mode)
        return finish(out, CLD_RULE_NOT_APPLICABLE, 0, 0, "both patches target mode %d",
                      a->mode);
    const cld_design *lo = a->mode < b->mode ? a : b, *hi = a->mode < b->mode ? b : a;
    const double llo = lo->span[1] - lo->span[0], lhi = hi->span[1] - hi->span[0];
    if (!(lhi < llo * (1 - 1e-9)))
        return finish(out, CLD_RULE_NOT_APPLICABLE, hi->shear_modulus, lo->shear_modulus,
                      "the mode-%d patch is not shorter than the mode-%d one", hi->mode,
                      lo->mode);
    if (hi->shear_modulus > lo->shear_modulus)
        return finish(out, CLD_RULE_PASS, hi->shear_modulus, lo->shear_modulus,
                      "the shorter mode-%d patch has the stiffer core (G' %.3g MPa against "
                      "%.3g MPa for mode %d)", hi->mode, hi->shear_modulus * 1e-6,
                      lo->shear_modulus * 1e-6, lo->mode);
    return finish(out, CLD_RULE_FAIL, hi->shear_modulus, lo->shear_modulus,
                  "the mode-%d patch is shorter than the mode-%d one, so its core needs a "
                  "higher shear modulus (G' %.3g MPa, not above %.3g MPa)", hi->mode, lo->mode,
                  hi->shear_modulus * 1e-6, lo->shear_modulus * 1e-6);
}

cld_rule_status cld_rule_mass_budget(double mass_kg, double budget_kg, cld_rule_result *out)
{
    if (!(budget_kg > 0))
        return finish(out, CLD_RULE_NOT_APPLICABLE, mass_kg, 0, "no mass budget is set");
    if (mass_kg <= budget_kg * (1 + 1e-12))
        return finish(out, CLD_RULE_PASS, mass_kg, budget_kg,
                      "the patch's %.3g g lie within the %.3g g budget", mass_kg * 1e3,
                      budget_kg * 1e3);
    return finish(out, CLD_RULE_FAIL, mass_kg, budget_kg,
                  "the patch's %.3g g exceed the %.3g g budget", mass_kg * 1e3, budget_kg * 1e3);
}

/* ---- Proposals -------------------------------------------------------- */

void cld_proposal_span(const cld_request *req, double span[2])
{
    const double lp = req->peak[1] - req->peak[0];
    double len = fmin(req->coverage * lp, 1.0);
    double a = req->centre - 0.5 * len;
    /* Keep inside the peak when the patch fits there, so that the covered
     * fraction is the one asked for even for a lopsided peak. */
    if (len <= lp) {
        if (a < req->peak[0])
            a = req->peak[0];
        if (a + len > req->peak[1])
            a = req->peak[1] - len;
    }
    if (a < 0)
        a = 0;
    if (a + len > 1)
        a = 1 - len;
    span[0] = a;
    span[1] = a + len;
}

static void say(char *why, size_t len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void say(char *why, size_t len, const char *fmt, ...)
{
    if (!why || !len)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, len, fmt, ap);
    va_end(ap);
}

/* Whether req's options make sense; writes the reason to why otherwise. */
static int request_ok(const cld_request *req, char *why, size_t whylen)
{
    if (!(req->peak[0] >= 0 && req->peak[1] <= 1 && req->peak[0] < req->peak[1]))
        return say(why, whylen, "the peak [%g, %g] must be an increasing span inside [0, 1]",
                   req->peak[0], req->peak[1]), 0;
    if (!(req->centre >= req->peak[0] && req->centre <= req->peak[1]))
        return say(why, whylen, "the centre x/L %g lies outside the peak [%g, %g]", req->centre,
                   req->peak[0], req->peak[1]), 0;
    if (!(req->coverage > 0 && isfinite(req->coverage)))
        return say(why, whylen, "the coverage must be a positive fraction, got %g",
                   req->coverage), 0;
    if (!(req->beam_length > 0 && req->width > 0))
        return say(why, whylen, "beam length and patch width must be positive"), 0;
    if (req->ncore < 1 || req->nconstraining < 1 || !req->core || !req->constraining)
        return say(why, whylen, "at least one core and one constraining layer are needed"), 0;
    if (req->nother > 0 && !req->other)
        return say(why, whylen, "designs of other targets are counted but not given"), 0;
    for (int k = 0; k < req->ncore + req->nconstraining; k++) {
        const cld_layer_option *o =
            k < req->ncore ? &req->core[k] : &req->constraining[k - req->ncore];
        const char *name = o->name ? o->name : "(unnamed)";
        if (!(o->density > 0) || o->nthickness < 1 || !o->thickness)
            return say(why, whylen, "option '%s' needs a positive density and at least one "
                       "thickness", name), 0;
        if (k < req->ncore && !(o->shear_modulus > 0))
            return say(why, whylen, "core '%s' needs a positive shear modulus", name), 0;
        for (int t = 0; t < o->nthickness; t++)
            if (!(o->thickness[t] > 0))
                return say(why, whylen, "option '%s' has a thickness of %g m", name,
                           o->thickness[t]), 0;
    }
    return 1;
}

int cld_propose(const cld_request *req, cld_candidate **out, int *n, cld_proposal_stats *stats,
                char *why, size_t whylen)
{
    *out = NULL;
    *n = 0;
    cld_proposal_stats st = {0, 0, 0, 0};
    if (stats)
        *stats = st;
    if (!request_ok(req, why, whylen))
        return HDA_EINPUT;
    double span[2];
    cld_proposal_span(req, span);
    const double len_m = (span[1] - span[0]) * req->beam_length;

    int cap = 0;
    for (int c = 0; c < req->ncore; c++)
        for (int k = 0; k < req->nconstraining; k++)
            cap += req->core[c].nthickness * req->constraining[k].nthickness;
    cld_candidate *cand = malloc((size_t)cap * sizeof *cand);
    if (!cand) {
        say(why, whylen, "out of memory for %d candidates", cap);
        return HDA_ENOMEM;
    }
    int count = 0;
    for (int c = 0; c < req->ncore; c++) {
        const cld_layer_option *co = &req->core[c];
        /* The shear rule depends on the core alone: check it once per core. */
        int shear_ok = 1;
        cld_design mine = {req->mode, {span[0], span[1]}, co->shear_modulus};
        for (int o = 0; o < req->nother && shear_ok; o++) {
            cld_rule_result r;
            shear_ok = cld_rule_shear_order(&mine, &req->other[o], &r) != CLD_RULE_FAIL;
        }
        for (int tv = 0; tv < co->nthickness; tv++)
            for (int k = 0; k < req->nconstraining; k++) {
                const cld_layer_option *ko = &req->constraining[k];
                for (int tc = 0; tc < ko->nthickness; tc++) {
                    const double hv = co->thickness[tv], hc = ko->thickness[tc];
                    st.considered++;
                    cld_rule_result r;
                    if (cld_rule_core_thickness(hv, hc, &r) == CLD_RULE_FAIL) {
                        st.rejected_thickness++;
                        continue;
                    }
                    const double mass =
                        req->width * len_m * (co->density * hv + ko->density * hc);
                    if (cld_rule_mass_budget(mass, req->budget_kg, &r) == CLD_RULE_FAIL) {
                        st.rejected_mass++;
                        continue;
                    }
                    if (!shear_ok) {
                        st.rejected_shear++;
                        continue;
                    }
                    cand[count++] = (cld_candidate){{span[0], span[1]}, c, k, hv, hc, mass,
                                                    co->shear_modulus};
                }
            }
    }
    if (stats)
        *stats = st;
    if (count == 0) {
        free(cand);
        cand = NULL;
    }
    *out = cand;
    *n = count;
    return HDA_OK;
}
