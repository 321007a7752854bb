/* The config keys the core owns (docs/user-guide.md §4, "The config file"):
 * read, checked against physics and the schema, with defaults filled in;
 * plugin blocks are kept as nodes for their plugins. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hda/config.h"
#include "hda/error.h"
#include "hda/model.h"
#include "library.h"

#define MIN_ELEMENTS 8
#define ELEMENTS_PER_MODE 4
#define MIN_SLENDERNESS 5.0
#define MAX_SLENDERNESS 1e5

/* Frees cfg with its library, patches and document; NULL is allowed. */
void hda_config_free(hda_config *cfg)
{
    if (!cfg)
        return;
    free(cfg->patch);
    hda_library_free(cfg->lib);
    hda_doc_free(cfg->doc);
    free(cfg);
}

/* Support kinds by their config names, in the order messages list them. */
static const struct {
    const char *name;
    hda_bc bc;
} bc_kinds[] = {{"clamped", HDA_BC_CLAMPED}, {"pinned", HDA_BC_PINNED},
                {"roller", HDA_BC_ROLLER},   {"free", HDA_BC_FREE},
                {"sliding", HDA_BC_SLIDING}};
#define N_BC_KINDS (sizeof bc_kinds / sizeof *bc_kinds)

/* The name of a support kind ("clamped"); a static string. */
const char *hda_bc_name(hda_bc bc)
{
    for (size_t i = 0; i < N_BC_KINDS; i++)
        if (bc_kinds[i].bc == bc)
            return bc_kinds[i].name;
    return "?";
}

/* The name of a clamp_holds value ("base"); a static string. */
const char *hda_clamp_holds_name(hda_clamp_holds holds)
{
    switch (holds) {
    case HDA_CLAMP_BASE: return "base";
    case HDA_CLAMP_ALL: return "all";
    }
    return "?";
}

/* Reads scalar n as a whole number in [lo, hi]; what names it in messages. */
static int node_int(hda_node n, long lo, long hi, const char *what, long *out)
{
    const char *text = hda_node_scalar(n);
    if (!text)
        return hda_node_error(n, "expected %s (a whole number), got %s", what,
                              hda_node_kind_of(n) == HDA_NODE_MAP   ? "a mapping"
                              : hda_node_kind_of(n) == HDA_NODE_SEQ ? "a sequence"
                                                                    : "nothing");
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end || errno)
        return hda_node_error(n, "expected %s (a whole number), got '%s'", what, text);
    if (v < lo || v > hi)
        return hda_node_error(n, "%s must lie between %ld and %ld, got %ld", what, lo, hi, v);
    *out = v;
    return HDA_OK;
}

/* Reads scalar n as a count from 1 to hi, a limit that why explains. */
static int node_count(hda_node n, long hi, const char *what, const char *why, long *out)
{
    long v;
    int rc = node_int(n, LONG_MIN, LONG_MAX, what, &v);
    if (rc)
        return rc;
    if (v < 1 || v > hi)
        return hda_node_error(n, "%s must lie between 1 and %ld, got %ld%s%s%s", what, hi, v,
                              v > hi ? " (" : "", v > hi ? why : "", v > hi ? ")" : "");
    *out = v;
    return HDA_OK;
}

/* Copies a string value into a fixed buffer, refusing one that does not fit. */
static int copy_name(hda_node n, const char *text, char *dst, size_t len)
{
    if (strlen(text) >= len)
        return hda_node_error(n, "is longer than %zu characters", len - 1);
    memcpy(dst, text, strlen(text) + 1);
    return HDA_OK;
}

/* ---- Sections ---------------------------------------------------------- */

/* Reads analysis.temperature, one temperature or a range [low, high], and
 * analysis.temperature_points (a range only, default 5) into range[] (K; both
 * ends equal for one temperature) and *n (1 for one temperature). */
