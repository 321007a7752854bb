/* libFuzzer harness of the config loader: YAML text to a validated hda_config
 * with the shipped material and transducer libraries. */
#include "fuzz.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    fuzz_find_root();
    hda_set_verbosity(-1);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    hda_config *cfg = NULL;
    if (hda_config_load_string(text, "fuzz.yaml", fuzz_datadir, &cfg) == HDA_OK)
        hda_config_free(cfg);
    free(text);
    return 0;
}
