/* The JSON documents of analyze, modes, frf, design, verify and recommend:
 * one home for the `hda --json` output and the Python package's results. */
#ifndef HDA_DOCUMENT_H
#define HDA_DOCUMENT_H

#include <complex.h>
#include <stddef.h>
#include <stdio.h>
#include "hda/run.h" /* before design.h, which uses hda_half_power */
#include "hda/design.h"
#include "hda/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The most points of a curve: one response solve each, 0.1 ms at 120
 * elements and 0.7 ms at HDA_MAX_ELEMENTS. */
#define HDA_DOCUMENT_MAX_POINTS 2000

/* ---- Whole documents, computed in-process --------------------------------
 *
 * Runs command ("analyze", "modes", "frf", "design", "verify" or
 * "recommend") on a config and writes its `--json` document into a buffer
 * the caller frees with free().  config_file is the config's path; with
 * config_text non-NULL the config is that text (YAML or JSON) and
 * config_file only names it in messages (NULL: "<string>").  datadir is the
 * data directory (materials, rulebooks), plugin_path a colon-separated list
 * of plugin directories or files (NULL: none).  options_json is NULL or a
 * JSON object of the command's options, as on the command line:
 *   analyze:  {"modes": N}
 *   modes:    {"modes": N, "peaks": "lobe" | "energy"}
 *   frf:      {"points": N, "band": [LO, HI] (Hz), "open": BOOL,
 *              "frequencies_hz": [F, ...] (instead of the grid)}
 *   design:   {"jobs": N}
 * Returns HDA_OK, or HDA_ERULES for a design or verify whose rules failed
 * (the document is written, as the command writes it with exit status 1),
 * or another status with nothing written (*json_out NULL) and the located
 * message in hda_errmsg().  An unknown command or option key is HDA_EINPUT. */
int hda_document_json(const char *command, const char *config_file, const char *config_text,
                      const char *datadir, const char *plugin_path, const char *options_json,
                      char **json_out, size_t *len);

/* ---- The writers the CLI and hda_document_json() share ------------------ */

/* Writes s as a JSON string literal. */
void hda_json_string(FILE *out, const char *s);
/* Writes a rule's outcome as a JSON object: id, the section when section is
 * nonzero, severity, status, patch (1-based, where it concerns one) and
 * message. */
void hda_json_rule_outcome(FILE *out, const hda_rule_outcome *o, int section);
/* The JSON member "over_temperature": {points: [{temperature_c, half_power,
 * peak_hz} (a note instead where there is no peak)], worst,
 * worst_temperature_c} of n temperatures t (K). */
void hda_json_over_temperature(FILE *out, const double *t, const hda_half_power *hp,
                               const unsigned char *ok, int n);

/* analyze's document of a run analysis; returns the first failing patch
 * report's status. */
int hda_document_analyze(FILE *out, hda_analysis *an);

/* The modes and strain-energy lobes of `hda modes`. */
typedef struct hda_mode_table {
    hda_modes *modes;
    hda_lobe **lobes; /* per mode; NULL for a mode that is not bending */
    int *nlobes;
} hda_mode_table;
/* Solves nmodes bending modes of m (0: the config's analysis.modes) with
 * the moduli at the first mode's own frequency, and their lobes by def. */
int hda_mode_table_solve(const hda_model *m, int nmodes, hda_peak_def def, hda_mode_table *t);
void hda_mode_table_free(hda_mode_table *t);
void hda_document_modes(FILE *out, const hda_mode_table *t);

/* n frequencies from lo to hi, evenly spaced on a logarithmic scale. */
void hda_frf_log_grid(double lo, double hi, int n, double *f);
/* The receptance between the config's force_at and response_at points at
 * n frequencies f (Hz), loops closed when closed; a response that is not
 * finite is HDA_ENUMERIC naming the frequency. */
int hda_frf_response(const hda_model *m, int closed, int n, const double *f, double complex *H);
void hda_document_frf(FILE *out, int n, const double *f, const double complex *H);
/* The same document left open after its "frf" member, for a caller that
 * adds members (frf --measured) and closes it with "}\n". */
void hda_document_frf_curve(FILE *out, int n, const double *f, const double complex *H);

/* design's or verify's document (by d->kind); seconds is design's run
 * time.  Returns HDA_OK or the status of the loss factors over the
 * temperature range or of a patch report. */
int hda_document_design(FILE *out, hda_design *d, double seconds);
/* recommend's document. */
void hda_document_recommend(FILE *out, const hda_design *d);

#ifdef __cplusplus
}
#endif
#endif