static int temperature_range(hda_node a, double range[2], int *n)
{
    range[0] = range[1] = 293.15;
    *n = 1;
    hda_node t = hda_node_get(a, "temperature"), np = hda_node_get(a, "temperature_points");
    int rc, got;
    if (hda_node_kind_of(t) == HDA_NODE_SEQ) {
        if (hda_node_len(t) != 2)
            return hda_node_error(t, "expected one temperature or a range [low, high], e.g. "
                                     "[0 degC, 40 degC]");
        if ((rc = hda_cfg_numbers_in(a, "temperature", HDA_RANGE_TEMPERATURE, 0, range, 2,
                                     &got)))
            return rc;
        if (!(range[0] < range[1]))
            return hda_node_error(t, "the range must run from low to high, got %.5g degC to "
                                     "%.5g degC", range[0] - 273.15, range[1] - 273.15);
        long points = 5;
        if (hda_node_present(np)) {
            if ((rc = node_count(np, HDA_MAX_TEMPERATURES, "the number of temperatures",
                                 "each one is a full analysis", &points)))
                return rc;
            if (points < 2)
                return hda_node_error(np, "a range needs at least 2 points, got %ld", points);
        }
        *n = (int)points;
        return HDA_OK;
    }
    if (hda_node_present(np))
        return hda_node_error(np, "applies to a temperature range only: give "
                                  "analysis.temperature as [low, high]");
    if ((rc = hda_cfg_number_in(a, "temperature", HDA_RANGE_TEMPERATURE, 0, &range[0])))
        return rc;
    range[1] = range[0];
    return HDA_OK;
}

int hda_config_temperatures(const hda_config *cfg, double *t, int max)
{
    double range[2] = {cfg->analysis.temperature, cfg->analysis.temperature};
    int n = 1;
    hda_node a = hda_node_get(hda_doc_root(cfg->doc), "analysis");
    /* Validated when the config was loaded: this cannot fail. */
    if (hda_node_present(a) && temperature_range(a, range, &n))
        hda_error_clear();
    if (n > max)
        n = max;
    for (int k = 0; k < n; k++)
        t[k] = n == 1 ? cfg->analysis.temperature
                      : range[0] + (range[1] - range[0]) * k / (n - 1);
    return n;
}

/* Reads `analysis:` (all optional) into cfg, defaults first.  Returns HDA_OK
 * or HDA_EINPUT; the same holds for the other parse_* functions. */
static int parse_analysis(hda_config *cfg, hda_node root)
{
    static const char *const keys[] = {"modes", "temperature", "temperature_points",
                                       "force_at", "response_at", "band", "peaks",
                                       "peak_energy", NULL};
    cfg->analysis.modes = 4;
    cfg->analysis.temperature = 293.15;
    cfg->analysis.force_at = 0.02;
    cfg->analysis.response_at = 1.0;
    cfg->analysis.band[0] = 1.0;
    cfg->analysis.band[1] = 1000.0;
    cfg->analysis.peak_def = HDA_PEAK_LOBE;
    cfg->analysis.peak_energy = 0.9;

    hda_node a = hda_node_get(root, "analysis");
    if (!hda_node_present(a))
        return HDA_OK;
    int rc;
    long modes = cfg->analysis.modes;
    const char *peaks = NULL;
    if ((rc = hda_node_check_keys(a, keys)))
        return rc;
    hda_node mn = hda_node_get(a, "modes");
    if (hda_node_present(mn)) {
        if ((rc = node_count(mn, HDA_MAX_MODES, "the number of modes",
                             "more would take hda analyze and hda design beyond seconds",
                             &modes)))
            return rc;
        cfg->analysis.modes = (int)modes;
    }
    double range[2];
    int ntemp;
    if ((rc = temperature_range(a, range, &ntemp)))
        return rc;
    cfg->analysis.temperature = 0.5 * (range[0] + range[1]);
    if ((rc = hda_cfg_number(a, "force_at", HDA_DIM_NONE, HDA_FRACTION,
                             &cfg->analysis.force_at)) ||
        (rc = hda_cfg_number(a, "response_at", HDA_DIM_NONE, HDA_FRACTION,
                             &cfg->analysis.response_at)))
        return rc;

    hda_node band = hda_node_get(a, "band");
    if (hda_node_present(band)) {
        double b[2];
        int n;
        if (hda_node_kind_of(band) != HDA_NODE_SEQ || hda_node_len(band) != 2)
            return hda_node_error(band, "expected two frequencies [low, high], "
                                        "e.g. [1 Hz, 1000 Hz]");
        if ((rc = hda_cfg_numbers_in(a, "band", HDA_RANGE_FREQUENCY, HDA_POSITIVE, b, 2, &n)))
            return rc;
        if (!(b[0] < b[1]))
            return hda_node_error(band, "the band must run from low to high, got %g Hz to "
                                        "%g Hz", b[0], b[1]);
        cfg->analysis.band[0] = b[0];
        cfg->analysis.band[1] = b[1];
    }

    if ((rc = hda_cfg_string(a, "peaks", 0, &peaks)))
        return rc;
    if (peaks) {
        if (!strcmp(peaks, "lobe"))
            cfg->analysis.peak_def = HDA_PEAK_LOBE;
        else if (!strcmp(peaks, "energy"))
            cfg->analysis.peak_def = HDA_PEAK_ENERGY;
        else
            return hda_node_error(hda_node_get(a, "peaks"), "unknown peak definition '%s'; "
                                  "expected lobe or energy", peaks);
    }
    if ((rc = hda_cfg_number(a, "peak_energy", HDA_DIM_NONE, HDA_POSITIVE,
                             &cfg->analysis.peak_energy)))
        return rc;
    if (cfg->analysis.peak_energy > 1)
        return hda_node_error(hda_node_get(a, "peak_energy"), "is a fraction of the lobe's "
                              "energy and must not exceed 1, got %g",
                              cfg->analysis.peak_energy);
    return HDA_OK;
}

