/* The `--json` documents of analyze, modes, frf, design, verify and recommend,
 * written here alone so that the CLI and in-process callers (the Python
 * package) get the same bytes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include "hda/hda.h"
#include "hda/design.h"
#include "hda/document.h"

void hda_json_string(FILE *out, const char *s)
{
    fputc('"', out);
    for (const unsigned char *p = (const unsigned char *)s; p && *p; p++) {
        switch (*p) {
        case '"': fputs("\\\"", out); break;
        case '\\': fputs("\\\\", out); break;
        case '\n': fputs("\\n", out); break;
        case '\t': fputs("\\t", out); break;
        case '\r': fputs("\\r", out); break;
        default:
            if (*p < 0x20)
                fprintf(out, "\\u%04x", *p);
            else
                fputc(*p, out);
        }
    }
    fputc('"', out);
}

void hda_json_rule_outcome(FILE *out, const hda_rule_outcome *o, int section)
{
    fputs("{\"id\": ", out);
    hda_json_string(out, o->rule->id);
    if (section) {
        fputs(", \"section\": ", out);
        hda_json_string(out, o->rule->section);
    }
    /* The severity says whether a failure makes the exit status 1 (error)
     * or is only reported (warning), as the rulebook grades it. */
    fprintf(out, ", \"severity\": \"%s\", \"status\": \"%s\"", o->rule->error ? "error" : "warning",
            hda_rule_status_name(o->status));
    if (o->patch >= 0)
        fprintf(out, ", \"patch\": %d", o->patch + 1);
    fputs(", \"message\": ", out);
    hda_json_string(out, o->message);
    fputc('}', out);
}

void hda_json_over_temperature(FILE *out, const double *t, const hda_half_power *hp,
                               const unsigned char *ok, int n)
{
    /* One object per temperature: a point without a peak has no loss
     * factor, and a key that does not apply is absent, never null. */
    fputs("\"over_temperature\": {\"points\": [", out);
    for (int k = 0; k < n; k++) {
        hda_print(out, "%s{\"temperature_c\": %.6g", k ? ", " : "", t[k] - 273.15);
        if (ok[k])
            hda_print(out, ", \"half_power\": %.6g, \"peak_hz\": %.9g}", hp[k].eta,
                      hp[k].f_peak);
        else
            fputs(", \"note\": \"no peak in the mode's band\"}", out);
    }
    int at;
    const double worst = hda_worst_over_temperature(n, hp, ok, &at);
    hda_print(out, "], \"worst\": %.6g, \"worst_temperature_c\": %.6g}", worst, t[at] - 273.15);
}

/* ---- analyze --------------------------------------------------------------- */

