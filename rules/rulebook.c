/* Rulebooks: the paper's rules of thumb as data (id, section, text, kind,
 * method, severity, params), loaded and validated from YAML. */
#include <stdlib.h>
#include <string.h>
#include "hda/hda.h"

const char *hda_rule_status_name(hda_rule_status s)
{
    switch (s) {
    case HDA_RULE_PASS: return "pass";
    case HDA_RULE_WARN: return "warn";
    case HDA_RULE_FAIL: return "fail";
    case HDA_RULE_NA: return "n/a";
    case HDA_RULE_NO_KIND: return "unchecked";
    }
    return "?";
}

void hda_rulebook_free(hda_rulebook *rb)
{
    if (!rb)
        return;
    hda_doc_free(rb->doc);
    free(rb->rule);
    free(rb);
}

/* Copies the scalar at map[key] into buf; a missing required key or a
 * non-scalar is an error at the node. */
static int copy_string(hda_node map, const char *key, int required, char *buf, size_t len)
{
    const char *s = NULL;
    int rc = hda_cfg_string(map, key, required ? HDA_REQUIRED : 0, &s);
    if (rc)
        return rc;
    if (s && strlen(s) >= len)
        return hda_node_error(hda_node_get(map, key), "longer than %zu characters", len - 1);
    snprintf(buf, len, "%s", s ? s : "");
    return HDA_OK;
}

/* Every value of params must be a number (with or without unit), a list of
 * numbers, or one of the words the rules use. */
static int check_params(hda_node params)
{
    if (!hda_node_present(params))
        return HDA_OK;
    int rc = hda_node_expect_map(params, "the rule's parameters (a mapping)");
    for (int i = 0; !rc && i < hda_node_len(params); i++) {
        hda_node v;
        hda_node_key_at(params, i, &v);
        if (hda_node_kind_of(v) == HDA_NODE_SEQ) {
            for (int k = 0; !rc && k < hda_node_len(v); k++) {
                double x;
                rc = hda_node_number(hda_node_at(v, k), HDA_DIM_NONE, 0, &x);
            }
        } else if (hda_node_kind_of(v) != HDA_NODE_SCALAR) {
            rc = hda_node_error(v, "expected a number, a list of numbers or a word");
        }
    }
    return rc;
}

int hda_rulebook_load(const char *name, const char *datadir, hda_rulebook **out)
{
    *out = NULL;
    hda_rulebook *rb = calloc(1, sizeof *rb);
    if (!rb)
        return hda_error(HDA_ENOMEM, "out of memory for the rulebook");
    const size_t nl = strlen(name);
    if (strchr(name, '/') || (nl > 5 && !strcmp(name + nl - 5, ".yaml")))
        snprintf(rb->file, sizeof rb->file, "%s", name);
    else
        snprintf(rb->file, sizeof rb->file, "%s/%s.yaml", datadir ? datadir : ".", name);
    int rc = hda_doc_load(rb->file, &rb->doc);
    if (rc) {
        if (!strchr(name, '/') && strstr(hda_errmsg(), "cannot"))
            rc = hda_error(HDA_EINPUT, "no rulebook '%s' (looked for %s); write one in the "
                           "format of paper-2020.yaml and give its path", name, rb->file);
        hda_rulebook_free(rb);
        return rc;
    }
    hda_node root = hda_doc_root(rb->doc);
    static const char *const top[] = {"hda", "name", "title", "source", "rules", NULL};
    static const char *const keys[] = {"id", "section", "text", "kind", "method", "severity",
                                       "params", NULL};
    long version = 0;
    hda_node rules = hda_node_get(root, "rules");
    if ((rc = hda_node_check_keys(root, top)) ||
        (rc = hda_cfg_int(root, "hda", HDA_REQUIRED, &version)) ||
        (rc = copy_string(root, "name", 1, rb->name, sizeof rb->name)))
        goto fail;
    if (version != 1) {
        rc = hda_node_error(hda_node_get(root, "hda"), "this hda reads rulebook version 1");
        goto fail;
    }
    if (hda_node_kind_of(rules) != HDA_NODE_SEQ || hda_node_len(rules) == 0) {
        rc = hda_node_error(hda_node_present(rules) ? rules : root,
                            "expected `rules:`, a non-empty list of rules");
        goto fail;
    }
    rb->n = hda_node_len(rules);
    rb->rule = calloc((size_t)rb->n, sizeof *rb->rule);
    if (!rb->rule) {
        rc = hda_error(HDA_ENOMEM, "out of memory for the rulebook");
        goto fail;
    }
    for (int i = 0; i < rb->n; i++) {
        hda_node r = hda_node_at(rules, i);
        hda_rule *ru = &rb->rule[i];
        char sev[16] = "";
        if ((rc = hda_node_check_keys(r, keys)) ||
            (rc = copy_string(r, "id", 1, ru->id, sizeof ru->id)) ||
            (rc = copy_string(r, "section", 1, ru->section, sizeof ru->section)) ||
            (rc = copy_string(r, "text", 1, ru->text, sizeof ru->text)) ||
            (rc = copy_string(r, "kind", 1, ru->kind, sizeof ru->kind)) ||
            (rc = copy_string(r, "method", 0, ru->method, sizeof ru->method)) ||
            (rc = copy_string(r, "severity", 1, sev, sizeof sev)))
            goto fail;
        if (!strcmp(sev, "error"))
            ru->error = 1;
        else if (strcmp(sev, "warning")) {
            rc = hda_node_error(hda_node_get(r, "severity"), "expected error or warning, got '%s'",
                                sev);
            goto fail;
        }
        for (int k = 0; k < i; k++)
            if (!strcmp(rb->rule[k].id, ru->id)) {
                rc = hda_node_error(hda_node_get(r, "id"), "rule id '%s' is used twice", ru->id);
                goto fail;
            }
        ru->params = hda_node_get(r, "params");
        if ((rc = check_params(ru->params)))
            goto fail;
    }
    *out = rb;
    return HDA_OK;
fail:
    hda_rulebook_free(rb);
    return rc;
}