/* The support kind named by text[0, len), or -1. */
static int bc_kind(const char *text, size_t len)
{
    for (size_t i = 0; i < N_BC_KINDS; i++)
        if (strlen(bc_kinds[i].name) == len && !strncmp(text, bc_kinds[i].name, len))
            return (int)bc_kinds[i].bc;
    return -1;
}

/* Parses "<left>-<right>" into bc[2]. */
static int parse_boundary(hda_node n, const char *text, hda_bc bc[2])
{
    const char *dash = strchr(text, '-');
    if (dash) {
        int left = bc_kind(text, (size_t)(dash - text));
        int right = bc_kind(dash + 1, strlen(dash + 1));
        if (left >= 0 && right >= 0) {
            bc[0] = (hda_bc)left;
            bc[1] = (hda_bc)right;
            return HDA_OK;
        }
    }
    char kinds[128] = "";
    for (size_t i = 0; i < N_BC_KINDS; i++)
        snprintf(kinds + strlen(kinds), sizeof kinds - strlen(kinds), "%s%s",
                 i == 0 ? "" : i + 1 == N_BC_KINDS ? " or " : ", ", bc_kinds[i].name);
    return hda_node_error(n, "unknown boundary '%s'; expected <left>-<right> with each "
                          "side %s (e.g. clamped-free, pinned-roller)", text, kinds);
}

/* Reads `beam.clamp_holds` (default base) into *out. */
static int parse_clamp_holds(hda_node beam, hda_clamp_holds *out)
{
    const char *text = NULL;
    int rc = hda_cfg_string(beam, "clamp_holds", 0, &text);
    *out = HDA_CLAMP_BASE;
    if (rc || !text)
        return rc;
    if (!strcmp(text, "base"))
        return HDA_OK;
    if (!strcmp(text, "all")) {
        *out = HDA_CLAMP_ALL;
        return HDA_OK;
    }
    return hda_node_error(hda_node_get(beam, "clamp_holds"), "unknown clamp_holds '%s'; "
                          "expected base (a clamp grips the base beam only) or all (it grips "
                          "every layer that reaches the clamped end)", text);
}

