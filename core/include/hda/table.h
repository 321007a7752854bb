/* CSV tables whose header names each column with its unit ("frequency [Hz]"),
 * read into SI columns through the unit parser, with located messages. */
#ifndef HDA_TABLE_H
#define HDA_TABLE_H

#include <stdarg.h>
#include "hda/config.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct hda_table hda_table;

/* Flag of hda_table_column(): a missing column is no error, *values = NULL.
 * Beside the getters' flags of config.h, of which HDA_POSITIVE and
 * HDA_NONNEG also apply to a column's cells. */
enum { HDA_OPTIONAL = 1u << 8 };

/* Loads FILE ("-" for standard input): a header line "frequency [Hz],
 * magnitude [m/N], phase [deg]" (unit in [] ; also accepted "frequency (Hz)";
 * no unit, "[]" or "[-]" for a plain number), then rows of numbers separated
 * by commas.  Comment lines starting with '#' and blank lines are skipped.
 * A unit "dB re 1 U" (e.g. "magnitude [dB re 1 m/N]") means 20 log10 of the
 * value in U.  Returns HDA_OK and *out, which the caller frees with
 * hda_table_free(); HDA_EINPUT with "file:line:column: ..." for an unreadable
 * file, a bad header, a non-numeric or non-finite cell, a ragged row or a
 * table without rows; HDA_ENOMEM. */
int hda_table_load(const char *file, hda_table **out);
/* Same from text in memory; name is used in messages. */
int hda_table_load_string(const char *text, const char *name, hda_table **out);
/* Number of data rows (at least 1 for a loaded table). */
int hda_table_rows(const hda_table *t);
/* Number of columns, and column i's name and unit text as the header wrote
 * them ("" for none); owned by the table. */
int hda_table_columns(const hda_table *t);
const char *hda_table_column_name(const hda_table *t, int i);
const char *hda_table_column_unit(const hda_table *t, int i);
/* The name the table was loaded under ("<stdin>" for "-"). */
const char *hda_table_file(const hda_table *t);
/* Column NAME (case-insensitive) converted to SI with dimension DIM by
 * hda_unit_parse, into *values (hda_table_rows() entries, owned by the table,
 * valid until the next call for the same column or hda_table_free()).  flags:
 * HDA_OPTIONAL -> *values = NULL and HDA_OK if absent; HDA_POSITIVE /
 * HDA_NONNEG check every cell.  Returns HDA_OK, or HDA_EINPUT located at the
 * header (missing column, unit of the wrong dimension, no unit where one is
 * needed) or at the cell (sign, a converted value out of range); HDA_ENOMEM. */
int hda_table_column(const hda_table *t, const char *name, hda_dim dim, unsigned flags,
                     const double **values);
/* Records "file:line:column: column 'NAME': MESSAGE" for data row ROW
 * (0-based) of column NAME with hda_error() and returns HDA_EINPUT, so that
 * a caller's own checks of the values (increasing frequencies) are located
 * like the reader's. */
int hda_table_cell_error(const hda_table *t, int row, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
void hda_table_free(hda_table *t);

#ifdef __cplusplus
}
#endif
#endif
