/* The HTML report of design, verify and analyze, rendered from the structs
 * their text reports print (hda_design, hda_analysis_result). */
#include "report.h"
#include <errno.h>
#include <libgen.h>
#include <limits.h>
#include <nettle/sha2.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

/* No request may leave the page: everything it needs is inline, and the
 * policy refuses the rest (scripts, fonts, images, frames, forms). */
#define REPORT_CSP                                                                            \
    "default-src 'none'; style-src 'unsafe-inline'; img-src data:; base-uri 'none'; "       \
    "form-action 'none'"

#define REPORT_CSS                                                                            \
    "body{font:14px/1.45 sans-serif;color:#222;max-width:1100px;margin:1em auto;"            \
    "padding:0 1em}\n"                                                                        \
    "h1{font-size:1.6em;margin:.2em 0}h2{font-size:1.25em;border-bottom:1px solid #999;"     \
    "margin-top:1.6em}h3{font-size:1.05em}\n"                                                 \
    "table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #bbb;"              \
    "padding:2px 6px;text-align:left;vertical-align:top}\n"                                   \
    "th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\n"          \
    ".verdict{padding:.5em 1em;font-weight:bold;border:2px solid}\n"                          \
    ".verdict.pass{border-color:#2a7;background:#e8f6ee}"                                    \
    ".verdict.fail{border-color:#c33;background:#fbe9e9}\n"                                   \
    "tr.fail td.status{color:#b00;font-weight:bold}tr.warn td.status{color:#a60}"            \
    "tr.pass td.status{color:#176}\n"                                                         \
    "tr.winner{background:#fff6d5}pre{background:#f6f6f6;padding:.6em;overflow-x:auto;"      \
    "white-space:pre-wrap}\n"                                                                 \
    "figure{margin:1em 0}figure svg{width:100%;height:auto;display:block}"                   \
    "figcaption{font-style:italic}\n"                                                         \
    "@media print{body{max-width:none;margin:0;font-size:11pt}"                              \
    "section{break-before:page}section.first{break-before:auto}"                             \
    "table,figure,tr,pre{break-inside:avoid}thead{display:table-header-group}"               \
    "h2,h3{break-after:avoid}figure svg{max-width:100%;max-height:24cm}"                     \
    ".verdict{-webkit-print-color-adjust:exact;print-color-adjust:exact}}\n"

/* ---- Escaping and small pieces ------------------------------------------ */

/* Writes n bytes of s with the characters HTML gives meaning escaped. */
static void html_bytes(FILE *out, const char *s, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        switch (s[i]) {
        case '&': fputs("&amp;", out); break;
        case '<': fputs("&lt;", out); break;
        case '>': fputs("&gt;", out); break;
        case '"': fputs("&quot;", out); break;
        case '\'': fputs("&#39;", out); break;
        default: fputc(s[i], out);
        }
    }
}

static void html(FILE *out, const char *s) { html_bytes(out, s ? s : "", s ? strlen(s) : 0); }

/* A table cell holding the text s, escaped. */
static void td_text(FILE *out, const char *s)
{
    fputs("<td>", out);
    html(out, s);
    fputs("</td>", out);
}

/* A numeric cell; the format takes one double (hda_print refuses a
 * non-finite one and the report is then dropped at its commit). */
static void td_num(FILE *out, const char *key, const char *fmt, double v)
{
    fputs("<td class=\"n\">", out);
    hda_print_named(out, key, fmt, v);
    fputs("</td>", out);
}

static void td_none(FILE *out) { fputs("<td class=\"n\">\u2013</td>", out); }

static void th_row(FILE *out, const char *const *head, int n)
{
    fputs("<thead><tr>", out);
    for (int i = 0; i < n; i++) {
        fputs("<th>", out);
        html(out, head[i]);
        fputs("</th>", out);
    }
    fputs("</tr></thead>\n", out);
}

/* A two-column row of the key/value tables. */
static void kv_text(FILE *out, const char *key, const char *value)
{
    fputs("<tr><th>", out);
    html(out, key);
    fputs("</th>", out);
    td_text(out, value);
    fputs("</tr>\n", out);
}

/* ---- Provenance ----------------------------------------------------------- */

/* Reads the whole file into *buf (NUL-terminated); an hda status. */
static int slurp(const char *file, char **buf, size_t *len)
{
    FILE *f = fopen(file, "rb");
    if (!f)
        return hda_error(HDA_EINPUT, "cannot read %s for the report: %s", file, strerror(errno));
    char *mem = NULL;
    size_t n = 0;
    FILE *m = open_memstream(&mem, &n);
    char chunk[8192];
    size_t got;
    int rc = m ? HDA_OK : hda_error(HDA_ENOMEM, "out of memory reading %s", file);
    while (!rc && (got = fread(chunk, 1, sizeof chunk, f)) > 0)
        if (fwrite(chunk, 1, got, m) != got)
            rc = hda_error(HDA_ENOMEM, "out of memory reading %s", file);
    if (!rc && ferror(f))
        rc = hda_error(HDA_EINPUT, "cannot read %s for the report: %s", file, strerror(errno));
    fclose(f);
    if (m && fclose(m) && !rc)
        rc = hda_error(HDA_ENOMEM, "out of memory reading %s", file);
    if (rc) {
        free(mem);
        return rc;
    }
    *buf = mem;
    *len = n;
    return HDA_OK;
}