/* Warns when `clamp_holds: all` has no clamp to act on. */
static void check_clamp_holds(const hda_config *cfg)
{
    if (cfg->beam.clamp_holds != HDA_CLAMP_ALL || cfg->beam.bc[0] == HDA_BC_CLAMPED ||
        cfg->beam.bc[1] == HDA_BC_CLAMPED)
        return;
    hda_node n = hda_node_get(cfg->beam.node, "clamp_holds");
    hda_warn("%s:%d:%d: %s: 'all' has no effect: neither end of a %s-%s beam is clamped",
             hda_doc_file(n.doc), hda_node_line(n), hda_node_column(n), n.path,
             hda_bc_name(cfg->beam.bc[0]), hda_bc_name(cfg->beam.bc[1]));
}

/* Reads the required `beam:`; its material must be elastic. */
static int parse_beam(hda_config *cfg, hda_node root)
{
    static const char *const keys[] = {"length", "width", "thickness", "material",
                                       "boundary", "clamp_holds", NULL};
    const unsigned R = HDA_REQUIRED | HDA_POSITIVE;
    hda_node b = hda_node_get(root, "beam");
    int rc;
    const char *boundary;
    if (!hda_node_present(b))
        return hda_node_error(root, "missing required key 'beam'");
    if ((rc = hda_node_check_keys(b, keys)) ||
        (rc = hda_cfg_number_in(b, "length", HDA_RANGE_BEAM_LENGTH, R, &cfg->beam.length)) ||
        (rc = hda_cfg_number_in(b, "width", HDA_RANGE_WIDTH, R, &cfg->beam.width)) ||
        (rc = hda_cfg_number_in(b, "thickness", HDA_RANGE_THICKNESS, R, &cfg->beam.thickness)) ||
        (rc = hda_cfg_string(b, "boundary", HDA_REQUIRED, &boundary)) ||
        (rc = parse_boundary(hda_node_get(b, "boundary"), boundary, cfg->beam.bc)) ||
        (rc = parse_clamp_holds(b, &cfg->beam.clamp_holds)))
        return rc;
    hda_node mat = hda_node_get(b, "material");
    if (!hda_node_present(mat))
        return hda_node_error(b, "missing required key 'material'");
    if ((rc = hda_library_resolve(cfg->lib, mat, 0, &cfg->beam.material)))
        return rc;
    /* Euler-Bernoulli elements neglect shear: a beam shorter than five
     * thicknesses is no longer one (the eigen solver fails on a 1 mm long,
     * 1 m thick one), and beyond 1e5 its modes fall below any band. */
    const double slenderness = cfg->beam.length / cfg->beam.thickness;
    if (!(slenderness >= MIN_SLENDERNESS && slenderness <= MAX_SLENDERNESS))
        return hda_node_error(hda_node_get(b, "thickness"), "the beam's length is %.4g times "
                              "its thickness; hda models slender beams, from %g to %g times",
                              slenderness, MIN_SLENDERNESS, MAX_SLENDERNESS);
    cfg->beam.node = b;
    check_clamp_holds(cfg);
    return HDA_OK;
}

/* Whether support bc holds w, so that a point there neither moves nor is
 * moved. */
static int holds_w(hda_bc bc)
{
    return (hda_bc_fixed_slots(bc, HDA_CLAMP_BASE) >> HDA_SLOT_W) & 1u;
}

/* Refuses analysis.<key> = x on an end whose support holds w; what says
 * why such a point is useless. */
static int check_point(const hda_config *cfg, hda_node analysis, const char *key, double x,
                       const char *what)
{
    const int end = x == 0.0 ? 0 : x == 1.0 ? 1 : -1;
    if (end < 0 || !holds_w(cfg->beam.bc[end]))
        return HDA_OK;
    const hda_bc *bc = cfg->beam.bc;
    return hda_node_error(hda_node_get(analysis, key), "x/L = %d is the %s end, where the %s "
                          "support holds w = 0, so %s; expected a point off the supports, "
                          "%s x/L %s on a %s-%s beam", end, end ? "right" : "left",
                          hda_bc_name(bc[end]), what, holds_w(bc[0]) ? "0 <" : "0 <=",
                          holds_w(bc[1]) ? "< 1" : "<= 1", hda_bc_name(bc[0]),
                          hda_bc_name(bc[1]));
}

