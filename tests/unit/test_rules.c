/* The rulebook loader and the rule engine's bookkeeping: the shipped book,
 * malformed books with their file:line:column, parameters, and a rule whose
 * kind nobody provides (reported, never skipped). */
#include <string.h>
#include <unistd.h>
#include "hda/hda.h"
#include "unit.h"

static void test_shipped_rulebook(void)
{
    hda_rulebook *rb;
    CU_ASSERT_FATAL(hda_rulebook_load("paper-2020", unit_datadir(), &rb) == HDA_OK);
    CU_ASSERT_STRING_EQUAL(rb->name, "paper-2020");
    CU_ASSERT(rb->n >= 11);
    /* every rule the issue lists is there, with its section */
    const char *kinds[] = {"mass-budget", "ad-peak-coverage", "cld-peak-coverage",
                           "cld-core-thickness", "cld-shear-order", "method-order", "thin-layers",
                           "no-overlap", "retune-order", "hardware-limits", "verify-combined"};
    for (size_t i = 0; i < sizeof kinds / sizeof *kinds; i++) {
        const hda_rule *r = hda_rulebook_kind(rb, kinds[i]);
        CU_ASSERT_PTR_NOT_NULL(r);
        if (r)
            CU_ASSERT(strlen(r->section) > 0 && strlen(r->text) > 10);
    }
    const hda_rule *thin = hda_rulebook_kind(rb, "thin-layers");
    UNIT_REL(hda_rule_number(thin, "max_ratio", -1), 0.26, 1e-15);
    CU_ASSERT_EQUAL(hda_rule_number(thin, "absent", -7.5), -7.5);
    const hda_rule *cld = hda_rulebook_kind(rb, "cld-peak-coverage");
    CU_ASSERT_EQUAL(hda_rule_list_len(cld, "candidates"), 3);
    UNIT_REL(hda_rule_list_number(cld, "candidates", 2, -1), 0.9, 1e-15);
    CU_ASSERT_EQUAL(hda_rule_list_number(cld, "candidates", 3, -1), -1);
    CU_ASSERT_STRING_EQUAL(hda_rule_string(cld, "peak", "lobe"), "energy");
    hda_design_target t = {.lobe = {0.2, 1.0}, .energy_span = {0.3, 0.8}};
    double span[2];
    hda_rule_peak(cld, &t, span);
    CU_ASSERT(span[0] == 0.3 && span[1] == 0.8);
    hda_rule_peak(hda_rulebook_kind(rb, "ad-peak-coverage"), &t, span);
    CU_ASSERT(span[0] == 0.2 && span[1] == 1.0);
    CU_ASSERT_PTR_NULL(hda_rulebook_kind(rb, "no-such-kind"));
    hda_rulebook_free(rb);
}

/* Writes text to a temporary rulebook file and loads it. */
static int load_text(const char *text, char *path, size_t len)
{
    snprintf(path, len, "/tmp/hda-rules-%d.yaml", (int)getpid());
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
    hda_rulebook *rb = NULL;
    int rc = hda_rulebook_load(path, NULL, &rb);
    hda_rulebook_free(rb);
    return rc;
}

static void expect_error(const char *text, const char *where, const char *what)
{
    char path[64], want[128];
    CU_ASSERT_EQUAL(load_text(text, path, sizeof path), HDA_EINPUT);
    snprintf(want, sizeof want, "%s:%s", path, where);
    if (!strstr(hda_errmsg(), want) || !strstr(hda_errmsg(), what))
        fprintf(stderr, "  got: %s\n  want %s ... %s\n", hda_errmsg(), want, what);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), want));
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), what));
    unlink(path);
}

static void test_malformed_rulebooks(void)
{
    expect_error("hda: 1\nname: x\nrules: []\n", "3:8", "non-empty list");
    expect_error("hda: 2\nname: x\nrules:\n  - {id: A, section: '1', text: t, kind: k, "
                 "severity: error}\n", "1:6", "version 1");
    expect_error("hda: 1\nname: x\nrules:\n  - id: A\n    section: '1'\n    text: t\n"
                 "    kind: k\n    severity: fatal\n", "8:15", "error or warning");
    expect_error("hda: 1\nname: x\nrules:\n  - {id: A, section: '1', text: t, kind: k, "
                 "severity: error}\n  - {id: A, section: '2', text: u, kind: k, severity: "
                 "warning}\n", "5:10", "used twice");
    expect_error("hda: 1\nname: x\nrules:\n  - {id: A, section: '1', kind: k, severity: error}\n",
                 "4:5", "text");
    expect_error("hda: 1\nname: x\nrules:\n  - {id: A, section: '1', text: t, kind: k, "
                 "severity: error, colour: red}\n", "4:", "colour");
    expect_error("hda: 1\nname: x\nrules:\n  - {id: A, section: '1', text: t, kind: k, "
                 "severity: error, params: {list: [1, two]}}\n", "4:", "two");
    expect_error("hda: 1\nname: x\nextra: 1\nrules: []\n", "3:1", "extra");
    hda_rulebook *rb;
    CU_ASSERT_EQUAL(hda_rulebook_load("no-such-book", unit_datadir(), &rb), HDA_EINPUT);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), "no-such-book"));
}

/* A rulebook of the user's own, with a rule of a kind nobody provides: the
 * recommendation still runs and reports that rule as unchecked. */
static void test_unknown_kind_reported(void)
{
    const char *book = "hda: 1\nname: mine\nrules:\n"
                       "  - {id: MY-RULE, section: '9.9', text: A rule nobody checks., "
                       "kind: telepathy, severity: error}\n"
                       "  - {id: ORDER, section: '5.1', text: Order., kind: method-order, "
                       "severity: error}\n";
    char path[64];
    CU_ASSERT_EQUAL(load_text(book, path, sizeof path), HDA_OK);
    char cfgtext[1024];
    snprintf(cfgtext, sizeof cfgtext,
             "hda: 1\nbeam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: "
             "Al-6082, boundary: clamped-free}\ndesign: {targets: [1, 2], rulebook: %s}\n", path);
    hda_config *cfg;
    CU_ASSERT_FATAL(hda_config_load_string(cfgtext, "mine.yaml", unit_datadir(), &cfg) == HDA_OK);
    hda_plugins none = {0, NULL};
    hda_set_verbosity(-1); /* no transducer: the budget warning is expected */
    hda_design *d = NULL;
    CU_ASSERT_FATAL(hda_recommend_run(cfg, &none, unit_datadir(), &d) == HDA_OK);
    CU_ASSERT_EQUAL(d->ntarget, 2);
    CU_ASSERT_EQUAL(d->target[0].mode, 2); /* highest first */
    CU_ASSERT(d->target[0].has_peak && !d->target[1].has_peak);
    CU_ASSERT_EQUAL(d->noutcome, 2);
    CU_ASSERT_EQUAL(d->outcome[0].status, HDA_RULE_NO_KIND);
    CU_ASSERT_PTR_NOT_NULL(strstr(d->outcome[0].message, "telepathy"));
    CU_ASSERT_EQUAL(d->outcome[1].status, HDA_RULE_NA); /* no layout in advice */
    hda_design_free(d);
    hda_config_free(cfg);
    unlink(path);
}

int main(void)
{
    static const unit_test tests[] = {
        {"shipped rulebook paper-2020", test_shipped_rulebook},
        {"malformed rulebooks: file:line:column", test_malformed_rulebooks},
        {"a kind nobody provides is reported", test_unknown_kind_reported},
        {NULL, NULL}};
    return unit_run("rules", tests);
}