int hda_document_analyze(FILE *out, hda_analysis *an)
{
    hda_model *m = hda_analysis_model(an);
    const hda_analysis_result *res = hda_analysis_result_of(an);
    int rc = HDA_OK;
    fputs("{\"modes\": [", out);
    for (int r = 1; r <= res->nmodes; r++) {
        const hda_mode_result *mr = &res->mode[r - 1];
        hda_print(out, "%s\n  {\"index\": %d, \"kind\": \"bending\", \"frequency_hz\": %.9g, "
                  "\"bare_frequency_hz\": %.9g, \"delta_f_hz\": %.6g, \"loss_factor\": "
                  "{\"mse\": %.6g", r > 1 ? "," : "", r, mr->f, mr->f_bare, mr->f - mr->f_bare,
                  mr->mse);
        if (mr->has_complex)
            hda_print(out, ", \"complex\": %.6g", mr->complex_eta);
        if (mr->has_hp)
            hda_print(out, ", \"half_power\": %.6g", mr->hp.eta);
        fputs("}", out);
        if (mr->has_complex)
            hda_print(out, ", \"complex_frequency_hz\": %.9g", mr->f_complex);
        if (mr->has_hp)
            hda_print(out, ", \"peak_hz\": %.9g, \"half_power_peak_hz\": %.9g", mr->hp.f_peak,
                      mr->hp.f_peak);
        const double *t;
        const hda_half_power *hp;
        const unsigned char *ok;
        const int nt = hda_analysis_over_temperature(an, r, &t, &hp, &ok);
        if (nt) {
            fputs(", ", out);
            hda_json_over_temperature(out, t, hp, ok, nt);
        }
        fputs(", \"energy\": {", out);
        for (int k = 0; k < res->nlayer_names; k++) {
            fprintf(out, "%s", k ? ", " : "");
            hda_json_string(out, res->layer_name[k]);
            hda_print_named(out, "energy", ": %.6g", mr->energy[k]);
        }
        fputs("}}", out);
    }
    hda_print(out, "],\n \"mass\": {\"beam_kg\": %.6g, \"patches_kg\": [", m->beam_mass);
    for (int p = 0; p < m->npatch; p++)
        hda_print_named(out, "patches_kg", "%s%.6g", p ? ", " : "", m->patch[p].mass);
    fputs("]}", out);
    if (m->npatch) {
        fputs(",\n \"patches\": [", out);
        for (int p = 0; p < m->npatch && !rc; p++) {
            hda_patch *pt = &m->patch[p];
            fprintf(out, "%s\n  {\"method\": ", p ? "," : "");
            hda_json_string(out, pt->method->name);
            hda_print(out, ", \"span\": [%.6g, %.6g], \"mass_kg\": %.6g", pt->span[0],
                      pt->span[1], pt->mass);
            if (pt->method->patch_report) {
                fputs(", ", out);
                rc = pt->method->patch_report(pt->method_state, pt, m, out, 1);
            }
            fputc('}', out);
        }
        fputs("]", out);
    }
    fputs("}\n", out);
    return rc;
}

/* ---- modes ----------------------------------------------------------------- */

int hda_mode_table_solve(const hda_model *m, int nmodes, hda_peak_def def, hda_mode_table *t)
{
    memset(t, 0, sizeof *t);
    if (!nmodes)
        nmodes = m->cfg->analysis.modes;
    /* The moduli are evaluated at the first mode's own frequency (they matter
     * only with frequency-dependent cores; `hda analyze` iterates per mode). */
    double f1 = 0;
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    int rc = phi ? hda_mode_at_own_frequency(m, 1, 0, &f1, phi)
                 : hda_error(HDA_ENOMEM, "out of memory");
    if (!rc)
        rc = hda_modes_solve(m, f1, nmodes, &t->modes);
    free(phi);
    if (rc)
        return rc;
    const hda_modes *md = t->modes;
    t->lobes = calloc((size_t)md->n, sizeof *t->lobes);
    t->nlobes = calloc((size_t)md->n, sizeof *t->nlobes);
    if (!t->lobes || !t->nlobes)
        return hda_error(HDA_ENOMEM, "out of memory");
    for (int i = 0; !rc && i < md->n; i++)
        if (md->kind[i] == HDA_MODE_BENDING)
            rc = hda_mode_lobes(m, md->f_ref, md->phi + (size_t)i * m->ndof, def,
                                m->cfg->analysis.peak_energy, &t->lobes[i], &t->nlobes[i]);
    return rc;
}

void hda_mode_table_free(hda_mode_table *t)
{
    for (int i = 0; t->modes && t->lobes && i < t->modes->n; i++)
        free(t->lobes[i]);
    free(t->lobes);
    free(t->nlobes);
    hda_modes_free(t->modes);
    memset(t, 0, sizeof *t);
}