/* Checks analysis.force_at and response_at against the supports, and sets
 * response_at's default: the tip, the end that is free to move (x/L = 1,
 * else 0); a beam held at both ends has none, and the mirror image of the
 * force point stands in.  Runs after parse_analysis() and parse_beam(). */
static int check_points(hda_config *cfg, hda_node root)
{
    hda_node a = hda_node_get(root, "analysis");
    if (!hda_node_present(hda_node_get(a, "response_at"))) {
        const hda_bc *bc = cfg->beam.bc;
        cfg->analysis.response_at = !holds_w(bc[1])   ? 1.0
                                    : !holds_w(bc[0]) ? 0.0
                                                      : 1.0 - cfg->analysis.force_at;
    }
    int rc = check_point(cfg, a, "force_at", cfg->analysis.force_at,
                         "a force there moves nothing");
    return rc ? rc : check_point(cfg, a, "response_at", cfg->analysis.response_at,
                                 "the response there is zero at every frequency");
}

/* Reads `mesh:`, refusing fewer elements than the analysis needs; runs
 * after parse_analysis(). */
static int parse_mesh(hda_config *cfg, hda_node root)
{
    static const char *const keys[] = {"elements", NULL};
    int modes = cfg->analysis.modes;
    int need = ELEMENTS_PER_MODE * modes > MIN_ELEMENTS ? ELEMENTS_PER_MODE * modes
                                                          : MIN_ELEMENTS;
    /* Ten elements per mode keep Hermite-cubic frequencies well inside 0.1 %. */
    cfg->mesh.elements = 10 * modes > 40 ? 10 * modes : 40;

    hda_node m = hda_node_get(root, "mesh");
    if (!hda_node_present(m))
        return HDA_OK;
    int rc = hda_node_check_keys(m, keys);
    if (rc)
        return rc;
    hda_node e = hda_node_get(m, "elements");
    if (!hda_node_present(e))
        return HDA_OK;
    long n;
    if ((rc = node_count(e, HDA_MAX_ELEMENTS, "the number of elements",
                         "beyond that the round-off of the assembled stiffness exceeds the "
                         "discretisation error, and hda design slows to tens of seconds", &n)))
        return rc;
    if (n < need)
        return hda_node_error(e, "mesh too coarse: %ld elements for %d mode%s; at least %d "
                              "are needed (%d, and %d per mode)", n, modes,
                              modes == 1 ? "" : "s", need, MIN_ELEMENTS, ELEMENTS_PER_MODE);
    cfg->mesh.elements = (int)n;
    return HDA_OK;
}

/* Reads one end of a span: a plain number is x/L, a length is divided by L. */
static int span_end(hda_node n, double length, double *out)
{
    const char *text = hda_node_scalar(n);
    double v;
    if (!text)
        return hda_node_error(n, "expected a position (x/L, or a length such as '110 mm')");
    if (hda_unit_parse(text, HDA_DIM_NONE, &v, NULL, 0) == HDA_OK) {
        if (!(v >= 0 && v <= 1))
            return hda_node_error(n, "position %s lies outside the beam: a plain number is "
                                  "x/L and must lie between 0 and 1", text);
    } else {
        char why[400];
        if (hda_unit_parse(text, HDA_DIM_LENGTH, &v, why, sizeof why))
            return hda_node_error(n, "expected a position (x/L, or a length such as "
                                  "'110 mm'): %s", why);
        v /= length;
        /* A length equal to the beam's may differ from it by rounding. */
        if (v > 1 && v < 1 + 1e-12)
            v = 1;
        if (!(v >= 0 && v <= 1))
            return hda_node_error(n, "position %s lies outside the beam (0 to %g mm)", text,
                                  length * 1e3);
    }
    *out = v;
    return HDA_OK;
}

/* Reads each patch's method and span into cfg->patch (freed with cfg);
 * the rest of a patch is its plugin's.  Runs after parse_beam(). */
