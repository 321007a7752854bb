/* The CLD plugin in the design ABI: design.methods.cld and its errors, the
 * candidates it proposes on the paper's cantilever (coverage rule, h_v >= h_c,
 * mass budget), its three rule kinds on good and bad layouts, and a design
 * with cld alone. */
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

/* The rule functions are plain C: compile them in as an independent check of
 * the proposals; the patch layout is the plugin's private header's. */
#include "../../plugins/cld/cld.h"
#include "../../plugins/sandwich/cld_rules.c"

static hda_plugins plugins;
static const hda_method *cld;
static void *cld_state_ptr;
static int have_piezo;

/* ---- Helpers ---------------------------------------------------------- */

static hda_config *load(const char *yaml)
{
    hda_config *cfg = NULL;
    int rc = hda_config_load_string(yaml, "t.yaml", unit_datadir(), &cfg);
    if (rc)
        fprintf(stderr, "  unexpected failure: %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    return cfg;
}

/* The paper's beam (THEORY §8) with a design block and patches given as text. */
static char *beam(const char *design, const char *patches)
{
    static char buf[4096];
    snprintf(buf, sizeof buf,
             "hda: 1\nname: t\n"
             "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, "
             "boundary: clamped-free}\n"
             "mesh: {elements: 120}\n"
             "analysis: {modes: 4, temperature: 20 degC, force_at: 0.02, response_at: 1.0, "
             "band: [1 Hz, 1000 Hz]}\n"
             "%s%s", design, patches ? patches : "");
    return buf;
}

/* Index of the cld method among a design's methods (-1 when absent). */
static int cld_index(const hda_design *d)
{
    for (int k = 0; k < d->nmethods; k++)
        if (!strcmp(d->cand_method[k]->name, "cld"))
            return k;
    return -1;
}

/* The first outcome of rule id for layout patch (-1: layout-wide). */
static const hda_rule_outcome *outcome(const hda_design *d, const char *id, int patch)
{
    for (int i = 0; i < d->noutcome; i++)
        if (!strcmp(d->outcome[i].rule->id, id) && d->outcome[i].patch == patch)
            return &d->outcome[i];
    return NULL;
}

static hda_rule_status status_of(const hda_design *d, const char *id, int patch)
{
    const hda_rule_outcome *o = outcome(d, id, patch);
    if (!o)
        fprintf(stderr, "  no outcome of %s for patch %d\n", id, patch);
    CU_ASSERT_PTR_NOT_NULL_FATAL(o);
    return o->status;
}

/* Runs a cld kind's check on the verified layout d directly (the raw PASS /
 * FAIL / NA, before the engine turns a warning rule's FAIL into warn). */
static hda_rule_result check_kind(const hda_design *d, const char *kind, int patch)
{
    const hda_rule_kind *k = NULL;
    for (const hda_rule_kind *r = cld->rule_kinds; r && r->name; r++)
        if (!strcmp(r->name, kind))
            k = r;
    CU_ASSERT_PTR_NOT_NULL_FATAL(k);
    hda_rule_ctx ctx = {d->cfg, d->rules, d->bare, d->ntarget, d->target, d->layout,
                        d->patch_target, d};
    hda_rule_result r = {HDA_RULE_NA, ""};
    CU_ASSERT_EQUAL(k->check(cld_state_ptr, &ctx, hda_rulebook_kind(d->rules, kind), patch, &r),
                    HDA_OK);
    return r;
}

/* The coverage rule's verdict on a span, computed here from the rulebook's
 * parameters with the plugin's rule function, as an independent check. */
static int covers_by_rule(const hda_design *d, const hda_design_target *t, const double span[2])
{
    const hda_rule *r = hda_rulebook_kind(d->rules, "cld-peak-coverage");
    if (!t->has_peak) {
        const double start = hda_rule_number(r, "root_start", 0.06), len = span[1] - span[0];
        return fabs(span[0] - start) < 1e-9 && len >= 0.2 - 1e-9 && len <= 0.3 + 1e-9;
    }
    double peak[2];
    hda_rule_peak(r, t, peak);
    cld_coverage_rule rule = {t->mode == 2 ? hda_rule_number(r, "coverage_mode2", 0)
                                           : hda_rule_number(r, "coverage", 0),
                              hda_rule_number(r, "tolerance", 0),
                              hda_rule_number(r, "centre_tolerance", 0)};
    cld_rule_result res;
    return cld_rule_peak_coverage(span, peak, t->peak_max, &rule, &res) == CLD_RULE_PASS;
}

/* ---- The material library's thicknesses -------------------------------- */

static void test_library_thickness(void)
{
    hda_config *cfg = load(beam("", NULL));
    const char *names[4] = {"ISD113", "ISD112", "C-1002-01", "C-1002-03"};
    const double h[4] = {0.508e-3, 0.254e-3, 0.381e-3, 0.762e-3}; /* paper Table 2 */
    for (int i = 0; i < 4; i++) {
        const hda_material *m = hda_library_material(cfg->lib, names[i]);
        CU_ASSERT_PTR_NOT_NULL_FATAL(m);
        CU_ASSERT_EQUAL(m->nthickness, 1);
        UNIT_REL(m->thickness[0], h[i], 1e-12);
    }
    CU_ASSERT_EQUAL(hda_library_material(cfg->lib, "Al-6082")->nthickness, 0);
    hda_config_free(cfg);
    /* a config's own core may list several; a bad one is located */
    cfg = load("hda: 1\nmaterials:\n  my-core: {model: constant, shear_modulus: 1 MPa, "
               "loss_factor: 1, density: 1000, thickness: [0.1 mm, 0.2 mm]}\n"
               "beam: {length: 1, width: 0.04, thickness: 0.002, material: Al-6082, "
               "boundary: clamped-free}\n");
    const hda_material *m = hda_library_material(cfg->lib, "my-core");
    CU_ASSERT_EQUAL(m->nthickness, 2);
    UNIT_REL(m->thickness[1], 0.2e-3, 1e-12);
    hda_config_free(cfg);
    hda_config *bad = NULL;
    CU_ASSERT_EQUAL(hda_config_load_string("hda: 1\nmaterials:\n  my-core: {model: constant, "
                                           "shear_modulus: 1 MPa, loss_factor: 1, density: "
                                           "1000, thickness: [0.1 mm, -2 mm]}\n",
                                           "t.yaml", unit_datadir(), &bad),
                    HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "t.yaml:3:"));
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "thickness"));
}

