/* hda_document_json (core/src/document.c): every refused call with its located
 * message and nothing written, and the documents it writes. */
#include <string.h>
#include "hda/document.h"
#include "hda/hda.h"
#include "unit.h"

static char plugin_dir[1024];
#define PAPER "configs/examples/paper-cantilever.yaml"

static const char *plugins(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    snprintf(plugin_dir, sizeof plugin_dir, "%s/lib/hda/plugins", build);
    return plugin_dir;
}

/* Runs a call that must fail with status and a message containing want. */
static void refused(const char *command, const char *file, const char *text, const char *opts,
                    int status, const char *want)
{
    char *out = (char *)"untouched";
    size_t len = 7;
    hda_error_clear();
    const int rc = hda_document_json(command, file, text, unit_datadir(), plugins(), opts, &out, &len);
    if (rc != status || !strstr(hda_errmsg(), want))
        fprintf(stderr, "  %s %s: status %d, want %d; message '%s', want '%s'\n",
                command ? command : "(null)", opts ? opts : "", rc, status, hda_errmsg(), want);
    CU_ASSERT_EQUAL(rc, status);
    CU_ASSERT_PTR_NOT_NULL(strstr(hda_errmsg(), want));
    CU_ASSERT_PTR_NULL(out);
    CU_ASSERT_EQUAL(len, 0);
}

static void test_refused_calls(void)
{
    refused("nope", PAPER, NULL, NULL, HDA_EINPUT, "unknown document 'nope' (expected analyze");
    refused(NULL, PAPER, NULL, NULL, HDA_EINPUT, "unknown document '(null)'");
    refused("analyze", NULL, NULL, NULL, HDA_EINPUT, "no config given");
    refused("analyze", "no-such.yaml", NULL, NULL, HDA_EINPUT, "no-such.yaml");
    refused("analyze", "beam.json", "{\"hda\": 1, \"beam\": {\"lenght\": 1}}", NULL, HDA_EINPUT,
            "beam.json:1:21: beam.lenght: unknown key 'lenght'");
    refused("analyze", PAPER, NULL, "{\"modes\": [", HDA_EINPUT, "options:");
    refused("analyze", PAPER, NULL, "[1, 2]", HDA_EINPUT, "options");
    refused("analyze", PAPER, NULL, "{\"points\": 3}", HDA_EINPUT,
            "options:1:2: points: unknown key 'points'; allowed keys: modes");
    refused("analyze", PAPER, NULL, "{\"modes\": 0}", HDA_EINPUT,
            "modes: expected a whole number from 1 to");
    refused("modes", PAPER, NULL, "{\"peaks\": \"middle\"}", HDA_EINPUT,
            "peaks: expected lobe or energy, got 'middle'");
    refused("frf", PAPER, NULL, "{\"points\": 1}", HDA_EINPUT, "points: expected a whole number from 2");
    refused("frf", PAPER, NULL, "{\"points\": 2001}", HDA_EINPUT, "to 2000, got 2001");
    refused("frf", PAPER, NULL, "{\"band\": [100, 10]}", HDA_EINPUT,
            "band: 100 Hz is not below 10 Hz");
    refused("frf", PAPER, NULL, "{\"band\": [100]}", HDA_EINPUT,
            "band: expected two frequencies [LO, HI]");
    refused("frf", PAPER, NULL, "{\"frequencies_hz\": []}", HDA_EINPUT,
            "frequencies_hz: expected a list of 1 to 2000 frequencies");
    refused("frf", PAPER, NULL, "{\"frequencies_hz\": [10, \"ten\"]}", HDA_EINPUT,
            "frequencies_hz[1]");
    refused("frf", PAPER, NULL, "{\"open\": \"maybe\"}", HDA_EINPUT, "open");
    refused("design", PAPER, NULL, "{\"jobs\": 0}", HDA_EINPUT, "jobs: expected a whole number");
    refused("verify", PAPER, NULL, "{\"jobs\": 2}", HDA_EINPUT, "jobs: unknown key 'jobs'");
}

