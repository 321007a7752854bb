/* libFuzzer harness of the CSV table reader and the measured half-power
 * search: text to a table, its columns as a measured FRF, and each band's
 * peak on them. */
#include "fuzz.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    hda_set_verbosity(-1);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    hda_table *t = NULL;
    if (hda_table_load_string(text, "fuzz.csv", &t) == HDA_OK) {
        const double *f = NULL, *mag = NULL, *phase = NULL;
        const int n = hda_table_rows(t);
        if (!hda_table_column(t, "frequency", HDA_DIM_FREQUENCY, HDA_POSITIVE, &f) &&
            !hda_table_column(t, "magnitude", HDA_DIM_RECEPTANCE, HDA_POSITIVE, &mag) &&
            !hda_table_column(t, "phase", HDA_DIM_ANGLE, HDA_OPTIONAL, &phase)) {
            /* Bands below, around and above the samples' middle, as the
             * targets' bands fall on a measurement. */
            const double mid = f[n / 2];
            const double bands[3][2] = {{mid / 3, mid}, {mid / 2, mid * 2}, {mid, mid * 3}};
            for (int b = 0; b < 3; b++) {
                hda_half_power hp;
                if (hda_half_power_sampled(f, mag, n, bands[b][0], bands[b][1], &hp) == HDA_OK &&
                    !(hp.eta >= 0 && hp.f_peak >= bands[b][0] && hp.f_peak <= bands[b][1]))
                    __builtin_trap(); /* a result outside its band, or a NaN */
            }
        }
        hda_table_cell_error(t, n - 1, "frequency", "fuzz");
        hda_table_free(t);
    }
    free(text);
    return 0;
}