void hda_document_modes(FILE *out, const hda_mode_table *t)
{
    const hda_modes *md = t->modes;
    fputs("{\"modes\": [", out);
    int index = 0;
    for (int i = 0; i < md->n; i++) {
        const hda_lobe *lobes = t->lobes[i];
        const int nl = t->nlobes[i];
        fprintf(out, "%s\n  {", i ? "," : "");
        if (md->kind[i] == HDA_MODE_BENDING)
            fprintf(out, "\"index\": %d, ", ++index);
        hda_print(out, "\"kind\": \"%s\", \"frequency_hz\": %.9g", hda_mode_kind_name(md->kind[i]),
                  md->freq_hz[i]);
        if (md->kind[i] == HDA_MODE_BENDING && lobes) {
            fputs(", \"lobes\": [", out);
            for (int k = 0; k < nl; k++) {
                const hda_lobe *lb = &lobes[k];
                hda_print(out, "%s{\"span\": [%.6g, %.6g], \"max_at\": %.6g, \"energy\": %.6g, "
                          "\"boundary\": %s}", k ? ", " : "", lb->x0, lb->x1, lb->x_max,
                          lb->energy, lb->boundary ? "true" : "false");
            }
            fputs("], \"peaks\": [", out);
            int first = 1;
            for (int rank = 1; rank <= nl; rank++)
                for (int k = 0; k < nl; k++) {
                    const hda_lobe *lb = &lobes[k];
                    if (lb->boundary || lb->rank != rank)
                        continue;
                    hda_print(out, "%s{\"rank\": %d, \"span\": [%.6g, %.6g], \"max_at\": %.6g, "
                              "\"energy\": %.6g}", first ? "" : ", ", rank, lb->peak[0],
                              lb->peak[1], lb->x_max, lb->energy);
                    first = 0;
                }
            fputc(']', out);
        }
        fputc('}', out);
    }
    fputs("]}\n", out);
}

/* ---- frf ------------------------------------------------------------------- */

void hda_frf_log_grid(double lo, double hi, int n, double *f)
{
    for (int k = 0; k < n; k++)
        f[k] = n > 1 ? lo * pow(hi / lo, (double)k / (n - 1)) : lo;
}

int hda_frf_response(const hda_model *m, int closed, int n, const double *f, double complex *H)
{
    const double L = m->cfg->beam.length;
    int rc = hda_frf_point(m, closed, m->cfg->analysis.force_at * L,
                           m->cfg->analysis.response_at * L, n, f, H);
    for (int k = 0; !rc && k < n; k++)
        if (!isfinite(cabs(H[k])))
            rc = hda_error(HDA_ENUMERIC, "the response at %g Hz is not finite", f[k]);
    return rc;
}

void hda_document_frf_curve(FILE *out, int n, const double *f, const double complex *H)
{
    fputs("{\"frf\": [", out);
    for (int k = 0; k < n; k++)
        hda_print(out, "%s\n  {\"frequency_hz\": %.9g, \"magnitude_m_per_n\": %.9g, "
                  "\"phase_deg\": %.6g}", k ? "," : "", f[k], cabs(H[k]),
                  carg(H[k]) * 180 / M_PI);
    fputs("]", out);
}

void hda_document_frf(FILE *out, int n, const double *f, const double complex *H)
{
    hda_document_frf_curve(out, n, f, H);
    fputs("}\n", out);
}

/* ---- design, verify, recommend --------------------------------------------- */

static void rules_json(FILE *out, const hda_design *d)
{
    fputs("\"rules\": [", out);
    for (int i = 0; i < d->noutcome; i++) {
        fputs(i ? ",\n  " : "\n  ", out);
        hda_json_rule_outcome(out, &d->outcome[i], 1);
    }
    fputs("]", out);
}

/* One layout entry's candidates: each method's best for the target. */
static void candidates_json(FILE *out, const hda_target_result *tr)
{
    fputs(", \"candidates\": [", out);
    for (int k = 0; k < tr->nmethod; k++) {
        const hda_method_best *b = &tr->best[k];
        fprintf(out, "%s{\"method\": ", k ? ", " : "");
        hda_json_string(out, b->method->name);
        fprintf(out, ", \"evaluated\": %d, \"chosen\": %s", b->evaluated,
                k == tr->chosen ? "true" : "false");
        if (b->ok)
            hda_print(out, ", \"eta\": %.6g", b->eta);
        else {
            fputs(", \"why\": ", out);
            hda_json_string(out, b->why);
        }
        fputc('}', out);
    }
    fputc(']', out);
}