/* ---- Proposals on the paper's cantilever -------------------------------- */

/* Every cld candidate of every target of d: the coverage rule, h_v >= h_c,
 * the mass budget, a span inside the beam and a patch as patch_parse makes. */
static void check_candidates(const hda_design *d, int k)
{
    for (int t = 0; t < d->ntarget; t++) {
        const hda_candidates *c = hda_design_cands(d, t, k);
        if (c->n == 0)
            fprintf(stderr, "  no cld candidate for mode %d\n", d->target[t].mode);
        CU_ASSERT(c->n > 0);
        for (int i = 0; i < c->n; i++) {
            const cld_patch *p = c->c[i].patch;
            CU_ASSERT_PTR_NOT_NULL_FATAL(p);
            if (!covers_by_rule(d, &d->target[t], c->c[i].span))
                fprintf(stderr, "  mode %d: %s at %.3f-%.3f breaks the coverage rule\n",
                        d->target[t].mode, c->c[i].summary, c->c[i].span[0], c->c[i].span[1]);
            CU_ASSERT(covers_by_rule(d, &d->target[t], c->c[i].span));
            CU_ASSERT(p->core.thickness >= p->constraining.thickness * (1 - 1e-12));
            if (d->budget_kg > 0)
                CU_ASSERT(c->c[i].mass_kg <= d->budget_kg * (1 + 1e-12));
            CU_ASSERT(c->c[i].span[0] >= 0 && c->c[i].span[1] <= 1);
            CU_ASSERT(p->core.mat->model != HDA_VE_NONE);
            CU_ASSERT(p->constraining.mat->model == HDA_VE_NONE);
            CU_ASSERT_EQUAL(p->face, 1);
            CU_ASSERT_EQUAL(p->layer_v, -1);
            const double len = (c->c[i].span[1] - c->c[i].span[0]) * d->cfg->beam.length;
            UNIT_REL(c->c[i].mass_kg,
                     len * p->width * (p->core.thickness * p->core.mat->density +
                                       p->constraining.thickness * p->constraining.mat->density),
                     1e-12);
            CU_ASSERT(strstr(c->c[i].summary, p->core.mat->name) == c->c[i].summary);
        }
    }
}

