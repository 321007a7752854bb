/* A measured FRF (--measured FILE.csv of hda frf and hda plot): loaded and
 * checked, and its target peaks set beside the model's. */
#ifndef HDA_CLI_MEASURED_H
#define HDA_CLI_MEASURED_H

#include <stdio.h>
#include "cli.h"

/* The fewest rows a measured FRF may hold: a peak and its two half-power
 * points need a few samples each. */
#define CLI_MEASURED_MIN_POINTS 8

/* The columns of a measured FRF in SI, owned by the table. */
typedef struct cli_measured {
    hda_table *table;
    int n;
    const double *f;     /* Hz, increasing */
    const double *mag;   /* m/N, positive */
    const double *phase; /* rad, NULL when the file has no phase column */
} cli_measured;

/* Loads file: a header naming the columns frequency (a frequency unit),
 * magnitude (a receptance: m/N, mm/N, um/N, nm/N, or "dB re 1 m/N") and
 * optionally phase (an angle: rad, deg), then at least
 * CLI_MEASURED_MIN_POINTS rows with increasing frequencies and positive
 * magnitudes.  Returns HDA_OK, or HDA_EINPUT with a located message
 * (hda_errmsg); the caller frees *out with cli_measured_free(). */
int cli_measured_load(const char *file, cli_measured *out);
void cli_measured_free(cli_measured *m);

/* One target mode: the band its peak is looked for in (hda_mode_band
 * between the model's neighbouring modes), the model's half-power figures
 * of the receptance force_at -> response_at with the loops closed, and the
 * measured ones in the same band; a figure that is missing has its note. */
typedef struct cli_peak_pair {
    int mode;
    double band[2];
    int has_model, has_measured;
    hda_half_power model, measured;
    char model_note[HDA_NOTE_LEN], measured_note[HDA_NOTE_LEN];
} cli_peak_pair;

/* The pairs of cfg's design targets (design.targets, by default the
 * analysed modes) into out (HDA_MAX_DESIGN_TARGETS entries), their number
 * into *n.  Returns an hda status (the model's modes or plugins failing). */
int cli_measured_compare(hda_cli *cli, const hda_config *cfg, const cli_measured *meas,
                         cli_peak_pair *out, int *n);

/* The comparison as a text table (the response named from cfg), as CSV
 * rows under a header, or as the JSON member "measured": {...}.  Return an
 * hda status (HDA_ENUMERIC when a number would not be finite). */
int cli_measured_text(FILE *out, const hda_config *cfg, const cli_measured *meas,
                      const cli_peak_pair *p, int n);
int cli_measured_csv(FILE *out, const cli_peak_pair *p, int n);
int cli_measured_json(FILE *out, const cli_measured *meas, const cli_peak_pair *p, int n);

#endif