/* A layout entry's structured members, copied from the method's own JSON
 * patch report on the layout (the object analyze gives the patch, so one
 * home writes them): "layers", "transducer" and "controller" where the
 * report has them.  A method without a report, or whose report has no
 * controller, gets {"gain_margin"} from the design when its loop has one. */
static int layout_structure_json(FILE *out, const hda_design *d, hda_patch *p,
                                 const hda_target_result *tr)
{
    static const char *const members[] = {"layers", "transducer", "controller"};
    char *text = NULL;
    size_t n = 0;
    hda_doc *doc = NULL;
    int rc = HDA_OK, has_controller = 0;
    if (p->method->patch_report) {
        FILE *rep = open_memstream(&text, &n);
        if (!rep)
            return hda_error(HDA_ENOMEM, "out of memory for a patch report");
        fputc('{', rep);
        rc = p->method->patch_report(p->method_state, p, d->layout, rep, 1);
        fputc('}', rep);
        if (fclose(rep) && !rc)
            rc = hda_error(HDA_ENOMEM, "out of memory for a patch report");
        if (!rc && hda_print_refused())
            rc = HDA_ENUMERIC; /* the refused number is the document's failure */
        /* The report is JSON, which the YAML reader reads; a method whose
         * report does not parse is a plugin error, named. */
        if (!rc && hda_doc_load_string(text, p->method->name, &doc))
            rc = hda_error(HDA_EPLUGIN, "%s: its JSON patch report does not parse: %s",
                           p->method->name, hda_errmsg());
        for (size_t k = 0; !rc && k < sizeof members / sizeof *members; k++) {
            hda_node v = hda_node_get(hda_doc_root(doc), members[k]);
            size_t a, b;
            if (!hda_node_present(v) || hda_node_source_range(v, &a, &b))
                continue;
            fprintf(out, ", \"%s\": %.*s", members[k], (int)(b - a), hda_doc_source(doc, NULL) + a);
            has_controller |= k == 2;
        }
    }
    if (!rc && !has_controller && tr->gain_margin > 0)
        hda_print(out, ", \"controller\": {\"gain_margin\": %.6g}", tr->gain_margin);
    hda_doc_free(doc);
    free(text);
    return rc;
}