static void test_propose_paper(void)
{
    hda_config *cfg = NULL;
    int rc = hda_config_load("configs/examples/paper-cantilever.yaml", unit_datadir(), &cfg);
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    if (!have_piezo) { /* its piezo-ad and acld blocks need the methods loaded */
        hda_config_free(cfg);
        fprintf(stderr, "  (piezo-ad.so or acld.so not built: paper config skipped)\n");
        return;
    }
    hda_design *d = NULL;
    rc = hda_recommend_run(cfg, &plugins, unit_datadir(), &d);
    if (rc)
        fprintf(stderr, "  %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    int k = cld_index(d);
    CU_ASSERT_FATAL(k >= 0);
    CU_ASSERT_EQUAL(d->ntarget, 3);
    check_candidates(d, k);
    /* the transducer's mass, when piezo-ad names it, bounds every candidate */
    if (d->budget_kg > 0)
        CU_ASSERT(d->budget_kg > 2e-3 && d->budget_kg < 5e-3);
    hda_design_free(d);
    hda_config_free(cfg);
}

/* The same beam, cld alone with an explicit budget: the four Table 2 cores
 * and three constraining thicknesses, 60/75 % of mode 2's peak, 75/90 % of
 * mode 3's, 20/30 % of the beam from the root for mode 1. */
static void test_propose_budget(void)
{
    hda_config *cfg = load(beam("design:\n  targets: [1, 2, 3]\n  budget: 3.25 g\n"
                                "  methods:\n    cld:\n"
                                "      cores: [ISD113, ISD112, C-1002-01, C-1002-03]\n"
                                "      constraining: {material: Al-6082, thickness: [0.25 mm, "
                                "0.5 mm, 1 mm]}\n",
                                NULL));
    hda_design *d = NULL;
    CU_ASSERT_FATAL(hda_recommend_run(cfg, &plugins, unit_datadir(), &d) == HDA_OK);
    const int k = cld_index(d);
    CU_ASSERT_FATAL(k >= 0);
    UNIT_REL(d->budget_kg, 3.25e-3, 1e-12);
    check_candidates(d, k);
    /* mode 2 (target index 1): only 60 % fits the budget, and only the
     * thinnest layers */
    const hda_candidates *c2 = hda_design_cands(d, 1, k);
    CU_ASSERT_EQUAL(d->target[1].mode, 2);
    for (int i = 0; i < c2->n; i++) {
        CU_ASSERT_PTR_NOT_NULL(strstr(c2->c[i].summary, "60 % of peak"));
        CU_ASSERT(((const cld_patch *)c2->c[i].patch)->constraining.thickness < 0.3e-3);
    }
    /* without a budget every h_v >= h_c combination on every span comes */
    hda_design_free(d);
    hda_config_free(cfg);
    cfg = load(beam("design:\n  targets: [2]\n  budget: 1 kg\n  methods:\n    cld: {}\n", NULL));
    CU_ASSERT_FATAL(hda_recommend_run(cfg, &plugins, unit_datadir(), &d) == HDA_OK);
    /* defaults: 6 of the 12 core/constraining pairs have h_v >= h_c, on the
     * 60 % and 75 % spans (90 % lies outside mode 2's 60 +- 15 %) */
    CU_ASSERT_EQUAL(hda_design_cands(d, 0, cld_index(d))->n, 12);
    check_candidates(d, cld_index(d));
    hda_design_free(d);
    hda_config_free(cfg);
    /* `cld:` with no value: the same defaults */
    cfg = load(beam("design:\n  targets: [2]\n  budget: 1 kg\n  methods:\n    cld:\n", NULL));
    CU_ASSERT_FATAL(hda_recommend_run(cfg, &plugins, unit_datadir(), &d) == HDA_OK);
    CU_ASSERT_EQUAL(hda_design_cands(d, 0, cld_index(d))->n, 12);
    hda_design_free(d);
    hda_config_free(cfg);
}

/* design.methods.cld options: core_thickness, an inline core, face, width,
 * two constraining materials; parsing twice keeps only the last. */
static void test_design_options(void)
{
    hda_config *cfg = load(beam(
        "materials:\n  soft: {model: constant, shear_modulus: 0.5 MPa, loss_factor: 1, "
        "density: 1100}\n"
        "design:\n  targets: [3]\n  budget: 1 kg\n  methods:\n    cld:\n"
        "      cores: [soft, {model: constant, shear_modulus: 2 MPa, loss_factor: 0.9, "
        "density: 1200}]\n"
        "      core_thickness: [0.5 mm, 1 mm]\n"
        "      constraining: [{material: Al-6082, thickness: 0.5 mm}, {material: steel, "
        "thickness: [0.25 mm]}]\n"
        "      face: bottom\n      width: 30 mm\n",
        NULL));
    hda_design *d = NULL;
    CU_ASSERT_FATAL(hda_recommend_run(cfg, &plugins, unit_datadir(), &d) == HDA_OK);
    const hda_candidates *c = hda_design_cands(d, 0, cld_index(d));
    /* 2 cores x 2 thicknesses x (0.5 mm Al + 0.25 mm steel), all h_v >= h_c,
     * on the 75 % and 90 % spans of mode 3 */
    CU_ASSERT_EQUAL(c->n, 16);
    int inl = 0, steel = 0;
    for (int i = 0; i < c->n; i++) {
        const cld_patch *p = c->c[i].patch;
        CU_ASSERT_EQUAL(p->face, -1);
        const cld_state *st = d->cand_state[cld_index(d)];
        CU_ASSERT(p->field == st->uc_field[CLD_UC_BOTTOM] ||
                  p->field == st->uc_field[CLD_UC_BOTTOM_ALT]);
        UNIT_REL(p->width, 0.030, 1e-12);
        CU_ASSERT(p->width_given);
        CU_ASSERT(fabs(p->core.thickness - 0.5e-3) < 1e-15 ||
                  fabs(p->core.thickness - 1e-3) < 1e-15);
        inl += p->core.inline_material;
        steel += !strcmp(p->constraining.mat->name, "steel");
        char buf[200];
        CU_ASSERT_EQUAL(cld->patch_describe(cld_state_ptr, c->c[i].patch, buf, sizeof buf),
                        HDA_OK);
        CU_ASSERT_PTR_NOT_NULL(strstr(buf, ", bottom, width 30 mm"));
        UNIT_REL(cld->patch_thickness(cld_state_ptr, c->c[i].patch),
                 p->core.thickness + p->constraining.thickness, 1e-12);
    }
    CU_ASSERT_EQUAL(inl, 8);
    CU_ASSERT_EQUAL(steel, 8);
    hda_design_free(d);
    hda_config_free(cfg);

    /* a second config in the same process: the plugin forgets the first */
    cfg = load(beam("design:\n  targets: [3]\n  budget: 1 kg\n  methods:\n    cld: "
                    "{cores: [ISD112], constraining: {material: Al-6082, thickness: 0.25 mm}}\n",
                    NULL));
    CU_ASSERT_FATAL(hda_recommend_run(cfg, &plugins, unit_datadir(), &d) == HDA_OK);
    c = hda_design_cands(d, 0, cld_index(d));
    CU_ASSERT_EQUAL(c->n, 2); /* 75 % and 90 % */
    for (int i = 0; i < c->n; i++) {
        const cld_patch *p = c->c[i].patch;
        CU_ASSERT_STRING_EQUAL(p->core.mat->name, "ISD112");
        UNIT_REL(p->core.thickness, 0.254e-3, 1e-12);
        CU_ASSERT_EQUAL(p->face, 1);
        char buf[200];
        cld->patch_describe(cld_state_ptr, c->c[i].patch, buf, sizeof buf);
        CU_ASSERT_STRING_EQUAL(buf, "ISD112 0.254 mm + Al-6082 0.25 mm, top");
    }
    CU_ASSERT_PTR_NOT_NULL(strstr(c->c[0].summary, "ISD112 0.254 mm + Al-6082 0.25 mm, 75 % of peak"));
    hda_design_free(d);
    hda_config_free(cfg);
}

/* design.methods.cld errors: status 2, file:line:column and the key. */
static void parse_fails(const char *cld_block, const char *where, const char *what)
{
    char design[1024];
    snprintf(design, sizeof design, "design:\n  targets: [2]\n  budget: 8 g\n  methods:\n"
             "    cld:\n%s", cld_block);
    hda_config *cfg = load(beam(design, NULL));
    hda_design *d = NULL;
    int rc = hda_recommend_run(cfg, &plugins, unit_datadir(), &d);
    CU_ASSERT_EQUAL(rc, HDA_EINPUT);
    CU_ASSERT_PTR_NULL(d);
    if (!strstr(hda_errmsg(), where) || !strstr(hda_errmsg(), what))
        fprintf(stderr, "  got: %s\n  want: %s ... %s\n", hda_errmsg(), where, what);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), where));
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), what));
    hda_design_free(d);
    hda_config_free(cfg);
}