/* The SHA-256 of n bytes as 64 lowercase hex digits (nettle). */
static void sha256_hex(const char *data, size_t n, char hex[2 * SHA256_DIGEST_SIZE + 1])
{
    struct sha256_ctx ctx;
    uint8_t digest[SHA256_DIGEST_SIZE];
    sha256_init(&ctx);
    sha256_update(&ctx, n, (const uint8_t *)data);
    sha256_digest(&ctx, SHA256_DIGEST_SIZE, digest);
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
        snprintf(hex + 2 * i, 3, "%02x", digest[i]);
}

/* The report's date: SOURCE_DATE_EPOCH (reproducible-builds.org) when set,
 * else now.  HDA_EINPUT for a value that is not a whole number of seconds. */
static int report_date(long long *out)
{
    const char *s = getenv("SOURCE_DATE_EPOCH");
    if (!s) {
        *out = (long long)time(NULL);
        return HDA_OK;
    }
    char *end;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    /* 253402300799 is 9999-12-31T23:59:59Z, the last date ISO 8601 writes in four digits. */
    if (!*s || *end || errno || v < 0 || v > 253402300799LL)
        return hda_error(HDA_EINPUT, "SOURCE_DATE_EPOCH: expected a whole number of seconds "
                         "since 1970 from 0 to 253402300799, got '%s'", s);
    *out = v;
    return HDA_OK;
}

/* The document's head (policy, styles) and its title. */
static void write_head(FILE *out, const char *command, const hda_config *cfg)
{
    fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<meta http-equiv=\"Content-Security-Policy\" content=\"" REPORT_CSP "\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>",
          out);
    fprintf(out, "hda %s: ", command);
    html(out, cfg->name);
    fputs("</title>\n<style>\n" REPORT_CSS "</style>\n</head>\n<body>\n", out);
    fprintf(out, "<h1>hda %s: ", command);
    html(out, cfg->name);
    fputs("</h1>\n", out);
}

static void write_provenance(FILE *out, const cli_report *r, const hda_cli *cli,
                             const char *command, const char *config, const char *hash,
                             const char *rulebook)
{
    char date[32];
    const time_t t = (time_t)r->date;
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &tm);
    fputs("<section class=\"first\" id=\"provenance\">\n<h2>Provenance</h2>\n"
          "<table class=\"kv\">\n", out);
    kv_text(out, "hda version", HDA_VERSION);
    kv_text(out, "command", command);
    kv_text(out, "config file", config);
    kv_text(out, "config SHA-256", hash);
    kv_text(out, "rulebook", rulebook);
    kv_text(out, "date (UTC)", date);
    fputs("</table>\n<h3>Plugins loaded</h3>\n<table>\n", out);
    static const char *const head[] = {"method", "version", "summary"};
    th_row(out, head, 3);
    fputs("<tbody>\n", out);
    for (int k = 0; k < cli->plugins.n; k++) {
        const hda_method *m = cli->plugins.plugin[k].method;
        fputs("<tr>", out);
        td_text(out, m->name);
        td_text(out, m->version);
        td_text(out, m->summary);
        fputs("</tr>\n", out);
    }
    fputs("</tbody></table>\n</section>\n", out);
}

/* ---- The beam and the config ----------------------------------------------- */

static void write_beam(FILE *out, const hda_config *cfg)
{
    fputs("<section id=\"beam\">\n<h2>Beam</h2>\n<table class=\"kv\">\n", out);
    fputs("<tr><th>length</th>", out);
    td_num(out, "length", "%.6g mm", 1e3 * cfg->beam.length);
    fputs("</tr>\n<tr><th>width</th>", out);
    td_num(out, "width", "%.6g mm", 1e3 * cfg->beam.width);
    fputs("</tr>\n<tr><th>thickness</th>", out);
    td_num(out, "thickness", "%.6g mm", 1e3 * cfg->beam.thickness);
    fputs("</tr>\n", out);
    kv_text(out, "material", cfg->beam.material->name);
    fputs("<tr><th>density</th>", out);
    td_num(out, "density", "%.6g kg/m\u00B3", cfg->beam.material->density);
    fputs("</tr>\n<tr><th>Young's modulus</th>", out);
    td_num(out, "youngs_modulus", "%.6g GPa", 1e-9 * cfg->beam.material->youngs_modulus);
    fputs("</tr>\n", out);
    char bc[64];
    snprintf(bc, sizeof bc, "%s at x = 0, %s at x = L", hda_bc_name(cfg->beam.bc[0]),
             hda_bc_name(cfg->beam.bc[1]));
    kv_text(out, "supports", bc);
    double t[HDA_MAX_TEMPERATURES];
    const int nt = hda_config_temperatures(cfg, t, HDA_MAX_TEMPERATURES);
    fputs("<tr><th>temperature</th><td class=\"n\">", out);
    if (nt > 1)
        hda_print(out, "%g to %g \u00B0C (%d points)", t[0] - 273.15, t[nt - 1] - 273.15, nt);
    else
        hda_print(out, "%g \u00B0C", cfg->analysis.temperature - 273.15);
    fputs("</td></tr>\n</table>\n</section>\n", out);
}