static int design_json(FILE *out, hda_design *d, const hda_design_temps *dt, double seconds)
{
    const double L = d->cfg->beam.length;
    int rc = HDA_OK;
    fputs("{\"modes\": [", out);
    int first = 1;
    for (int t = d->ntarget - 1; t >= 0; t--) {
        const hda_target_result *tr = &d->result[t];
        hda_print(out, "%s\n  {\"index\": %d, \"kind\": \"bending\", \"bare_frequency_hz\": %.9g, "
                  "\"frequency_hz\": %.9g, \"bare_loss_factor\": %.6g", first ? "" : ",", tr->mode,
                  tr->f_bare, tr->f_layout, tr->eta_bare);
        const hda_method *pm = tr->patch >= 0 ? d->layout->patch[tr->patch].method : NULL;
        if (tr->has_hybrid && pm && pm->merit_name)
            hda_print(out, ", \"peak_hz\": %.9g, \"loss_factor\": {\"figure_of_merit\": %.6g}"
                      ", \"figure_of_merit\": \"%s\"", tr->f_hybrid, tr->eta_hybrid,
                      pm->merit_name);
        else if (tr->has_hybrid)
            hda_print(out, ", \"peak_hz\": %.9g, \"loss_factor\": {\"half_power\": %.6g}",
                      tr->f_hybrid, tr->eta_hybrid);
        fputc('}', out);
        first = 0;
    }
    hda_print(out, "],\n \"mass\": {\"beam_kg\": %.6g, \"patches_kg\": [", d->layout->beam_mass);
    for (int p = 0; p < d->layout->npatch; p++)
        hda_print_named(out, "patches_kg", "%s%.6g", p ? ", " : "", d->layout->patch[p].mass);
    fputs("]},\n \"layout\": [", out);
    first = 1;
    for (int t = 0; t < d->ntarget && !rc; t++) {
        const hda_target_result *tr = &d->result[t];
        if (tr->patch < 0)
            continue;
        hda_patch *p = &d->layout->patch[tr->patch];
        char desc[256] = "";
        if (p->method->patch_describe)
            p->method->patch_describe(p->method_state, p->state, desc, sizeof desc);
        fprintf(out, "%s\n  {\"mode\": %d, \"method\": ", first ? "" : ",", tr->mode);
        hda_json_string(out, p->method->name);
        hda_print(out, ", \"span\": [%.6g, %.6g], \"span_m\": [%.6g, %.6g], \"mass_kg\": %.6g",
                  p->span[0], p->span[1], L * p->span[0], L * p->span[1], p->mass);
        if (tr->eta_alone > 0)
            hda_print(out, ", \"eta_alone\": %.6g", tr->eta_alone);
        hda_print(out, ", \"frequency_hz\": %.9g, \"delta_f_hz\": %.6g", tr->f_layout,
                  tr->f_layout - tr->f_bare);
        if (tr->has_hybrid)
            hda_print(out, ", \"eta_hybrid\": %.6g, \"peak_hz\": %.9g", tr->eta_hybrid,
                      tr->f_hybrid);
        if (tr->a_max > 0)
            hda_print(out, ", \"a_max_m\": %.6g", tr->a_max);
        if (dt->n[t]) {
            fputs(", ", out);
            hda_json_over_temperature(out, dt->t, dt->hp[t], dt->ok[t], dt->n[t]);
        }
        if (d->kind == 0 && tr->chosen >= 0 && *tr->best[tr->chosen].placed) {
            fputs(", \"placed\": ", out);
            hda_json_string(out, tr->best[tr->chosen].placed);
        }
        fputs(", \"description\": ", out);
        hda_json_string(out, desc);
        if (!rc)
            rc = layout_structure_json(out, d, p, tr);
        if (d->kind == 0)
            candidates_json(out, tr);
        fputc('}', out);
        first = 0;
    }
    fputs("],\n ", out);
    rules_json(out, d);
    if (d->kind == 0)
        hda_print(out, ",\n \"evaluated\": %d, \"seconds\": %.4f", d->evaluated, seconds);
    fputs("}\n", out);
    return rc;
}

int hda_document_design(FILE *out, hda_design *d, double seconds)
{
    hda_design_temps *dt = calloc(1, sizeof *dt);
    if (!dt)
        return hda_error(HDA_ENOMEM, "out of memory for the temperature range");
    int rc = hda_design_temps_of(d, dt);
    if (!rc)
        rc = design_json(out, d, dt, seconds);
    free(dt);
    return rc;
}

void hda_document_recommend(FILE *out, const hda_design *d)
{
    fputs("{\"targets\": [", out);
    for (int t = 0; t < d->ntarget; t++) {
        const hda_design_target *tg = &d->target[t];
        hda_print(out, "%s\n  {\"mode\": %d, \"frequency_hz\": %.9g, \"has_peak\": %s, "
                  "\"lobe\": [%.6g, %.6g], \"energy_span\": [%.6g, %.6g], \"peak_max\": "
                  "%.6g, \"budget_kg\": %.6g, \"proposals\": [", t ? "," : "", tg->mode,
                  tg->f_hz, tg->has_peak ? "true" : "false", tg->lobe[0], tg->lobe[1],
                  tg->energy_span[0], tg->energy_span[1], tg->peak_max, tg->budget_kg);
        int any = 0;
        for (int k = 0; k < d->nmethods; k++)
            for (int i = 0; i < hda_design_cands(d, t, k)->n; i++) {
                const hda_candidate *c = &hda_design_cands(d, t, k)->c[i];
                fprintf(out, "%s{\"method\": ", any++ ? ", " : "");
                hda_json_string(out, d->cand_method[k]->name);
                hda_print(out, ", \"span\": [%.6g, %.6g], \"mass_kg\": %.6g, \"summary\": ",
                          c->span[0], c->span[1], c->mass_kg);
                hda_json_string(out, c->summary);
                fputc('}', out);
            }
        fputs("]}", out);
    }
    fputs("],\n ", out);
    rules_json(out, d);
    fputs("}\n", out);
}