/* No cap on the options: 20 cores (the old cap was 16) with 10 core
 * thicknesses each (it was 8) and 10 constraining thicknesses all reach the
 * candidate list, every combination with h_v >= h_c on both spans. */
static void test_design_options_uncapped(void)
{
    char yaml[3072];
    int n = snprintf(yaml, sizeof yaml, "design:\n  targets: [3]\n  budget: 1 kg\n  methods:\n"
                     "    cld:\n      cores: [");
    for (int k = 0; k < 20; k++)
        n += snprintf(yaml + n, sizeof yaml - (size_t)n, "%s{model: constant, shear_modulus: "
                      "%d MPa, loss_factor: 1, density: 1100}", k ? ", " : "", k + 1);
    n += snprintf(yaml + n, sizeof yaml - (size_t)n, "]\n      core_thickness: [");
    for (int k = 0; k < 10; k++)
        n += snprintf(yaml + n, sizeof yaml - (size_t)n, "%s%d mm", k ? ", " : "", k + 1);
    n += snprintf(yaml + n, sizeof yaml - (size_t)n, "]\n      constraining: {material: "
                  "Al-6082, thickness: [");
    for (int k = 0; k < 10; k++)
        n += snprintf(yaml + n, sizeof yaml - (size_t)n, "%s%.1f mm", k ? ", " : "",
                      0.1 * (k + 1));
    snprintf(yaml + n, sizeof yaml - (size_t)n, "]}\n");
    hda_config *cfg = load(beam(yaml, NULL));
    hda_design *d = NULL;
    CU_ASSERT_FATAL(hda_recommend_run(cfg, &plugins, unit_datadir(), &d) == HDA_OK);
    const hda_candidates *c = hda_design_cands(d, 0, cld_index(d));
    /* h_c from 0.1 to 1 mm never exceeds h_v >= 1 mm: 20 x 10 x 10 x 2 spans */
    CU_ASSERT_EQUAL(c->n, 20 * 10 * 10 * 2);
    hda_design_free(d);
    hda_config_free(cfg);
}