static void write_config(FILE *out, const char *config, const char *text, size_t len)
{
    fputs("<section id=\"config\">\n<h2>Config</h2>\n<p>The file ", out);
    html(out, config);
    fputs(" as read:</p>\n<pre class=\"config\">", out);
    html_bytes(out, text, len);
    fputs("</pre>\n</section>\n", out);
}

/* ---- Plots --------------------------------------------------------------- */

/* The plots drawn for the report, as HTML figures in memory. */
typedef struct report_plots {
    FILE *fp;
    char *text;
    size_t len;
    int n;
} report_plots;

/* What each plot of cli_plot_svg() shows, by its file stem. */
static void plot_caption(const char *stem, char *buf, size_t len)
{
    int mode;
    if (!strcmp(stem, "frf"))
        snprintf(buf, len, "Receptance |w/F| between analysis.force_at and response_at: the "
                 "bare beam, each patch alone, all patches (loops closed).");
    else if (sscanf(stem, "energy-mode%d", &mode) == 1)
        snprintf(buf, len, "Mode %d: strain-energy density per layer along the beam, with "
                 "the mode shape.", mode);
    else if (!strcmp(stem, "layout"))
        snprintf(buf, len, "The layout to scale (thickness exaggerated).");
    else if (!strcmp(stem, "temperature"))
        snprintf(buf, len, "Each mode's half-power loss factor against temperature.");
    else
        snprintf(buf, len, "%s", stem);
}

/* Copies cairo's SVG document into the page: without its XML declaration
 * (no place for one inside HTML) and with every id, and every reference to
 * one, prefixed by the plot's number, since cairo numbers the glyphs and
 * clips of each document from 1 and the page holds several. */
static void svg_inline(FILE *out, const char *svg, size_t len, int k)
{
    const char *p = svg, *end = svg + len;
    if (len > 5 && !strncmp(p, "<?xml", 5)) {
        const char *q = memchr(p, '>', len);
        p = q ? q + 1 : end;
        while (p < end && (*p == '\n' || *p == '\r'))
            p++;
    }
    static const char *const refs[] = {"id=\"", "href=\"#", "url(#"};
    while (p < end) {
        int hit = -1;
        for (int i = 0; i < 3 && hit < 0; i++) {
            const size_t n = strlen(refs[i]);
            if ((size_t)(end - p) >= n && !memcmp(p, refs[i], n))
                hit = i;
        }
        if (hit < 0) {
            fputc(*p++, out);
            continue;
        }
        fputs(refs[hit], out);
        fprintf(out, "hda-plot%d-", k);
        p += strlen(refs[hit]);
    }
}

static int collect_plot(void *ctx, const char *stem, const char *svg, size_t len)
{
    report_plots *pl = ctx;
    char caption[200];
    plot_caption(stem, caption, sizeof caption);
    fprintf(pl->fp, "<figure id=\"plot-%s\">\n", stem);
    svg_inline(pl->fp, svg, len, ++pl->n);
    fputs("<figcaption>", pl->fp);
    html(pl->fp, caption);
    fputs("</figcaption>\n</figure>\n", pl->fp);
    return HDA_OK;
}

/* Draws cfg's plots into pl; an hda status. */
static int draw_plots(hda_cli *cli, const hda_config *cfg, report_plots *pl)
{
    memset(pl, 0, sizeof *pl);
    pl->fp = open_memstream(&pl->text, &pl->len);
    if (!pl->fp)
        return hda_error(HDA_ENOMEM, "out of memory for the report's plots");
    int rc = cli_plot_svg(cli, cfg, collect_plot, pl);
    if (fclose(pl->fp) && !rc)
        rc = hda_error(HDA_ENOMEM, "out of memory for the report's plots");
    pl->fp = NULL;
    return rc;
}

static void write_plots(FILE *out, const report_plots *pl)
{
    fputs("<section id=\"plots\">\n<h2>Plots</h2>\n", out);
    fwrite(pl->text, 1, pl->len, out);
    fputs("</section>\n", out);
}

/* ---- Warnings ------------------------------------------------------------ */

static void on_warning(void *ctx, const char *text, size_t len)
{
    cli_report *r = ctx;
    if (r->warnings)
        fwrite(text, 1, len, r->warnings);
}