static int parse_patches(hda_config *cfg, hda_node root)
{
    hda_node ps = hda_node_get(root, "patches");
    if (!hda_node_present(ps))
        return HDA_OK;
    if (hda_node_kind_of(ps) != HDA_NODE_SEQ)
        return hda_node_error(ps, "expected a sequence of patches (each '- method: ...')");
    int n = hda_node_len(ps);
    if (n == 0)
        return HDA_OK;
    cfg->patch = calloc((size_t)n, sizeof *cfg->patch);
    if (!cfg->patch)
        return hda_error(HDA_ENOMEM, "out of memory reading patches");
    for (int i = 0; i < n; i++) {
        hda_node p = hda_node_at(ps, i);
        hda_patch_cfg *pc = &cfg->patch[i];
        int rc;
        if ((rc = hda_node_expect_map(p, "a patch (a mapping with method, span, ...)")) ||
            (rc = hda_cfg_string(p, "method", HDA_REQUIRED, &pc->method)))
            return rc;
        /* A device attached at one point gives `at:` instead: a span of
         * zero length, which only a method flagged HDA_METHOD_POINT takes
         * (checked where the model is built, with the plugins known). */
        hda_node span = hda_node_get(p, "span"), at = hda_node_get(p, "at");
        if (hda_node_present(span) && hda_node_present(at))
            return hda_node_error(at, "a patch has either a span or a point 'at', not both");
        if (hda_node_present(at)) {
            if ((rc = span_end(at, cfg->beam.length, &pc->span[0])))
                return rc;
            pc->span[1] = pc->span[0];
        } else {
            if (!hda_node_present(span))
                return hda_node_error(p, "missing required key 'span' (or 'at' for a device "
                                      "attached at one point)");
            if (hda_node_kind_of(span) != HDA_NODE_SEQ || hda_node_len(span) != 2)
                return hda_node_error(span, "expected two positions [start, end], as x/L "
                                            "(e.g. [0.38, 0.64]) or lengths");
            for (int k = 0; k < 2; k++)
                if ((rc = span_end(hda_node_at(span, k), cfg->beam.length, &pc->span[k])))
                    return rc;
            if (!(pc->span[0] < pc->span[1]))
                return hda_node_error(span, "a span must run from start to end along the "
                                      "beam, got %g to %g (x/L)", pc->span[0], pc->span[1]);
        }
        /* The mode the patch damps, written by `hda design` so that `hda
         * verify` checks each patch against its own target. */
        long target = 0;
        if ((rc = hda_cfg_int(p, "target", HDA_POSITIVE, &target)))
            return rc;
        if (target > HDA_MAX_TARGETS)
            return hda_node_error(hda_node_get(p, "target"), "expected a mode from 1 to %d",
                                  HDA_MAX_TARGETS);
        pc->target = (int)target;
        pc->node = p;
        cfg->npatch = i + 1;
    }
    return HDA_OK;
}

/* Reads design.targets; absent, every analysed mode is a target. */
static int parse_targets(hda_config *cfg, hda_node d)
{
    hda_node t = hda_node_get(d, "targets");
    int n = 0;
    if (!hda_node_present(t)) {
        int m = cfg->analysis.modes < HDA_MAX_DESIGN_TARGETS ? cfg->analysis.modes
                                                             : HDA_MAX_DESIGN_TARGETS;
        for (int i = 0; i < m; i++)
            cfg->design.target[i] = i + 1;
        cfg->design.ntarget = m;
        return HDA_OK;
    }
    int seq = hda_node_kind_of(t) == HDA_NODE_SEQ;
    int count = seq ? hda_node_len(t) : 1;
    if (hda_node_kind_of(t) == HDA_NODE_MAP || count == 0)
        return hda_node_error(t, "expected a list of mode numbers, e.g. [1, 2, 3]");
    if (count > HDA_MAX_DESIGN_TARGETS)
        return hda_node_error(t, "at most %d target modes, got %d (hda design evaluates every "
                              "candidate of every target on the whole mesh: about a second per "
                              "target per 250 elements)", HDA_MAX_DESIGN_TARGETS, count);
    for (int i = 0; i < count; i++) {
        hda_node item = seq ? hda_node_at(t, i) : t;
        long v;
        int rc = node_int(item, 1, HDA_MAX_TARGETS, "a target mode number", &v);
        if (rc)
            return rc;
        for (int j = 0; j < n; j++)
            if (cfg->design.target[j] == (int)v)
                return hda_node_error(item, "mode %ld is listed twice", v);
        cfg->design.target[n++] = (int)v;
    }
    cfg->design.ntarget = n;
    return HDA_OK;
}

