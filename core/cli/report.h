/* The --report FILE option of design, verify and analyze: one self-contained
 * HTML page (styles and SVG plots inline, nothing fetched) a colleague can
 * open or print. */
#ifndef HDA_CLI_REPORT_H
#define HDA_CLI_REPORT_H

#include "cli.h"

typedef struct cli_report {
    const char *path;  /* --report FILE; NULL: no report asked */
    cli_out out;
    FILE *warnings;    /* the warnings hda printed since cli_report_begin() */
    char *warn_text;
    size_t warn_len;
    long long date;    /* seconds since 1970 (SOURCE_DATE_EPOCH when set) */
} cli_report;

/* Opens r->path before the computation, refusing one of in (the config
 * among them), the file of the command's other output (-o; other may be
 * NULL or unopened) and a malformed SOURCE_DATE_EPOCH, and starts
 * collecting the warnings hda prints.  Does nothing when r->path is NULL.
 * Returns an exit status, after a message on failure. */
int cli_report_begin(cli_report *r, const cli_inputs *in, const cli_out *other);

/* Writes the report of a design (d->kind 0) or verification (1) of the
 * config file config: its plots are those of d's layout.  Returns an exit
 * status, after a message on failure (a refused number is left to
 * cli_report_end()). */
int cli_report_design(cli_report *r, hda_cli *cli, const char *config, hda_design *d);

/* Writes the report of hda analyze on config (cfg its loaded form, an the
 * analysis run).  Returns as cli_report_design(). */
int cli_report_analysis(cli_report *r, hda_cli *cli, const char *config, const hda_config *cfg,
                        hda_analysis *an);

/* Puts the report in place when rc is 0, else drops it; stops collecting
 * warnings either way.  Returns the exit status. */
int cli_report_end(int rc, cli_report *r);

#endif