static void write_warnings(FILE *out, cli_report *r)
{
    /* The list as it stands: later warnings (none are expected after the
     * report is rendered) reach only stderr. */
    fflush(r->warnings);
    fputs("<section id=\"warnings\">\n<h2>Warnings</h2>\n", out);
    if (!r->warn_len || !r->warn_text) {
        fputs("<p>hda printed no warnings.</p>\n</section>\n", out);
        return;
    }
    fputs("<p>As hda printed them on standard error:</p>\n<ul class=\"warnings\">\n", out);
    const char *p = r->warn_text, *end = r->warn_text + r->warn_len;
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *stop = nl ? nl : end;
        fputs("<li>", out);
        html_bytes(out, p, (size_t)(stop - p));
        fputs("</li>\n", out);
        p = nl ? nl + 1 : end;
    }
    fputs("</ul>\n</section>\n", out);
}

/* ---- Design and verify --------------------------------------------------- */

static void describe(const hda_patch *p, char *buf, size_t len)
{
    buf[0] = '\0';
    if (p->method->patch_describe)
        p->method->patch_describe(p->method_state, p->state, buf, len);
}

static void write_verdict(FILE *out, const hda_design *d)
{
    int counts[5] = {0};
    for (int i = 0; i < d->noutcome; i++)
        counts[d->outcome[i].status]++;
    const int failures = hda_design_failures(d);
    fprintf(out, "<p class=\"verdict %s\">", failures ? "fail" : "pass");
    if (failures)
        fprintf(out, "The %s FAILS: %d error rule%s failed (exit status 1).", d->kind ? "layout" : "design",
                failures, failures == 1 ? "" : "s");
    else
        fprintf(out, "The %s passes every error rule.", d->kind ? "layout" : "design");
    fprintf(out, " Rules: %d pass, %d warn, %d fail, %d n/a, %d unchecked.</p>\n",
            counts[HDA_RULE_PASS], counts[HDA_RULE_WARN], counts[HDA_RULE_FAIL],
            counts[HDA_RULE_NA], counts[HDA_RULE_NO_KIND]);
}

static void write_targets(FILE *out, const hda_design *d)
{
    fputs("<section id=\"targets\">\n<h2>Targets</h2>\n<p>Highest mode first, as the design "
          "assigns them (§5.1).</p>\n<table class=\"targets\">\n", out);
    static const char *const head[] = {"mode", "bare f [Hz]", "strain-energy peak x/L",
                                       "peak max x/L", "amplitude [mm]", "mass budget [g]",
                                       "method"};
    th_row(out, head, 7);
    fputs("<tbody>\n", out);
    for (int t = 0; t < d->ntarget; t++) {
        const hda_design_target *tg = &d->target[t];
        const hda_target_result *tr = &d->result[t];
        fputs("<tr>", out);
        fprintf(out, "<td class=\"n\">%d</td>", tg->mode);
        td_num(out, "target frequency", "%.2f", tg->f_hz);
        if (tg->has_peak) {
            fputs("<td class=\"n\">", out);
            hda_print(out, "%.3f\u2013%.3f", tg->lobe[0], tg->lobe[1]);
            fputs("</td>", out);
            td_num(out, "peak max", "%.3f", tg->peak_max);
        } else {
            fputs("<td>no strain-energy peak</td>", out);
            td_none(out);
        }
        if (tg->amplitude > 0)
            td_num(out, "amplitude", "%.3g", 1e3 * tg->amplitude);
        else
            td_none(out);
        if (tg->budget_kg > 0)
            td_num(out, "budget", "%.2f", 1e3 * tg->budget_kg);
        else
            td_none(out);
        if (tr->patch >= 0)
            td_text(out, d->layout->patch[tr->patch].method->name);
        else
            td_text(out, "no patch");
        fputs("</tr>\n", out);
    }
    fputs("</tbody></table>\n</section>\n", out);
}

/* The candidates of each target, the winner marked (design only). */
static void write_candidates(FILE *out, const hda_design *d, const char *ranked)
{
    fputs("<section id=\"candidates\">\n<h2>Candidates</h2>\n", out);
    if (d->kind) {
        fputs("<p>hda verify evaluates the given layout only: there are no candidates.</p>\n"
              "</section>\n", out);
        return;
    }
    hda_print(out, "<p>%d candidate models evaluated. Each method's best candidate per "
              "target; the winner (&#9733;) has the best loss factor within the mass budget.</p>\n",
              d->evaluated);
    for (int t = 0; t < d->ntarget; t++) {
        const hda_target_result *tr = &d->result[t];
        fprintf(out, "<h3>Mode %d</h3>\n<table class=\"candidates\">\n", tr->mode);
        static const char *const head[] = {"", "method", "evaluated", "best", "value",
                                           "candidate"};
        th_row(out, head, 6);
        fputs("<tbody>\n", out);
        for (int k = 0; k < tr->nmethod; k++) {
            const hda_method_best *b = &tr->best[k];
            const int win = k == tr->chosen;
            fprintf(out, "<tr%s><td>%s</td>", win ? " class=\"winner\"" : "",
                    win ? "&#9733; winner" : "");
            td_text(out, b->method->name);
            fprintf(out, "<td class=\"n\">%d</td>", b->evaluated);
            if (b->ok) {
                td_text(out, b->method->merit_name ? b->method->merit_name : ranked);
                td_num(out, "eta", "%.4f", b->eta);
                td_text(out, b->summary);
            } else {
                td_text(out, "none");
                td_none(out);
                td_text(out, b->why);
            }
            fputs("</tr>\n", out);
        }
        fputs("</tbody></table>\n", out);
        if (tr->forced_active)
            fputs("<p>Active by the ordering rule: a higher target took AD.</p>\n", out);
        if (tr->chosen >= 0 && *tr->best[tr->chosen].placed) {
            fputs("<p>Placed: ", out);
            html(out, tr->best[tr->chosen].placed);
            fputs("</p>\n", out);
        }
        if (*tr->dropped) {
            fputs("<p>", out);
            html(out, tr->best[tr->chosen].method->name);
            fputs(" patch ", out);
            html(out, tr->dropped);
            fputs("</p>\n", out);
        }
    }
    fputs("</section>\n", out);
}