const hda_rule *hda_rulebook_kind(const hda_rulebook *rb, const char *kind)
{
    for (int i = 0; rb && i < rb->n; i++)
        if (!strcmp(rb->rule[i].kind, kind))
            return &rb->rule[i];
    return NULL;
}

static double node_number_or(hda_node n, double dflt)
{
    double v;
    if (!hda_node_present(n) || hda_node_number(n, HDA_DIM_NONE, 0, &v)) {
        /* A value with a unit: accept any dimension the rule means. */
        const char *s = hda_node_scalar(n);
        char why[8];
        for (int d = 1; s && d < HDA_DIM_COUNT_; d++)
            if (!hda_unit_parse(s, (hda_dim)d, &v, why, sizeof why))
                return v;
        return dflt;
    }
    return v;
}

double hda_rule_number(const hda_rule *r, const char *key, double dflt)
{
    hda_node v = r ? hda_node_get(r->params, key) : (hda_node){0};
    if (hda_node_kind_of(v) == HDA_NODE_SEQ)
        return dflt;
    return node_number_or(v, dflt);
}

double hda_rule_list_number(const hda_rule *r, const char *key, int i, double dflt)
{
    hda_node v = r ? hda_node_get(r->params, key) : (hda_node){0};
    if (hda_node_kind_of(v) == HDA_NODE_SEQ)
        return i < hda_node_len(v) ? node_number_or(hda_node_at(v, i), dflt) : dflt;
    return i == 0 ? node_number_or(v, dflt) : dflt;
}

int hda_rule_list_len(const hda_rule *r, const char *key)
{
    hda_node v = r ? hda_node_get(r->params, key) : (hda_node){0};
    if (!hda_node_present(v))
        return 0;
    return hda_node_kind_of(v) == HDA_NODE_SEQ ? hda_node_len(v) : 1;
}

const char *hda_rule_string(const hda_rule *r, const char *key, const char *dflt)
{
    const char *s = r ? hda_node_scalar(hda_node_get(r->params, key)) : NULL;
    return s ? s : dflt;
}

void hda_rule_peak(const hda_rule *r, const hda_design_target *t, double span[2])
{
    const int energy = !strcmp(hda_rule_string(r, "peak", "lobe"), "energy");
    span[0] = energy ? t->energy_span[0] : t->lobe[0];
    span[1] = energy ? t->energy_span[1] : t->lobe[1];
}

int hda_candidates_add(hda_candidates *list, void *patch, const double span[2], double mass_kg,
                       const char *summary, void (*free_patch)(void *state, void *patch),
                       void *state)
{
    if (list->n == list->cap) {
        int cap = list->cap ? 2 * list->cap : 16;
        hda_candidate *c = realloc(list->c, (size_t)cap * sizeof *c);
        if (!c) {
            if (free_patch)
                free_patch(state, patch);
            return hda_error(HDA_ENOMEM, "out of memory for candidates");
        }
        list->c = c;
        list->cap = cap;
    }
    hda_candidate *c = &list->c[list->n++];
    c->patch = patch;
    c->span[0] = span[0];
    c->span[1] = span[1];
    c->mass_kg = mass_kg;
    snprintf(c->summary, sizeof c->summary, "%s", summary ? summary : "");
    return HDA_OK;
}
