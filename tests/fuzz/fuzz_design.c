/* libFuzzer harness of the rule engine: `recommend` and `design` on a small
 * mesh, with at most FUZZ_MAX_CANDIDATES candidates per method and target. */
#include "fuzz.h"

/* Each plugin's own propose(), called by the wrapper that trims its list. */
typedef int (*propose_fn)(void *, const hda_rule_ctx *, const hda_design_target *,
                          hda_candidates *);
static struct {
    void *state;
    propose_fn propose;
    void (*patch_free)(void *, void *);
} real[8];

/* Proposes as the plugin would, then frees all but the first candidates of
 * this call, so that one input evaluates a handful of models. */
static int capped_propose(void *state, const hda_rule_ctx *ctx, const hda_design_target *t,
                          hda_candidates *out)
{
    for (int i = 0; i < 8; i++) {
        if (!real[i].propose || real[i].state != state)
            continue;
        int before = out->n;
        int rc = real[i].propose(state, ctx, t, out);
        for (int c = before + FUZZ_MAX_CANDIDATES; c < out->n; c++)
            if (out->c[c].patch && real[i].patch_free)
                real[i].patch_free(state, out->c[c].patch);
        if (out->n > before + FUZZ_MAX_CANDIDATES)
            out->n = before + FUZZ_MAX_CANDIDATES;
        return rc;
    }
    abort();
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    fuzz_find_root();
    hda_set_verbosity(-1);
    fuzz_load_plugins();
    /* The set's tables are its own full-size copies, so one slot of each can
     * be pointed at the wrapper; the states tell the plugins apart. */
    for (int i = 0; i < fuzz_plugins.n && i < 8; i++) {
        hda_method *m = (hda_method *)fuzz_plugins.plugin[i].method;
        if (!m->propose)
            continue;
        if (!fuzz_plugins.plugin[i].state)
            abort();
        real[i].state = fuzz_plugins.plugin[i].state;
        real[i].propose = m->propose;
        real[i].patch_free = m->patch_free;
        m->propose = capped_propose;
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    hda_config *cfg = NULL;
    if (hda_config_load_string(text, "fuzz.yaml", fuzz_datadir, &cfg) == HDA_OK) {
        fuzz_cap_config(cfg);
        hda_design *d = NULL;
        if (hda_recommend_run(cfg, &fuzz_plugins, fuzz_datadir, &d) == HDA_OK)
            hda_design_free(d);
        d = NULL;
        if (hda_design_run(cfg, &fuzz_plugins, fuzz_datadir, &d) == HDA_OK) {
            FILE *out = fopen("/dev/null", "w");
            if (out) {
                hda_design_write_layout(d, out);
                fclose(out);
            }
            hda_design_free(d);
        }
    }
    hda_config_free(cfg);
    free(text);
    return 0;
}