/* The layout's patches as a table and their masses, inside the open
 * section: design's (d given) with the target each serves, analyze's
 * (d NULL) without that column. */
static void patch_table(FILE *out, const hda_model *m, double L, const hda_design *d)
{
    if (!m->npatch) {
        fputs("<p>The layout has no patches.</p>\n", out);
    } else {
        fputs("<table class=\"layout\">\n", out);
        static const char *const head[] = {"patch", "method", "target", "span x/L",
                                           "span [mm]", "mass [g]", "description"};
        static const char *const head_plain[] = {"patch", "method", "span x/L", "span [mm]",
                                                 "mass [g]", "description"};
        if (d)
            th_row(out, head, 7);
        else
            th_row(out, head_plain, 6);
        fputs("<tbody>\n", out);
        for (int p = 0; p < m->npatch; p++) {
            const hda_patch *pt = &m->patch[p];
            char desc[256];
            describe(pt, desc, sizeof desc);
            fprintf(out, "<tr><td class=\"n\">%d</td>", p + 1);
            td_text(out, pt->method->name);
            if (d) {
                const int t = d->patch_target ? d->patch_target[p] : -1;
                if (t >= 0)
                    fprintf(out, "<td class=\"n\">mode %d</td>", d->target[t].mode);
                else
                    td_none(out);
            }
            fputs("<td class=\"n\">", out);
            hda_print(out, "%.3f\u2013%.3f</td><td class=\"n\">%.1f\u2013%.1f</td>",
                      pt->span[0], pt->span[1], 1e3 * L * pt->span[0], 1e3 * L * pt->span[1]);
            td_num(out, "patch mass", "%.2f", 1e3 * pt->mass);
            td_text(out, desc);
            fputs("</tr>\n", out);
        }
        fputs("</tbody></table>\n", out);
    }
    fputs("<p>Mass: beam ", out);
    hda_print(out, "%.2f g", 1e3 * m->beam_mass);
    for (int p = 0; p < m->npatch; p++)
        hda_print(out, ", patch %d %.2f g", p + 1, 1e3 * m->patch[p].mass);
    fputs(".</p>\n", out);
}

static void write_layout(FILE *out, const hda_design *d)
{
    fputs("<section id=\"layout\">\n<h2>Layout</h2>\n", out);
    patch_table(out, d->layout, d->cfg->beam.length, d);
    fputs("</section>\n", out);
}

/* A table of loss factors over temperature: one row per mode with its
 * points and the worst. */
static void temperature_table_head(FILE *out, const double *t, int n)
{
    fputs("<table class=\"temperature\">\n<thead><tr><th>mode</th>", out);
    for (int k = 0; k < n; k++)
        hda_print(out, "<th>%g \u00B0C</th>", t[k] - 273.15);
    fputs("<th>worst</th></tr></thead>\n<tbody>\n", out);
}

static void temperature_table_row(FILE *out, int mode, const double *t,
                                  const hda_half_power *hp, const unsigned char *ok, int n)
{
    fprintf(out, "<tr><td class=\"n\">%d</td>", mode);
    for (int k = 0; k < n; k++)
        if (ok[k])
            td_num(out, "eta over temperature", "%.4f", hp[k].eta);
        else
            td_text(out, "no peak");
    int at;
    const double w = hda_worst_over_temperature(n, hp, ok, &at);
    fputs("<td class=\"n\">", out);
    hda_print(out, "%.4f at %g \u00B0C", w, t[at] - 273.15);
    fputs("</td></tr>\n", out);
}

/* Loss factors of each target on the layout, and over the temperature
 * range when there is one.  Returns an hda status. */