/* Reads `design:`, filling defaults even when it is absent (for `hda
 * recommend`); design.methods is left to the plugins. */
static int parse_design(hda_config *cfg, hda_node root)
{
    static const char *const keys[] = {"targets", "rulebook", "budget", "amplitude", "methods",
                                       NULL};
    hda_node d = hda_node_get(root, "design");
    int rc;
    snprintf(cfg->design.rulebook, sizeof cfg->design.rulebook, "paper-2020");
    cfg->design.budget_transducer = 1;
    cfg->design.node = d;
    cfg->design.methods = hda_node_get(d, "methods");
    cfg->design.present = hda_node_present(d);
    if (cfg->design.present && (rc = hda_node_check_keys(d, keys)))
        return rc;
    if ((rc = parse_targets(cfg, d)))
        return rc;
    if (!cfg->design.present)
        return HDA_OK;

    const char *rulebook = NULL;
    if ((rc = hda_cfg_string(d, "rulebook", 0, &rulebook)))
        return rc;
    if (rulebook && (rc = copy_name(hda_node_get(d, "rulebook"), rulebook, cfg->design.rulebook,
                                    sizeof cfg->design.rulebook)))
        return rc;

    hda_node budget = hda_node_get(d, "budget");
    if (hda_node_present(budget)) {
        const char *text = hda_node_scalar(budget);
        if (text && !strcmp(text, "transducer")) {
            cfg->design.budget_transducer = 1;
        } else {
            char why[400];
            if (!text || hda_unit_parse(text, HDA_DIM_MASS, &cfg->design.budget_kg, why,
                                        sizeof why))
                return hda_node_error(budget, "expected 'transducer' or a mass such as "
                                      "'8 g'%s%s", text ? ": " : "", text ? why : "");
            if (!(cfg->design.budget_kg > 0))
                return hda_node_error(budget, "must be positive, got '%s'", text);
            if (hda_unit_parse_in(text, HDA_RANGE_MASS, 0, &cfg->design.budget_kg, why,
                                  sizeof why))
                return hda_node_error(budget, "%s", why);
            cfg->design.budget_transducer = 0;
        }
    }

    hda_node amp = hda_node_get(d, "amplitude");
    if (hda_node_present(amp)) {
        if ((rc = hda_node_expect_map(amp, "a mapping of mode number to tip amplitude, "
                                           "e.g. {1: 1 mm, 2: 0.3 mm}")))
            return rc;
        for (int i = 0; i < hda_node_len(amp); i++) {
            hda_node v;
            const char *key = hda_node_key_at(amp, i, &v);
            char *end;
            errno = 0;
            long mode = strtol(key, &end, 10);
            if (end == key || *end || errno || mode < 1 || mode > HDA_MAX_TARGETS)
                return hda_node_error(v, "'%s' is not a mode number (a whole number from 1 "
                                      "to %d)", key, HDA_MAX_TARGETS);
            if ((rc = hda_node_number_in(v, HDA_RANGE_AMPLITUDE, HDA_REQUIRED | HDA_POSITIVE,
                                         &cfg->design.amplitude[mode])))
                return rc;
        }
    }

    if (hda_node_present(cfg->design.methods) &&
        (rc = hda_node_expect_map(cfg->design.methods, "a mapping of method names to their "
                                                       "settings")))
        return rc;
    return HDA_OK;
}