static void test_design_parse_errors(void)
{
    /* the cld block starts on line 11 of beam()'s text */
    parse_fails("      cores: [ISD112]\n      colour: red\n", "t.yaml:12:7",
                "unknown key 'colour'");
    parse_fails("      cores: [ISD112, ISD999]\n", "t.yaml:11:23", "unknown material 'ISD999'");
    parse_fails("      cores: [Al-6082]\n", "t.yaml:11:15", "viscoelastic");
    parse_fails("      cores: [ISD112-zener]\n", "t.yaml:11:15", "no thickness");
    parse_fails("      cores: [ISD112]\n      core_thickness: [0.2 mm, 5 kg]\n", "t.yaml:12:",
                "length");
    parse_fails("      constraining: {material: ISD112, thickness: 1 mm}\n", "t.yaml:11:",
                "elastic");
    parse_fails("      constraining: {material: Al-6082, thickness: 1 mm, glue: yes}\n",
                "t.yaml:11:", "unknown key 'glue'");
    parse_fails("      face: side\n", "t.yaml:11:13", "expected top or bottom");
    parse_fails("      width: 50 mm\n", "t.yaml:11:14", "wider than the beam");
    parse_fails("      cores: []\n", "t.yaml:11:14", "at least one core");
    /* through hda design too (the same parse) */
    hda_config *cfg = load(beam("design:\n  targets: [2]\n  methods:\n    cld: {cores: "
                                "[nope]}\n", NULL));
    hda_design *d = NULL;
    CU_ASSERT_EQUAL(hda_design_run(cfg, &plugins, unit_datadir(), &d), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "t.yaml:9:19"));
    hda_config_free(cfg);
}

/* ---- Rule kinds on layouts ------------------------------------------------- */