static char *document(const char *command, const char *opts, int want_rc)
{
    char *out = NULL;
    size_t len = 0;
    const int rc = hda_document_json(command, PAPER, NULL, unit_datadir(), plugins(), opts, &out, &len);
    if (rc != want_rc)
        fprintf(stderr, "  %s: status %d (%s), want %d\n", command, rc, hda_errmsg(), want_rc);
    CU_ASSERT_EQUAL(rc, want_rc);
    CU_ASSERT(out && strlen(out) == len && len > 2 && out[len - 1] == '\n');
    return out;
}

static void test_frf_at_given_frequencies(void)
{
    char *doc = document("frf", "{\"frequencies_hz\": [10, \"20 Hz\", 1 kHz]}", HDA_OK);
    /* The same points through the typed functions the CLI calls. */
    hda_config *cfg = NULL;
    hda_plugins set = {0};
    hda_model *m = NULL;
    CU_ASSERT_EQUAL(hda_plugins_load_dirs(&set, plugins()), HDA_OK);
    CU_ASSERT_EQUAL(hda_config_load(PAPER, unit_datadir(), &cfg), HDA_OK);
    CU_ASSERT_EQUAL(hda_model_from_config_subset(cfg, &set, NULL, 1, &m), HDA_OK);
    const double f[3] = {10, 20, 1000};
    double complex H[3];
    CU_ASSERT_EQUAL(hda_frf_response(m, 1, 3, f, H), HDA_OK);
    char *want = NULL;
    size_t n = 0;
    FILE *mem = open_memstream(&want, &n);
    hda_document_frf(mem, 3, f, H);
    fclose(mem);
    if (doc && strcmp(doc, want))
        fprintf(stderr, "  got:\n%s  want:\n%s", doc, want);
    CU_ASSERT(doc && !strcmp(doc, want));
    free(want);
    free(doc);
    hda_model_free(m);
    hda_config_free(cfg);
    hda_plugins_unload(&set);
}

static void test_documents(void)
{
    char *a = document("analyze", "{\"modes\": 2}", HDA_OK);
    CU_ASSERT(a && strstr(a, "{\"index\": 2,") && !strstr(a, "{\"index\": 3,"));
    free(a);
    char *md = document("modes", "{\"peaks\": \"energy\", \"modes\": 3}", HDA_OK);
    CU_ASSERT(md && strstr(md, "\"peaks\": ["));
    free(md);
    char *r = document("recommend", NULL, HDA_OK);
    CU_ASSERT(r && strstr(r, "\"severity\": \"error\""));
    free(r);
    /* Options given as null keep their defaults: an empty object does too. */
    char *f = document("frf", "{}", HDA_OK);
    int rows = 0;
    for (const char *p = f; p && (p = strstr(p, "\"frequency_hz\"")); p++)
        rows++;
    CU_ASSERT_EQUAL(rows, 400);
    free(f);
}

/* A plugin whose report holds a NaN: the document is refused as the command
 * refuses it (exit status 3, the number named), with nothing written. */
static void test_refused_number(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/tests/plugins/nan-report.so", build);
    static const char *const cfg =
        "hda: 1\nname: A report with a NaN\n"
        "beam: {length: 286.8 mm, width: 40 mm, thickness: 2 mm, material: Al-6082, "
        "boundary: clamped-free}\nmesh: {elements: 40}\nanalysis: {modes: 2}\n"
        "patches:\n  - method: test-nan-report\n    span: [0.2, 0.4]\n";
    char *out = (char *)"untouched";
    size_t len = 1;
    const int rc = hda_document_json("analyze", "nan.yaml", cfg, unit_datadir(), dir, NULL, &out, &len);
    if (rc != HDA_ENUMERIC)
        fprintf(stderr, "  nan-report: status %d (%s)\n", rc, hda_errmsg());
    CU_ASSERT_EQUAL(rc, HDA_ENUMERIC);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "internal error: ratio is not finite");
    CU_ASSERT_PTR_NULL(out);
    CU_ASSERT_EQUAL(len, 0);
}

int main(void)
{
    hda_set_verbosity(-1);
    static const unit_test tests[] = {
        {"refused calls: status, located message, nothing written", test_refused_calls},
        {"frf at given frequencies: the CLI's writer's bytes", test_frf_at_given_frequencies},
        {"analyze, modes, recommend, frf documents with options", test_documents},
        {"a number that is not finite refuses the document", test_refused_number},
        {NULL, NULL}};
    return unit_run("document", tests);
}