/* ---- hda_document_json ----------------------------------------------------- */

/* The options of one call, as options_json gives them. */
typedef struct doc_opts {
    long modes, points, jobs;
    hda_peak_def peaks;
    int has_peaks, open, has_band;
    double band[2];
    int nfreq;
    double *freq; /* frequencies_hz, owned */
} doc_opts;

/* Reads options_json into o, refusing a key that command does not take. */
static int doc_opts_parse(const char *command, const char *options_json, doc_opts *o)
{
    static const char *const analyze_keys[] = {"modes", NULL};
    static const char *const modes_keys[] = {"modes", "peaks", NULL};
    static const char *const frf_keys[] = {"points", "band", "open", "frequencies_hz", NULL};
    static const char *const design_keys[] = {"jobs", NULL};
    static const char *const no_keys[] = {NULL};
    memset(o, 0, sizeof *o);
    o->points = 400;
    if (!options_json)
        return HDA_OK;
    const char *const *keys = !strcmp(command, "analyze") ? analyze_keys
                              : !strcmp(command, "modes") ? modes_keys
                              : !strcmp(command, "frf")   ? frf_keys
                              : !strcmp(command, "design") ? design_keys
                                                           : no_keys;
    hda_doc *doc;
    int rc = hda_doc_load_string(options_json, "options", &doc);
    if (rc)
        return rc;
    hda_node root = hda_doc_root(doc);
    if (!hda_node_present(root)) {
        hda_doc_free(doc);
        return HDA_OK;
    }
    if ((rc = hda_node_expect_map(root, "the options")) || (rc = hda_node_check_keys(root, keys)))
        goto done;
    long v;
    const char *s = NULL;
    if (!(rc = hda_cfg_int(root, "modes", 0, &v)) && hda_node_present(hda_node_get(root, "modes"))) {
        if (v < 1 || v > HDA_MAX_MODES)
            rc = hda_node_error(hda_node_get(root, "modes"), "expected a whole number from 1 "
                                "to %d, got %ld", HDA_MAX_MODES, v);
        o->modes = v;
    }
    if (!rc && !(rc = hda_cfg_int(root, "points", 0, &v)) &&
        hda_node_present(hda_node_get(root, "points"))) {
        if (v < 2 || v > HDA_DOCUMENT_MAX_POINTS)
            rc = hda_node_error(hda_node_get(root, "points"), "expected a whole number "
                                "from 2 to %d, got %ld", HDA_DOCUMENT_MAX_POINTS, v);
        o->points = v;
    }
    if (!rc && !(rc = hda_cfg_int(root, "jobs", 0, &v)) &&
        hda_node_present(hda_node_get(root, "jobs"))) {
        if (v < 1 || v > HDA_MAX_JOBS)
            rc = hda_node_error(hda_node_get(root, "jobs"), "expected a whole number from 1 "
                                "to %d, got %ld", HDA_MAX_JOBS, v);
        o->jobs = v;
    }
    if (!rc && !(rc = hda_cfg_string(root, "peaks", 0, &s)) && s) {
        o->has_peaks = 1;
        if (!strcmp(s, "lobe"))
            o->peaks = HDA_PEAK_LOBE;
        else if (!strcmp(s, "energy"))
            o->peaks = HDA_PEAK_ENERGY;
        else
            rc = hda_node_error(hda_node_get(root, "peaks"), "expected lobe or energy, "
                                "got '%s'", s);
    }
    if (!rc)
        rc = hda_cfg_bool(root, "open", 0, &o->open);
    hda_node band = hda_node_get(root, "band");
    if (!rc && hda_node_present(band)) {
        if (hda_node_kind_of(band) != HDA_NODE_SEQ || hda_node_len(band) != 2)
            rc = hda_node_error(band, "expected two frequencies [LO, HI]");
        for (int k = 0; !rc && k < 2; k++)
            rc = hda_node_number_in(hda_node_at(band, k), HDA_RANGE_FREQUENCY, 0, &o->band[k]);
        if (!rc && !(o->band[1] > o->band[0]))
            rc = hda_node_error(band, "%g Hz is not below %g Hz", o->band[0], o->band[1]);
        o->has_band = 1;
    }
    hda_node fq = hda_node_get(root, "frequencies_hz");
    if (!rc && hda_node_present(fq)) {
        const int n = hda_node_kind_of(fq) == HDA_NODE_SEQ ? hda_node_len(fq) : 0;
        if (n < 1 || n > HDA_DOCUMENT_MAX_POINTS)
            rc = hda_node_error(fq, "expected a list of 1 to %d frequencies",
                                HDA_DOCUMENT_MAX_POINTS);
        else if (!(o->freq = malloc((size_t)n * sizeof *o->freq)))
            rc = hda_error(HDA_ENOMEM, "out of memory for %d frequencies", n);
        for (int k = 0; !rc && k < n; k++)
            rc = hda_node_number_in(hda_node_at(fq, k), HDA_RANGE_FREQUENCY, 0, &o->freq[k]);
        o->nfreq = n;
    }
done:
    hda_doc_free(doc);
    return rc;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Writes command's document of cfg to out. */
static int document_of(const char *command, hda_config *cfg, const hda_plugins *plugins,
                       const char *datadir, const doc_opts *o, FILE *out)
{
    int rc = HDA_OK;
    if (!strcmp(command, "analyze")) {
        hda_analysis *an = NULL;
        hda_analysis_opts ao = hda_analysis_defaults();
        ao.modes = (int)o->modes;
        ao.progress = NULL;
        if (!(rc = hda_analysis_new(cfg, plugins, &ao, &an)) && !(rc = hda_analysis_run(an)))
            rc = hda_document_analyze(out, an);
        hda_analysis_free(an);
        return rc;
    }
    if (!strcmp(command, "design") || !strcmp(command, "verify") || !strcmp(command, "recommend")) {
        hda_design *d = NULL;
        const double t0 = now();
        if (command[0] == 'd' && cfg->npatch > 0) {
            /* A given patches: block is validated as design does. */
            hda_model *given = NULL;
            if ((rc = hda_model_from_config_subset(cfg, plugins, NULL, 1, &given)))
                return rc;
            hda_model_free(given);
        }
        rc = command[0] == 'd'   ? hda_design_run_jobs(cfg, plugins, datadir, (int)o->jobs, &d)
             : command[0] == 'v' ? hda_verify_run(cfg, plugins, datadir, &d)
                                 : hda_recommend_run(cfg, plugins, datadir, &d);
        if (!rc && command[0] == 'r')
            hda_document_recommend(out, d);
        else if (!rc && !(rc = hda_document_design(out, d, now() - t0)) && hda_design_failures(d))
            rc = HDA_ERULES;
        hda_design_free(d);
        return rc;
    }
    hda_model *m = NULL;
    if ((rc = hda_model_from_config_subset(cfg, plugins, NULL, 1, &m)))
        return rc;
    if (!strcmp(command, "modes")) {
        hda_mode_table t;
        if (!(rc = hda_mode_table_solve(m, (int)o->modes, o->has_peaks ? o->peaks
                                                                        : cfg->analysis.peak_def, &t)))
            hda_document_modes(out, &t);
        hda_mode_table_free(&t);
    } else {
        const int n = o->nfreq ? o->nfreq : (int)o->points;
        double *f = o->nfreq ? o->freq : malloc((size_t)n * sizeof *f);
        double complex *H = malloc((size_t)n * sizeof *H);
        if (!f || !H)
            rc = hda_error(HDA_ENOMEM, "out of memory for %d points", n);
        if (!rc && !o->nfreq)
            hda_frf_log_grid(o->has_band ? o->band[0] : cfg->analysis.band[0],
                             o->has_band ? o->band[1] : cfg->analysis.band[1], n, f);
        if (!rc && !(rc = hda_frf_response(m, !o->open, n, f, H)))
            hda_document_frf(out, n, f, H);
        if (!o->nfreq)
            free(f);
        free(H);
    }
    hda_model_free(m);
    return rc;
}

/* Loads each entry of the colon-separated path: a file as `hda --plugin`
 * loads one (its failure fails the call), a directory as --plugin-dir does. */
static int load_plugins(hda_plugins *set, const char *path)
{
    char *copy = strdup(path);
    if (!copy)
        return hda_error(HDA_ENOMEM, "out of memory for the plugin path");
    int rc = HDA_OK;
    char *save = NULL;
    for (char *e = strtok_r(copy, ":", &save); e && !rc; e = strtok_r(NULL, ":", &save)) {
        struct stat st;
        rc = !stat(e, &st) && S_ISREG(st.st_mode) ? hda_plugins_load_file(set, e)
                                                  : hda_plugins_load_dirs(set, e);
    }
    free(copy);
    return rc;
}

int hda_document_json(const char *command, const char *config_file, const char *config_text,
                      const char *datadir, const char *plugin_path, const char *options_json,
                      char **json_out, size_t *len)
{
    static const char *const commands[] = {"analyze", "modes", "frf", "design", "verify",
                                           "recommend", NULL};
    *json_out = NULL;
    if (len)
        *len = 0;
    int known = 0;
    for (int k = 0; command && commands[k]; k++)
        known |= !strcmp(command, commands[k]);
    if (!known)
        return hda_error(HDA_EINPUT, "unknown document '%s' (expected analyze, modes, frf, design, "
                         "verify or recommend)", command ? command : "(null)");
    if (!config_text && !config_file)
        return hda_error(HDA_EINPUT, "no config given");
    doc_opts o;
    int rc = doc_opts_parse(command, options_json, &o);
    hda_plugins plugins = {0};
    hda_config *cfg = NULL;
    if (!rc && plugin_path && *plugin_path)
        rc = load_plugins(&plugins, plugin_path);
    if (!rc)
        rc = config_text ? hda_config_load_string(config_text, config_file ? config_file : "<string>",
                                                  datadir, &cfg)
                         : hda_config_load(config_file, datadir, &cfg);
    char *buf = NULL;
    size_t n = 0;
    FILE *out = NULL;
    if (!rc && !(out = open_memstream(&buf, &n)))
        rc = hda_error(HDA_ENOMEM, "out of memory for the document");
    if (!rc) {
        hda_print_reset();
        /* OpenBLAS at one thread, as the hda command holds it for its whole
         * run: its split of a call changes the rounding, and the document
         * must be the command's to the last digit. */
        hda_blas_serial_begin();
        rc = document_of(command, cfg, &plugins, datadir, &o, out);
        hda_blas_serial_end();
        /* A number refused by hda_print fails the document, as it fails
         * the command: no document with a number missing. */
        if (hda_print_refused() && (!rc || rc == HDA_ERULES))
            rc = hda_error(HDA_ENUMERIC, "%s", hda_print_refused());
    }
    if (out && fclose(out) && (!rc || rc == HDA_ERULES))
        rc = hda_error(HDA_ENOMEM, "out of memory for the document");
    if (!rc || rc == HDA_ERULES) {
        *json_out = buf;
        if (len)
            *len = n;
    } else {
        free(buf);
    }
    hda_config_free(cfg);
    hda_plugins_unload(&plugins);
    free(o.freq);
    return rc;
}
