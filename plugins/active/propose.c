/* What the piezo-ad and acld proposals share: transducers of the library by
 * name and their mass as built (the §3.3 budget), the span an active patch
 * takes on its target's strain-energy peak (or from near the root), and the
 * peak-coverage verdict of a rule with the AD rule's parameters. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "active.h"

double pz_transducer_mass(const pz_transducer *tr)
{
    return tr->density * tr->c_length * tr->c_width * tr->c_thickness +
           2 * tr->cover_density * tr->length * tr->width * tr->cover_thickness;
}

int pz_transducer_by_name(const hda_config *cfg, hda_node at, const char *name,
                          pz_transducer *tr)
{
    hda_node e = pz_host->library_transducer(cfg ? cfg->lib : NULL, name);
    if (pz_host->node_kind(e) == HDA_NODE_NONE)
        return pz_host->node_error(at, "unknown transducer '%s'; known: %s", name,
                                   pz_host->library_transducer_names(cfg ? cfg->lib : NULL));
    return pz_transducer_read(e, name, tr);
}

double pz_rule_param(const hda_rule *r, const char *key, double dflt)
{
    return r ? pz_host->rule_number(r, key, dflt) : dflt;
}

void pz_rule_peak(const hda_rule *r, const hda_design_target *t, double span[2])
{
    const char *def = r ? pz_host->node_scalar(pz_host->node_get(r->params, "peak")) : NULL;
    const int energy = def && !strcmp(def, "energy");
    span[0] = energy ? t->energy_span[0] : t->lobe[0];
    span[1] = energy ? t->energy_span[1] : t->lobe[1];
}

double pz_rule_length(const hda_rule *r, const hda_design_target *t, double len)
{
    if (t->has_peak) {
        double peak[2];
        pz_rule_peak(r, t, peak);
        const double lp = peak[1] - peak[0];
        len = fmin(fmax(len, pz_rule_param(r, "peak_min", 0.2) * lp),
                   pz_rule_param(r, "peak_max", 0.4) * lp);
    } else {
        len = fmin(fmax(len, pz_rule_param(r, "beam_min", 0.1)), pz_rule_param(r, "beam_max", 0.2));
    }
    return fmin(len, 1.0);
}

void pz_rule_span(const hda_rule *r, const hda_design_target *t, double len, double shift,
                  double span[2])
{
    if (t->has_peak) {
        /* Centred on the peak's maximum, shifted by a fraction of the patch
         * length. */
        const double c = t->peak_max + shift * len;
        span[0] = c - 0.5 * len;
        span[1] = c + 0.5 * len;
    } else {
        /* From near the root: starts spread over [0, root_max]. */
        const double root = pz_rule_param(r, "root_max", 0.1);
        const double start = root * fmin(fmax(0.6 + 2.7 * shift, 0.0), 1.0);
        span[0] = start;
        span[1] = start + len;
    }
    if (span[0] < 0) {
        span[1] -= span[0];
        span[0] = 0;
    }
    if (span[1] > 1) {
        span[0] -= span[1] - 1;
        span[1] = 1;
    }
    span[0] = fmax(span[0], 0);
}

hda_rule_status pz_rule_coverage(const hda_rule *r, const hda_design_target *tg,
                                 const double sp[2], char *msg, size_t len)
{
    const double l = sp[1] - sp[0];
    if (tg->has_peak) {
        double peak[2];
        pz_rule_peak(r, tg, peak);
        const double lp = peak[1] - peak[0];
        const double cover = lp > 0 ? fmax(0, fmin(sp[1], peak[1]) - fmax(sp[0], peak[0])) / lp : 0;
        const double lo = pz_rule_param(r, "peak_min", 0.2), hi = pz_rule_param(r, "peak_max", 0.4);
        const int ok = cover >= lo * (1 - 1e-9) && cover <= hi * (1 + 1e-9);
        snprintf(msg, len,
                 "mode %d: x/L %.3f-%.3f covers %.0f %% of its peak %.3f-%.3f (want %.0f-%.0f %%)",
                 tg->mode, sp[0], sp[1], 100 * cover, peak[0], peak[1], 100 * lo, 100 * hi);
        return ok ? HDA_RULE_PASS : HDA_RULE_FAIL;
    }
    const double lo = pz_rule_param(r, "beam_min", 0.1), hi = pz_rule_param(r, "beam_max", 0.2);
    const double root = pz_rule_param(r, "root_max", 0.1);
    const int ok = l >= lo * (1 - 1e-9) && l <= hi * (1 + 1e-9) && sp[0] <= root + 1e-9;
    snprintf(msg, len,
             "mode %d has no strain-energy peak: x/L %.3f-%.3f covers %.0f %% of the beam "
             "from %.3f (want %.0f-%.0f %% from at most %.2f)",
             tg->mode, sp[0], sp[1], 100 * l, sp[0], 100 * lo, 100 * hi, root);
    return ok ? HDA_RULE_PASS : HDA_RULE_FAIL;
}

