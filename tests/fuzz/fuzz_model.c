/* libFuzzer harness of model building: a config's patches parsed by the
 * shipped plugins (cld, piezo-ad), meshed, assembled, checked and solved for
 * a few modes on a small mesh. */
#include "fuzz.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    fuzz_find_root();
    hda_set_verbosity(-1);
    fuzz_load_plugins();
    return 0;
}

/* Asserts what a solver promises on success: finite frequencies. */
static void check_modes(const hda_modes *md)
{
    for (int i = 0; i < md->n; i++)
        if (!(md->freq_hz[i] >= 0) || md->freq_hz[i] > 1e300)
            abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    hda_config *cfg = NULL;
    hda_model *m = NULL;
    if (hda_config_load_string(text, "fuzz.yaml", fuzz_datadir, &cfg) != HDA_OK)
        goto done;
    fuzz_cap_config(cfg);
    if (hda_model_from_config(cfg, &fuzz_plugins, &m) != HDA_OK)
        goto done;
    int rc = HDA_OK;
    for (int p = 0; p < m->npatch && !rc; p++) {
        hda_patch *pt = &m->patch[p];
        if (pt->method->patch_check)
            rc = pt->method->patch_check(pt->method_state, pt, m);
    }
    /* As `hda modes` does: the moduli at the first mode's own frequency. */
    double f1 = 0;
    double *phi = rc ? NULL : malloc((size_t)m->ndof * sizeof *phi);
    if (phi && hda_mode_at_own_frequency(m, 1, 0, &f1, phi) != HDA_OK)
        rc = HDA_ENUMERIC;
    free(phi);
    hda_modes *md = NULL;
    if (!rc && hda_modes_solve(m, f1, cfg->analysis.modes, &md) == HDA_OK) {
        check_modes(md);
        hda_modes_free(md);
    }
done:
    hda_model_free(m);
    hda_config_free(cfg);
    free(text);
    return 0;
}