static int write_loss_factors(FILE *out, hda_design *d)
{
    const hda_config *cfg = d->cfg;
    fputs("<section id=\"loss-factors\">\n<h2>Loss factors</h2>\n<table class=\"loss\">\n", out);
    static const char *const head[] = {"mode", "measure", "bare beam", "alone", "in the layout",
                                       "f layout [Hz]", "\u0394f [Hz]", "peak [Hz]",
                                       "a_max [mm]", "gain margin"};
    th_row(out, head, 10);
    fputs("<tbody>\n", out);
    for (int t = 0; t < d->ntarget; t++) {
        const hda_target_result *tr = &d->result[t];
        const hda_method *pm = tr->patch >= 0 ? d->layout->patch[tr->patch].method : NULL;
        fprintf(out, "<tr><td class=\"n\">%d</td>", tr->mode);
        td_text(out, pm && pm->merit_name ? pm->merit_name : "eta (half-power)");
        td_num(out, "eta bare", "%.4g", tr->eta_bare);
        if (tr->eta_alone > 0)
            td_num(out, "eta alone", "%.4f", tr->eta_alone);
        else
            td_none(out);
        if (tr->has_hybrid)
            td_num(out, "eta in the layout", "%.4f", tr->eta_hybrid);
        else
            td_text(out, tr->patch >= 0 ? "no half-power peak" : "no patch");
        td_num(out, "f layout", "%.2f", tr->f_layout);
        td_num(out, "delta f", "%+.2f", tr->f_layout - tr->f_bare);
        if (tr->has_hybrid)
            td_num(out, "peak", "%.2f", tr->f_hybrid);
        else
            td_none(out);
        if (tr->a_max > 0)
            td_num(out, "a_max", "%.3g", 1e3 * tr->a_max);
        else
            td_none(out);
        if (tr->gain_margin > 0)
            td_num(out, "gain margin", "%.3g", tr->gain_margin);
        else
            td_none(out);
        fputs("</tr>\n", out);
    }
    fputs("</tbody></table>\n", out);
    if (d->layout->npatch)
        hda_print(out, "<p>a_max: the largest displacement amplitude at x/L %.3g.</p>\n",
                  cfg->analysis.response_at);
    double temps[HDA_MAX_TEMPERATURES];
    hda_half_power hp[HDA_MAX_TEMPERATURES];
    unsigned char ok[HDA_MAX_TEMPERATURES];
    int header = 0;
    for (int t = 0; t < d->ntarget; t++) {
        if (d->result[t].patch < 0)
            continue;
        const int n = hda_design_over_temperature(d, t, temps, hp, ok);
        if (n < 0)
            return -n;
        if (!n)
            continue;
        if (!header++) {
            hda_print(out, "<h3>Over temperature</h3>\n<p>Half-power loss factor of each "
                      "target on the layout from %g to %g \u00B0C.</p>\n", temps[0] - 273.15,
                      temps[n - 1] - 273.15);
            temperature_table_head(out, temps, n);
        }
        temperature_table_row(out, d->result[t].mode, temps, hp, ok, n);
    }
    if (header)
        fputs("</tbody></table>\n", out);
    fputs("</section>\n", out);
    return HDA_OK;
}

static const char *status_class(hda_rule_status s)
{
    switch (s) {
    case HDA_RULE_PASS: return "pass";
    case HDA_RULE_WARN: return "warn";
    case HDA_RULE_FAIL: return "fail";
    case HDA_RULE_NA: return "na";
    default: return "unchecked";
    }
}

static void write_rules(FILE *out, const hda_design *d)
{
    fputs("<section id=\"rules\">\n<h2>Rules</h2>\n", out);
    fputs("<p>Rulebook ", out);
    html(out, d->rules->name);
    fputs(". A failing rule of severity error fails the design; one of severity warning "
          "warns.</p>\n<table class=\"rules\">\n", out);
    static const char *const head[] = {"status", "rule", "section", "severity", "patch",
                                       "message"};
    th_row(out, head, 6);
    fputs("<tbody>\n", out);
    for (int i = 0; i < d->noutcome; i++) {
        const hda_rule_outcome *o = &d->outcome[i];
        fprintf(out, "<tr class=\"%s\"><td class=\"status\">", status_class(o->status));
        html(out, hda_rule_status_name(o->status));
        fputs("</td>", out);
        td_text(out, o->rule->id);
        fputs("<td>\u00A7", out);
        html(out, o->rule->section);
        fputs("</td>", out);
        td_text(out, o->rule->error ? "error" : "warning");
        if (o->patch >= 0)
            fprintf(out, "<td class=\"n\">%d</td>", o->patch + 1);
        else
            td_none(out);
        td_text(out, o->message);
        fputs("</tr>\n", out);
    }
    fputs("</tbody></table>\n</section>\n", out);
}

/* ---- The page ------------------------------------------------------------ */

/* The directory of path, resolved, and its last component: what two names
 * of one file not yet created share. */
static int resolved_place(const char *path, char *dir, char *base)
{
    char a[PATH_MAX], b[PATH_MAX];
    snprintf(a, sizeof a, "%s", path);
    snprintf(b, sizeof b, "%s", path);
    snprintf(base, NAME_MAX + 1, "%s", basename(b));
    return realpath(dirname(a), dir) ? 0 : -1;
}

/* Whether the output targets a and b (links followed) are one file. */
static int same_output(const char *a, const char *b)
{
    struct stat sa, sb;
    if (stat(a, &sa) == 0 && stat(b, &sb) == 0)
        return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    char da[PATH_MAX], db[PATH_MAX], ba[NAME_MAX + 1], bb[NAME_MAX + 1];
    return !resolved_place(a, da, ba) && !resolved_place(b, db, bb) && !strcmp(da, db) &&
           !strcmp(ba, bb);
}