/* Verifies a layout given as patches; the caller frees. */
static hda_design *verify(const char *targets, const char *patches, hda_config **cfg)
{
    char design[256];
    snprintf(design, sizeof design, "design:\n  targets: %s\n  budget: 8 g\n", targets);
    *cfg = load(beam(design, patches));
    hda_design *d = NULL;
    int rc = hda_verify_run(*cfg, &plugins, unit_datadir(), &d);
    if (rc)
        fprintf(stderr, "  verify failed: %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    return d;
}

#define PATCH(target, span, core, hv, hc)                                                    \
    "  - {method: cld, target: " target ", span: " span ", core: {material: " core          \
    ", thickness: " hv "}, constraining: {material: Al-6082, thickness: " hc "}}\n"

static void test_rule_coverage(void)
{
    hda_config *cfg;
    /* mode 2: 56 % of its energy peak 0.341-0.761, centred; mode 3: 90 % of
     * 0.583-0.852; mode 1: 20 % of the beam from 0.06 */
    hda_design *d = verify("[1, 2, 3]", "patches:\n"
                           PATCH("2", "[0.36, 0.59]", "ISD112", "0.254 mm", "0.25 mm")
                           PATCH("3", "[0.595, 0.836]", "C-1002-03", "0.762 mm", "0.5 mm")
                           PATCH("1", "[0.06, 0.26]", "ISD113", "0.508 mm", "0.5 mm"),
                           &cfg);
    for (int p = 0; p < 3; p++) {
        CU_ASSERT_EQUAL(status_of(d, "CLD-COVERAGE", p), HDA_RULE_PASS);
        CU_ASSERT_EQUAL(status_of(d, "CLD-CORE-THICKNESS", p), HDA_RULE_PASS);
    }
    CU_ASSERT_PTR_NOT_NULL(strstr(outcome(d, "CLD-COVERAGE", 0)->message, "covers 55 %"));
    CU_ASSERT_PTR_NOT_NULL(strstr(outcome(d, "CLD-COVERAGE", 2)->message, "no strain-energy peak"));
    hda_design_free(d);
    hda_config_free(cfg);

    /* wrong coverage: mode 2 at the root, mode 3 on a sliver, mode 1 long */
    d = verify("[1, 2, 3]", "patches:\n"
               PATCH("2", "[0.40, 0.66]", "ISD112", "0.254 mm", "0.25 mm")
               PATCH("3", "[0.68, 0.74]", "ISD112", "0.254 mm", "0.25 mm")
               PATCH("1", "[0.02, 0.39]", "ISD112", "0.254 mm", "0.25 mm"),
               &cfg);
    CU_ASSERT_EQUAL(status_of(d, "CLD-COVERAGE", 0), HDA_RULE_PASS); /* 62 %, centred */
    CU_ASSERT_EQUAL(status_of(d, "CLD-COVERAGE", 1), HDA_RULE_WARN); /* a warning rule */
    CU_ASSERT_EQUAL(check_kind(d, "cld-peak-coverage", 1).status, HDA_RULE_FAIL);
    CU_ASSERT_PTR_NOT_NULL(strstr(check_kind(d, "cld-peak-coverage", 1).message, "covers 22 %"));
    CU_ASSERT_EQUAL(check_kind(d, "cld-peak-coverage", 2).status, HDA_RULE_FAIL);
    CU_ASSERT_PTR_NOT_NULL(strstr(check_kind(d, "cld-peak-coverage", 2).message, "37 % of the beam"));
    hda_design_free(d);
    hda_config_free(cfg);

    /* off centre */
    d = verify("[2]", "patches:\n" PATCH("2", "[0.22, 0.47]", "ISD112", "0.254 mm", "0.25 mm"),
               &cfg);
    hda_rule_result r = check_kind(d, "cld-peak-coverage", 0);
    CU_ASSERT_EQUAL(r.status, HDA_RULE_FAIL);
    CU_ASSERT_PTR_NOT_NULL(strstr(r.message, "from its centre"));
    hda_design_free(d);
    hda_config_free(cfg);

    /* a patch that serves no target */
    d = verify("[3]", "patches:\n  - {method: cld, span: [0.0, 0.05], core: {material: ISD112, "
               "thickness: 0.254 mm}, constraining: {material: Al-6082, thickness: 0.25 mm}}\n",
               &cfg);
    CU_ASSERT_EQUAL(d->patch_target[0], -1);
    CU_ASSERT_EQUAL(status_of(d, "CLD-COVERAGE", 0), HDA_RULE_NA);
    CU_ASSERT_STRING_EQUAL(outcome(d, "CLD-COVERAGE", 0)->message, "patch serves no target");
    hda_design_free(d);
    hda_config_free(cfg);
}

static void test_rule_core_thickness(void)
{
    hda_config *cfg;
    hda_design *d = verify("[2]", "patches:\n"
                           PATCH("2", "[0.353, 0.588]", "ISD112", "0.254 mm", "0.5 mm"), &cfg);
    CU_ASSERT_EQUAL(status_of(d, "CLD-CORE-THICKNESS", 0), HDA_RULE_FAIL); /* an error rule */
    CU_ASSERT_PTR_NOT_NULL(strstr(outcome(d, "CLD-CORE-THICKNESS", 0)->message, "thinner"));
    CU_ASSERT(hda_design_failures(d) >= 1);
    hda_design_free(d);
    hda_config_free(cfg);
    d = verify("[2]", "patches:\n" PATCH("2", "[0.353, 0.588]", "ISD113", "0.508 mm", "0.5 mm"),
               &cfg);
    CU_ASSERT_EQUAL(status_of(d, "CLD-CORE-THICKNESS", 0), HDA_RULE_PASS);
    CU_ASSERT_EQUAL(hda_design_failures(d), 0);
    hda_design_free(d);
    hda_config_free(cfg);
}

static void test_rule_shear_order(void)
{
    hda_config *cfg;
    /* the mode-3 patch (0.24) is shorter than the mode-2 one (0.25) but its
     * core is softer: violated (a warning rule) */
    hda_design *d = verify("[2, 3]", "patches:\n"
                           PATCH("2", "[0.34, 0.59]", "C-1002-01", "0.381 mm", "0.25 mm")
                           PATCH("3", "[0.595, 0.835]", "ISD113", "0.508 mm", "0.25 mm"), &cfg);
    CU_ASSERT_EQUAL(status_of(d, "CLD-SHEAR-ORDER", -1), HDA_RULE_WARN);
    hda_rule_result r = check_kind(d, "cld-shear-order", -1);
    CU_ASSERT_EQUAL(r.status, HDA_RULE_FAIL);
    CU_ASSERT_PTR_NOT_NULL(strstr(r.message, "patches 1 and 2"));
    CU_ASSERT_PTR_NOT_NULL(strstr(r.message, "higher shear modulus"));
    hda_design_free(d);
    hda_config_free(cfg);
    /* the stiffer core on the shorter higher-mode patch: satisfied */
    d = verify("[2, 3]", "patches:\n"
               PATCH("2", "[0.34, 0.59]", "ISD113", "0.508 mm", "0.25 mm")
               PATCH("3", "[0.595, 0.835]", "C-1002-01", "0.381 mm", "0.25 mm"), &cfg);
    CU_ASSERT_EQUAL(status_of(d, "CLD-SHEAR-ORDER", -1), HDA_RULE_PASS);
    CU_ASSERT_PTR_NOT_NULL(strstr(outcome(d, "CLD-SHEAR-ORDER", -1)->message, "stiffer core"));
    hda_design_free(d);
    hda_config_free(cfg);
    /* one patch: nothing to compare */
    d = verify("[2]", "patches:\n" PATCH("2", "[0.34, 0.59]", "ISD113", "0.508 mm", "0.25 mm"),
               &cfg);
    CU_ASSERT_EQUAL(status_of(d, "CLD-SHEAR-ORDER", -1), HDA_RULE_NA);
    hda_design_free(d);
    hda_config_free(cfg);
}

/* ---- A design with cld alone ------------------------------------------------- */

static void test_design_cld_only(void)
{
    hda_config *cfg = load(beam("design:\n  targets: [1, 2, 3]\n  budget: 8 g\n"
                                "  amplitude: {1: 1 mm, 2: 0.3 mm}\n  methods:\n    cld:\n"
                                "      cores: [ISD113, ISD112, C-1002-01, C-1002-03]\n"
                                "      constraining: {material: Al-6082, thickness: [0.25 mm, "
                                "0.5 mm, 1 mm]}\n",
                                NULL));
    hda_design *d = NULL;
    int rc = hda_design_run(cfg, &plugins, unit_datadir(), &d);
    if (rc)
        fprintf(stderr, "  design failed: %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    CU_ASSERT_EQUAL_FATAL(d->layout->npatch, 3);
    for (int t = 0; t < d->ntarget; t++) {
        const hda_target_result *tr = &d->result[t];
        CU_ASSERT(tr->patch >= 0);
        CU_ASSERT(tr->chosen >= 0 && tr->best[tr->chosen].ok);
        CU_ASSERT(tr->eta_alone > 0.02 && tr->eta_alone < 0.3);
        const hda_patch *p = &d->layout->patch[tr->patch];
        CU_ASSERT_STRING_EQUAL(p->method->name, "cld");
        CU_ASSERT(p->mass <= 8e-3 * (1 + 1e-9));
        const cld_patch *cp = p->state;
        CU_ASSERT(cp->core.thickness >= cp->constraining.thickness * (1 - 1e-12));
    }
    /* every cld rule passes on the combined layout (shear order may not
     * apply), no rule fails, no patch was moved off another */
    for (int p = 0; p < 3; p++) {
        CU_ASSERT_EQUAL(status_of(d, "CLD-COVERAGE", p), HDA_RULE_PASS);
        CU_ASSERT_EQUAL(status_of(d, "CLD-CORE-THICKNESS", p), HDA_RULE_PASS);
    }
    hda_rule_status so = status_of(d, "CLD-SHEAR-ORDER", -1);
    CU_ASSERT(so == HDA_RULE_PASS || so == HDA_RULE_NA);
    CU_ASSERT_EQUAL(status_of(d, "NO-OVERLAP", -1), HDA_RULE_PASS);
    CU_ASSERT_EQUAL(d->overlap_note[0], '\0');
    CU_ASSERT_EQUAL(hda_design_failures(d), 0);
    /* touching patches on one face keep separate constraining layers */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            const hda_patch *a = &d->layout->patch[i], *b = &d->layout->patch[j];
            if (i != j && fabs(a->span[1] - b->span[0]) < 1e-9)
                CU_ASSERT(((const cld_patch *)a->state)->field !=
                          ((const cld_patch *)b->state)->field);
        }
    hda_design_free(d);
    hda_config_free(cfg);
}

/* With a higher target's cld patch chosen, the lower target's proposals
 * keep the shear-modulus order with it and stay off it: mode 3 first, then
 * mode 1's root spans, the 30 % ones longer than mode 3's patch. */
static void test_design_respects_chosen(void)
{
    hda_config *cfg = load(beam("design:\n  targets: [1, 3]\n  budget: 8 g\n  methods:\n"
                                "    cld: {}\n",
                                NULL));
    hda_design *d = NULL;
    CU_ASSERT_FATAL(hda_design_run(cfg, &plugins, unit_datadir(), &d) == HDA_OK);
    const int k = cld_index(d);
    const hda_target_result *t3 = &d->result[0];
    CU_ASSERT_EQUAL_FATAL(t3->mode, 3);
    CU_ASSERT_FATAL(t3->chosen >= 0);
    const cld_patch *p3 = hda_design_cands(d, 0, k)->c[t3->best[t3->chosen].candidate].patch;
    const double *s3 = t3->best[t3->chosen].span;
    int longer = 0;
    CU_ASSERT(hda_design_cands(d, 1, k)->n > 0);
    for (int i = 0; i < hda_design_cands(d, 1, k)->n; i++) {
        const hda_candidate *c = &hda_design_cands(d, 1, k)->c[i];
        const cld_patch *p = c->patch;
        CU_ASSERT(!(c->span[0] < s3[1] - 1e-9 && s3[0] < c->span[1] - 1e-9));
        cld_design hi = {3, {s3[0], s3[1]}, p3->core.mat->shear_modulus};
        cld_design lo = {1, {c->span[0], c->span[1]}, p->core.mat->shear_modulus};
        cld_rule_result r;
        CU_ASSERT(cld_rule_shear_order(&hi, &lo, &r) != CLD_RULE_FAIL);
        if (c->span[1] - c->span[0] > s3[1] - s3[0]) {
            longer++;
            CU_ASSERT(p->core.mat->shear_modulus < p3->core.mat->shear_modulus);
        }
    }
    CU_ASSERT(longer > 0); /* the rule had something to decide */
    hda_design_free(d);
    hda_config_free(cfg);
}

/* ---- Main ------------------------------------------------------------------------ */

static const unit_test tests[] = {
    {"material library thicknesses", test_library_thickness},
    {"proposals on the paper cantilever", test_propose_paper},
    {"proposals within a budget", test_propose_budget},
    {"design.methods.cld options", test_design_options},
    {"design.methods.cld options have no cap", test_design_options_uncapped},
    {"design.methods.cld errors located", test_design_parse_errors},
    {"cld-peak-coverage on good and bad patches", test_rule_coverage},
    {"cld-core-thickness", test_rule_core_thickness},
    {"cld-shear-order", test_rule_shear_order},
    {"design with cld alone", test_design_cld_only},
    {"proposals after a higher target's choice", test_design_respects_chosen},
    {NULL, NULL}};

int main(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char file[512];
    snprintf(file, sizeof file, "%s/lib/hda/plugins/cld.so", build);
    if (hda_plugins_load_file(&plugins, file) != HDA_OK) {
        fprintf(stderr, "test_cld_design: %s\n", hda_errmsg());
        return 1;
    }
    /* The paper cantilever's design block names piezo-ad and acld too. */
    static const char *const active[] = {"piezo-ad", "acld"};
    have_piezo = 1;
    for (int i = 0; i < 2; i++) {
        snprintf(file, sizeof file, "%s/lib/hda/plugins/%s.so", build, active[i]);
        FILE *f = fopen(file, "r");
        if (f)
            fclose(f);
        have_piezo &= f && hda_plugins_load_file(&plugins, file) == HDA_OK;
    }
    cld = hda_plugins_find(&plugins, "cld");
    for (int i = 0; i < plugins.n; i++)
        if (plugins.plugin[i].method == cld)
            cld_state_ptr = plugins.plugin[i].state;
    hda_set_verbosity(-1);
    int rc = unit_run("cld-design", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
