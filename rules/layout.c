/* Writes a design's layout as a config in the input's own format: the
 * user's blocks re-emitted as they were written, then `patches:` filled by
 * each method's writer, so the file is the input of `hda verify`. */
#include <string.h>
#include "engine.h"

/* A scalar as YAML: plain when nothing in it could be misread, else quoted. */
static void emit_scalar(FILE *out, const char *s)
{
    int plain = *s && s[0] != ' ' && s[strlen(s) - 1] != ' ' && !strchr("-?!&*|>'\"%@`", s[0]);
    for (const char *p = s; plain && *p; p++)
        if (strchr(":#,[]{}\n\"\\", *p))
            plain = 0;
    if (plain) {
        fputs(s, out);
        return;
    }
    fputc('"', out);
    for (const char *p = s; *p; p++) {
        if (*p == '"' || *p == '\\')
            fputc('\\', out);
        if (*p == '\n')
            fputs("\\n", out);
        else
            fputc(*p, out);
    }
    fputc('"', out);
}

/* Any node in flow style on one line. */
static void emit_flow(FILE *out, hda_node n)
{
    switch (hda_node_kind_of(n)) {
    case HDA_NODE_SCALAR:
        emit_scalar(out, hda_node_scalar(n));
        break;
    case HDA_NODE_SEQ:
        fputc('[', out);
        for (int i = 0; i < hda_node_len(n); i++) {
            if (i)
                fputs(", ", out);
            emit_flow(out, hda_node_at(n, i));
        }
        fputc(']', out);
        break;
    case HDA_NODE_MAP:
        fputc('{', out);
        for (int i = 0; i < hda_node_len(n); i++) {
            hda_node v;
            const char *k = hda_node_key_at(n, i, &v);
            fprintf(out, "%s", i ? ", " : "");
            emit_scalar(out, k);
            fputs(": ", out);
            emit_flow(out, v);
        }
        fputc('}', out);
        break;
    default:
        fputs("null", out);
    }
}

/* A top-level mapping as a block of "  key: flow-value" lines. */
static void emit_block(FILE *out, const char *key, hda_node n)
{
    if (!hda_node_present(n))
        return;
    if (hda_node_kind_of(n) != HDA_NODE_MAP) {
        fprintf(out, "%s: ", key);
        emit_flow(out, n);
        fputc('\n', out);
        return;
    }
    fprintf(out, "%s:\n", key);
    for (int i = 0; i < hda_node_len(n); i++) {
        hda_node v;
        const char *k = hda_node_key_at(n, i, &v);
        fputs("  ", out);
        emit_scalar(out, k);
        fputs(": ", out);
        emit_flow(out, v);
        fputc('\n', out);
    }
}

int hda_design_write_layout(const hda_design *d, FILE *out)
{
    /* A design writes exactly the text it verified. */
    if (d->layout_text) {
        fputs(d->layout_text, out);
        return ferror(out) ? hda_error(HDA_EINPUT, "could not write the layout") : HDA_OK;
    }
    const hda_config *cfg = d->cfg;
    hda_node root = hda_doc_root(cfg->doc);
    fprintf(out, "# Layout written by hda design from %s; check it with hda verify.\n",
            hda_doc_file(cfg->doc));
    fputs("hda: 1\nname: ", out);
    emit_scalar(out, cfg->name);
    fputc('\n', out);
    static const char *const blocks[] = {"materials", "transducers", "beam", "mesh", "analysis",
                                         "design", NULL};
    for (const char *const *b = blocks; *b; b++)
        emit_block(out, *b, hda_node_get(root, *b));
    const hda_model *m = d->layout;
    if (!m || m->npatch == 0) {
        fputs("patches: []\n", out);
        return ferror(out) ? hda_error(HDA_EINPUT, "could not write the layout") : HDA_OK;
    }
    fputs("patches:\n", out);
    for (int p = 0; p < m->npatch; p++) {
        const hda_patch *pt = &m->patch[p];
        fprintf(out, "  - method: %s\n", pt->method->name);
        if (pt->target > 0)
            fprintf(out, "    target: %d\n", pt->target);
        if (pt->span[0] < pt->span[1]
                ? hda_print(out, "    span: [%.17g, %.17g]\n", pt->span[0], pt->span[1])
                : hda_print(out, "    at: %.17g\n", pt->span[0]))
            return HDA_ENUMERIC;
        if (pt->method->patch_write) {
            int rc = pt->method->patch_write(pt->method_state, pt->state, out, 4);
            if (rc)
                return rc;
        }
    }
    return ferror(out) ? hda_error(HDA_EINPUT, "could not write the layout") : HDA_OK;
}