int cli_report_begin(cli_report *r, const cli_inputs *in, const cli_out *other)
{
    r->out = (cli_out){.fd = -1};
    if (!r->path)
        return 0;
    /* The report is never standard output: the text report goes there. */
    int rc = !strcmp(r->path, "-")
                 ? hda_error(HDA_EINPUT, "--report needs a file name, not '-' (the text "
                             "report is on standard output)")
                 : report_date(&r->date);
    if (!rc)
        rc = cli_out_open(&r->out, r->path, in);
    if (!rc && other && other->target && r->out.target &&
        same_output(other->target, r->out.target))
        rc = hda_error(HDA_EINPUT, "cannot write the report %s: it is the same file as the "
                       "output %s", r->path, other->name);
    if (!rc && !(r->warnings = open_memstream(&r->warn_text, &r->warn_len)))
        rc = hda_error(HDA_ENOMEM, "out of memory for the report's warnings");
    if (rc) {
        cli_out_abort(&r->out);
        return cli_fail(rc);
    }
    hda_warn_observe(on_warning, r);
    return 0;
}

/* The parts every report shares around its body: the config's bytes, their
 * hash and the plots of plot_cfg. */
typedef struct report_inputs {
    char *text;
    size_t len;
    char hash[2 * SHA256_DIGEST_SIZE + 1];
    report_plots plots;
} report_inputs;

static int inputs_read(hda_cli *cli, const char *config, const hda_config *plot_cfg,
                       report_inputs *ri)
{
    memset(ri, 0, sizeof *ri);
    int rc = slurp(config, &ri->text, &ri->len);
    if (rc)
        return rc;
    sha256_hex(ri->text, ri->len, ri->hash);
    return draw_plots(cli, plot_cfg, &ri->plots);
}

static void inputs_free(report_inputs *ri)
{
    free(ri->text);
    free(ri->plots.text);
}

static void write_tail(FILE *out, cli_report *r, const char *config, const report_inputs *ri)
{
    write_plots(out, &ri->plots);
    write_warnings(out, r);
    write_config(out, config, ri->text, ri->len);
    fputs("</body>\n</html>\n", out);
}

int cli_report_design(cli_report *r, hda_cli *cli, const char *config, hda_design *d)
{
    if (!r->path)
        return 0;
    FILE *out = r->out.fp;
    const hda_config *cfg = d->cfg;
    const char *command = d->kind ? "verify" : "design";
    report_inputs ri;
    /* design plots the layout it wrote and verified; verify the given one. */
    int rc = inputs_read(cli, config, d->layout_cfg ? d->layout_cfg : cfg, &ri);
    if (rc) {
        inputs_free(&ri);
        return cli_fail(rc);
    }
    write_head(out, command, cfg);
    write_verdict(out, d);
    write_provenance(out, r, cli, command, config, ri.hash, d->rules->name);
    write_beam(out, cfg);
    double temps[HDA_MAX_TEMPERATURES];
    const int nt = hda_config_temperatures(cfg, temps, HDA_MAX_TEMPERATURES);
    char ranked[64] = "eta";
    if (nt > 1)
        snprintf(ranked, sizeof ranked, "worst eta over %g\u2013%g \u00B0C", temps[0] - 273.15,
                 temps[nt - 1] - 273.15);
    write_targets(out, d);
    write_candidates(out, d, ranked);
    write_layout(out, d);
    rc = write_loss_factors(out, d);
    write_rules(out, d);
    write_tail(out, r, config, &ri);
    inputs_free(&ri);
    return rc ? cli_fail(rc) : 0;
}

/* analyze's table of modes and its notes, and the loss factors over the
 * temperature range when there is one. */