/* Room for n transducer names in s->tr; HDA_OK or HDA_ENOMEM. */
static int tr_room(pz_state *s, int n)
{
    pz_name *t = realloc(s->tr, (size_t)(n > 0 ? n : 1) * sizeof *t);
    if (!t)
        return pz_host->error(HDA_ENOMEM, "out of memory for the %s transducers", s->method);
    s->tr = t;
    return HDA_OK;
}

void pz_block_clear(pz_state *s)
{
    free(s->tr);
    memset(s, 0, sizeof *s);
}

int pz_block_parse(pz_state *s, const hda_config *cfg, hda_node node, const char *method,
                   const char *const *keys)
{
    const hda_host *h = pz_host;
    pz_block_clear(s);
    s->method = method;
    s->node = node;
    s->amp = (pz_amp){1, 0, 1, 0, 0};
    s->shift_bound = PZ_SHIFT_BOUND;
    int rc;
    if (h->node_kind(node) == HDA_NODE_NONE) {
        if ((rc = tr_room(s, 1)))
            return rc;
        snprintf(s->tr[0], sizeof s->tr[0], "P-876.A12");
        s->ntr = 1;
        s->tr_default = 1;
    } else {
        if ((rc = h->node_check_keys(node, keys)) ||
            (rc = h->cfg_number(node, "max_shift", HDA_DIM_NONE, HDA_POSITIVE, &s->shift_bound)))
            return rc;
        if (s->shift_bound >= 1)
            return h->node_error(h->node_get(node, "max_shift"), "max_shift is a fraction of the "
                                                                 "target frequency, below 1");
        hda_node t = h->node_get(node, "transducers");
        const int n = h->node_kind(t) == HDA_NODE_SEQ ? h->node_len(t) : 0;
        if ((rc = tr_room(s, n > 1 ? n : 1)))
            return rc;
        if (h->node_kind(t) == HDA_NODE_SCALAR) {
            snprintf(s->tr[0], sizeof s->tr[0], "%s", h->node_scalar(t));
            s->ntr = 1;
        } else if (h->node_kind(t) == HDA_NODE_NONE) {
            snprintf(s->tr[0], sizeof s->tr[0], "P-876.A12");
            s->ntr = 1;
            s->tr_default = 1;
        } else if (n < 1) {
            return h->node_error(t, "expected at least one transducer name");
        }
        for (int k = 0; k < n; k++) {
            const char *name = h->node_scalar(h->node_at(t, k));
            if (!name)
                return h->node_error(h->node_at(t, k), "expected a transducer name");
            snprintf(s->tr[k], sizeof s->tr[k], "%s", name);
            s->ntr = k + 1;
        }
        hda_node a = h->node_get(node, "amplifier");
        if (h->node_kind(a) != HDA_NODE_NONE && (rc = pz_amp_read(a, &s->amp)))
            return rc;
    }
    /* Every named transducer must read, now rather than per candidate. */
    for (int k = 0; k < s->ntr; k++) {
        pz_transducer tr = {0};
        hda_node at = h->node_kind(node) == HDA_NODE_NONE ? node : h->node_get(node, "transducers");
        if ((rc = pz_transducer_by_name(cfg, at, s->tr[k], &tr)))
            return rc;
        if (k == 0)
            s->budget_kg = pz_transducer_mass(&tr);
    }
    s->parsed = 1;
    return HDA_OK;
}

int pz_block_names(const pz_state *s, const hda_config *cfg, pz_name **out, int *n)
{
    *out = NULL;
    *n = 0;
    const char *all = pz_host->library_transducer_names(cfg->lib);
    int nall = 1;
    for (const char *c = all; c && *c; c++)
        nall += *c == ',';
    pz_name *names = malloc((size_t)(s->ntr + nall) * sizeof *names);
    if (!names)
        return pz_host->error(HDA_ENOMEM, "out of memory proposing %s patches", s->method);
    int nnames = 0;
    for (int k = 0; k < s->ntr; k++)
        snprintf(names[nnames++], sizeof names[0], "%s", s->tr[k]);
    if (s->tr_default) {
        pz_transducer tr0 = {0};
        int rc = pz_transducer_by_name(cfg, s->node, s->tr[0], &tr0);
        if (rc) {
            free(names);
            return rc;
        }
        while ((s->every_default || tr0.width > cfg->beam.width * (1 + 1e-12)) && all && *all &&
               nnames < s->ntr + nall) {
            size_t len = strcspn(all, ",");
            if (len > 0 && len < sizeof names[0] && strncmp(all, s->tr[0], len)) {
                memcpy(names[nnames], all, len);
                names[nnames++][len] = '\0';
            }
            all += len;
            all += strspn(all, ", ");
        }
    }
    *out = names;
    *n = nnames;
    return HDA_OK;
}