/* ---- Loading ------------------------------------------------------------ */

/* The base name of path without a .yaml/.yml extension, into buf. */
static void default_name(const char *path, char *buf, size_t len)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    size_t n = strlen(base);
    if (n > 5 && !strcmp(base + n - 5, ".yaml"))
        n -= 5;
    else if (n > 4 && !strcmp(base + n - 4, ".yml"))
        n -= 4;
    if (n >= len)
        n = len - 1;
    memcpy(buf, base, n);
    buf[n] = '\0';
}

/* Builds a config from a loaded document, which it takes over (freed on
 * failure too). */
static int config_from_doc(hda_doc *doc, const char *datadir, hda_config **out)
{
    static const char *const keys[] = {"hda", "name", "materials", "transducers", "beam",
                                       "mesh", "analysis", "patches", "design",
                                       /* the specimen of `hda identify` (identify.c) */
                                       "identify", "measured", NULL};
    hda_config *cfg = calloc(1, sizeof *cfg);
    if (!cfg) {
        hda_doc_free(doc);
        return hda_error(HDA_ENOMEM, "out of memory loading a config");
    }
    cfg->doc = doc;
    hda_node root = hda_doc_root(doc);
    long version = 0;
    const char *name = NULL;
    int rc;
    if (!hda_node_present(root)) {
        rc = hda_error(HDA_EINPUT, "%s: the config is empty", hda_doc_file(doc));
        goto fail;
    }
    if ((rc = hda_node_check_keys(root, keys)))
        goto fail;
    hda_node vn = hda_node_get(root, "hda");
    if (!hda_node_present(vn)) {
        rc = hda_node_error(root, "missing required key 'hda' (the schema version: "
                                  "write 'hda: 1')");
        goto fail;
    }
    if ((rc = node_int(vn, LONG_MIN, LONG_MAX, "the schema version", &version)))
        goto fail;
    if (version != 1) {
        rc = hda_node_error(vn, "unsupported schema version %ld (this hda reads 'hda: 1')",
                            version);
        goto fail;
    }
    if ((rc = hda_cfg_string(root, "name", 0, &name)))
        goto fail;
    if (name) {
        if ((rc = copy_name(hda_node_get(root, "name"), name, cfg->name, sizeof cfg->name)))
            goto fail;
    } else {
        default_name(hda_doc_file(doc), cfg->name, sizeof cfg->name);
    }

    if ((rc = hda_library_new(&cfg->lib)) ||
        (datadir && (rc = hda_library_load(cfg->lib, datadir))) ||
        (rc = hda_library_add_materials(cfg->lib, hda_node_get(root, "materials"), 0)) ||
        (rc = hda_library_add_transducers(cfg->lib, hda_node_get(root, "transducers"), 0)) ||
        (rc = parse_analysis(cfg, root)) || (rc = parse_beam(cfg, root)) ||
        (rc = check_points(cfg, root)) ||
        (rc = parse_mesh(cfg, root)) || (rc = parse_patches(cfg, root)) ||
        (rc = parse_design(cfg, root)))
        goto fail;
    *out = cfg;
    return HDA_OK;
fail:
    hda_config_free(cfg);
    return rc;
}

/* Loads config file with the shipped libraries of datadir (NULL: none, only
 * the config's own entries).  Returns HDA_OK and *out, which the caller frees
 * with hda_config_free(), or HDA_EINPUT naming file:line:column and key. */
int hda_config_load(const char *file, const char *datadir, hda_config **out)
{
    hda_doc *doc;
    int rc = hda_doc_load(file, &doc);
    if (rc)
        return rc;
    return config_from_doc(doc, datadir, out);
}

/* Same as hda_config_load() from text in memory; name is used in messages
 * and as the default `name:`. */
int hda_config_load_string(const char *text, const char *name, const char *datadir,
                           hda_config **out)
{
    hda_doc *doc;
    int rc = hda_doc_load_string(text, name, &doc);
    if (rc)
        return rc;
    return config_from_doc(doc, datadir, out);
}