static void write_modes(FILE *out, const hda_config *cfg, const hda_analysis *an,
                        const hda_analysis_result *res)
{
    fputs("<section id=\"loss-factors\">\n<h2>Modes and loss factors</h2>\n"
          "<table class=\"modes\">\n<thead><tr><th>mode</th><th>bare f [Hz]</th><th>f [Hz]</th>"
          "<th>\u0394f [Hz]</th><th>\u03B7 MSE</th><th>\u03B7 complex</th>"
          "<th>\u03B7 half-power</th>", out);
    for (int k = 0; k < res->nlayer_names; k++) {
        fputs("<th>energy ", out);
        html(out, res->layer_name[k]);
        fputs("</th>", out);
    }
    fputs("</tr></thead>\n<tbody>\n", out);
    for (int r = 1; r <= res->nmodes; r++) {
        const hda_mode_result *mr = &res->mode[r - 1];
        fprintf(out, "<tr><td class=\"n\">%d</td>", r);
        td_num(out, "bare frequency", "%.3f", mr->f_bare);
        td_num(out, "frequency", "%.3f", mr->f);
        td_num(out, "delta f", "%+.3f", mr->f - mr->f_bare);
        td_num(out, "eta MSE", "%.4g", mr->mse);
        if (mr->has_complex)
            td_num(out, "eta cplx", "%.4g", mr->complex_eta);
        else
            td_none(out);
        if (mr->has_hp)
            td_num(out, "eta 1/2-pw", "%.4g", mr->hp.eta);
        else
            td_none(out);
        for (int k = 0; k < res->nlayer_names; k++)
            td_num(out, res->layer_name[k], "%.2f %%", 100 * mr->energy[k]);
        fputs("</tr>\n", out);
    }
    fputs("</tbody></table>\n<p>Energy: share of the mode's strain energy per layer.</p>\n",
          out);
    for (int r = 1; r <= res->nmodes; r++) {
        if (!res->mode[r - 1].has_complex) {
            fprintf(out, "<p>Mode %d complex: ", r);
            html(out, res->mode[r - 1].complex_note);
            fputs("</p>\n", out);
        }
        if (!res->mode[r - 1].has_hp) {
            fprintf(out, "<p>Mode %d half-power: ", r);
            html(out, res->mode[r - 1].hp_note);
            fputs("</p>\n", out);
        }
    }
    int header = 0, nt = 0;
    for (int r = 1; r <= res->nmodes; r++) {
        const double *t;
        const hda_half_power *hp;
        const unsigned char *ok;
        nt = hda_analysis_over_temperature(an, r, &t, &hp, &ok);
        if (!nt)
            continue;
        if (!header++) {
            hda_print(out, "<h3>Over temperature</h3>\n<p>Half-power loss factor from %g to "
                      "%g \u00B0C (modes and controllers as at %g \u00B0C).</p>\n",
                      t[0] - 273.15, t[nt - 1] - 273.15, cfg->analysis.temperature - 273.15);
            temperature_table_head(out, t, nt);
        }
        temperature_table_row(out, r, t, hp, ok, nt);
    }
    if (header)
        fputs("</tbody></table>\n", out);
    fputs("</section>\n", out);
}

/* The patches of an analysis and each one's own report (its text, as
 * analyze prints it).  Returns an hda status. */
static int write_patches(FILE *out, const hda_config *cfg, hda_model *m)
{
    fputs("<section id=\"layout\">\n<h2>Layout</h2>\n", out);
    int rc = HDA_OK;
    patch_table(out, m, cfg->beam.length, NULL);
    for (int p = 0; p < m->npatch && !rc; p++) {
        hda_patch *pt = &m->patch[p];
        if (!pt->method->patch_report)
            continue;
        char *text = NULL;
        size_t len = 0;
        FILE *mem = open_memstream(&text, &len);
        if (!mem)
            return hda_error(HDA_ENOMEM, "out of memory for patch %d's report", p + 1);
        rc = pt->method->patch_report(pt->method_state, pt, m, mem, 0);
        if (fclose(mem) && !rc)
            rc = hda_error(HDA_ENOMEM, "out of memory for patch %d's report", p + 1);
        fprintf(out, "<h3>Patch %d: ", p + 1);
        html(out, pt->method->name);
        fputs("</h3>\n<pre class=\"patch-report\">", out);
        html_bytes(out, text ? text : "", text ? len : 0);
        fputs("</pre>\n", out);
        free(text);
    }
    fputs("</section>\n", out);
    return rc;
}

int cli_report_analysis(cli_report *r, hda_cli *cli, const char *config, const hda_config *cfg,
                        hda_analysis *an)
{
    if (!r->path)
        return 0;
    FILE *out = r->out.fp;
    report_inputs ri;
    int rc = inputs_read(cli, config, cfg, &ri);
    if (rc) {
        inputs_free(&ri);
        return cli_fail(rc);
    }
    write_head(out, "analyze", cfg);
    fputs("<p class=\"verdict pass\">An analysis of the layout as given: hda analyze checks "
          "no rules (hda verify does).</p>\n", out);
    write_provenance(out, r, cli, "analyze", config, ri.hash, "none: analyze checks no rules");
    write_beam(out, cfg);
    write_modes(out, cfg, an, hda_analysis_result_of(an));
    rc = write_patches(out, cfg, hda_analysis_model(an));
    fputs("<section id=\"rules\">\n<h2>Rules</h2>\n<p>hda analyze checks no rules; run hda "
          "verify on this config for the rules and their status.</p>\n</section>\n", out);
    write_tail(out, r, config, &ri);
    inputs_free(&ri);
    /* A patch report that refused a number is left to the commit's message. */
    if (rc && hda_print_refused())
        rc = 0;
    return rc ? cli_fail(rc) : 0;
}

int cli_report_end(int rc, cli_report *r)
{
    if (!r->path)
        return rc;
    hda_warn_observe(NULL, NULL);
    if (r->warnings)
        fclose(r->warnings);
    free(r->warn_text);
    r->warnings = NULL;
    r->warn_text = NULL;
    if (rc) {
        cli_out_abort(&r->out);
        return rc;
    }
    return cli_end_output(0, &r->out);
}
