/* The material and transducer library: entries read from the shipped YAML
 * files and a config's own additions, validated, and evaluated as complex
 * moduli at a frequency and temperature. */
#include <complex.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hda/config.h"
#include "hda/error.h"
#include "library.h"

#define NAME_MAX_ 64 /* sizeof hda_material.name */

typedef struct transducer {
    char name[NAME_MAX_];
    hda_node node;
} transducer;

/* Materials resolved from inline mappings, keyed by the node they came from,
 * so that resolving the same node twice gives the same object. */
typedef struct inline_entry {
    const hda_doc *doc;
    int id;
    hda_material *m;
} inline_entry;

typedef struct inline_cache {
    int n, cap;
    inline_entry *e;
} inline_cache;

struct hda_library {
    int nmat, capmat;
    hda_material **mat;
    int ntr, captr;
    transducer *tr;
    int ndoc;
    hda_doc *doc[2];     /* the shipped files, owned */
    char *mat_names;     /* every material */
    char *elastic_names; /* for messages about a beam or a face sheet */
    char *ve_names;      /* for messages about a core */
    char *tr_names;
    /* Behind a pointer so hda_library_resolve() can add to it through a
     * const library: the library's observable entries never change. */
    inline_cache *cache;
};

/* ---- Allocation ------------------------------------------------------- */

/* Frees m and its tables; NULL is allowed. */
static void material_free(hda_material *m)
{
    if (!m)
        return;
    free(m->log_fr);
    free(m->log_g1);
    free(m->log_g2);
    free(m->temp);
    free(m->log_at);
    free(m);
}

/* Creates an empty library; the caller frees it with hda_library_free().
 * Returns HDA_OK or HDA_ENOMEM. */
int hda_library_new(hda_library **out)
{
    hda_library *lib = calloc(1, sizeof *lib);
    if (!lib || !(lib->cache = calloc(1, sizeof *lib->cache))) {
        free(lib);
        return hda_error(HDA_ENOMEM, "out of memory creating the material library");
    }
    *out = lib;
    return HDA_OK;
}

/* Frees lib with everything it owns; NULL is allowed. */
void hda_library_free(hda_library *lib)
{
    if (!lib)
        return;
    for (int i = 0; i < lib->nmat; i++)
        material_free(lib->mat[i]);
    free(lib->mat);
    free(lib->tr);
    for (int i = 0; i < lib->ndoc; i++)
        hda_doc_free(lib->doc[i]);
    if (lib->cache) {
        for (int i = 0; i < lib->cache->n; i++)
            material_free(lib->cache->e[i].m);
        free(lib->cache->e);
        free(lib->cache);
    }
    free(lib->mat_names);
    free(lib->elastic_names);
    free(lib->ve_names);
    free(lib->tr_names);
    free(lib);
}

/* Grows an array of items of size sz to hold at least need; returns 0 on
 * success, -1 when out of memory (the array is then unchanged). */
static int grow(void **arr, int *cap, int need, size_t sz)
{
    if (need <= *cap)
        return 0;
    int nc = *cap ? 2 * *cap : 16;
    while (nc < need)
        nc *= 2;
    void *p = realloc(*arr, (size_t)nc * sz);
    if (!p)
        return -1;
    *arr = p;
    *cap = nc;
    return 0;
}

/* ---- Reading one material entry ---------------------------------------- */

/* Reads map[key], a sequence of at least two numbers in range r, into a new
 * array *arr (count *n) that the caller frees.  Returns HDA_OK or
 * HDA_EINPUT. */
static int read_table(hda_node map, const char *key, hda_range r, double **arr, int *n)
{
    hda_node v = hda_node_get(map, key);
    if (!hda_node_present(v))
        return hda_node_error(map, "missing required key '%s'", key);
    if (hda_node_kind_of(v) != HDA_NODE_SEQ || hda_node_len(v) < 2)
        return hda_node_error(v, "expected a list of at least 2 values");
    int len = hda_node_len(v);
    double *a = malloc((size_t)len * sizeof *a);
    if (!a)
        return hda_error(HDA_ENOMEM, "out of memory reading %s", v.path);
    int rc = hda_cfg_numbers_in(map, key, r, HDA_REQUIRED | HDA_POSITIVE, a, len, n);
    if (rc) {
        free(a);
        return rc;
    }
    *arr = a;
    return HDA_OK;
}

/* Fails unless table key of map has n values (the length of ref_key). */
static int same_length(hda_node map, const char *key, int got, const char *ref_key, int n)
{
    if (got == n)
        return HDA_OK;
    return hda_node_error(hda_node_get(map, key), "has %d values but %s has %d", got, ref_key,
                          n);
}

/* Reads the master-curve part of entry e into m.  Returns HDA_OK or
 * HDA_EINPUT. */
static int parse_master(hda_node e, hda_material *m)
{
    int nf, n1, n2, rc;
    double *f = NULL;
    if ((rc = read_table(e, "frequency", HDA_RANGE_REDUCED_FREQUENCY, &f, &nf)))
        return rc;
    m->nf = nf;
    m->log_fr = f;
    if ((rc = read_table(e, "storage_modulus", HDA_RANGE_MODULUS, &m->log_g1, &n1)) ||
        (rc = same_length(e, "storage_modulus", n1, "frequency", nf)) ||
        (rc = read_table(e, "loss_modulus", HDA_RANGE_MODULUS, &m->log_g2, &n2)) ||
        (rc = same_length(e, "loss_modulus", n2, "frequency", nf)))
        return rc;
    for (int i = 1; i < nf; i++)
        if (!(f[i] > f[i - 1]))
            return hda_node_error(hda_node_at(hda_node_get(e, "frequency"), i),
                                  "master curve frequency must increase: %g Hz follows %g Hz",
                                  f[i], f[i - 1]);
    for (int i = 0; i < nf; i++) {
        m->log_fr[i] = log(m->log_fr[i]);
        m->log_g1[i] = log(m->log_g1[i]);
        m->log_g2[i] = log(m->log_g2[i]);
    }

    hda_node shift = hda_node_get(e, "shift"), wlf = hda_node_get(e, "wlf");
    if (hda_node_present(shift) && hda_node_present(wlf))
        return hda_node_error(wlf, "give either 'shift:' (an a_T table) or 'wlf:', not both");
    if (hda_node_present(shift)) {
        static const char *const keys[] = {"temperature", "a_T", NULL};
        int nt, na;
        if ((rc = hda_node_check_keys(shift, keys)))
            return rc;
        hda_node tn = hda_node_get(shift, "temperature");
        if (!hda_node_present(tn))
            return hda_node_error(shift, "missing required key 'temperature'");
        if (hda_node_kind_of(tn) != HDA_NODE_SEQ || hda_node_len(tn) < 2)
            return hda_node_error(tn, "expected a list of at least 2 temperatures");
        nt = hda_node_len(tn);
        if (!(m->temp = malloc((size_t)nt * sizeof *m->temp)))
            return hda_error(HDA_ENOMEM, "out of memory reading %s", tn.path);
        int got;
        if ((rc = hda_cfg_numbers_in(shift, "temperature", HDA_RANGE_TEMPERATURE, HDA_REQUIRED,
                                     m->temp, nt, &got)))
            return rc;
        m->nt = nt;
        for (int i = 1; i < nt; i++)
            if (!(m->temp[i] > m->temp[i - 1]))
                return hda_node_error(hda_node_at(tn, i), "shift temperatures must increase");
        if ((rc = read_table(shift, "a_T", HDA_RANGE_SHIFT_FACTOR, &m->log_at, &na)) ||
            (rc = same_length(shift, "a_T", na, "temperature", nt)))
            return rc;
        for (int i = 0; i < nt; i++)
            m->log_at[i] = log(m->log_at[i]);
        return HDA_OK;
    }
    if (hda_node_present(wlf)) {
        static const char *const keys[] = {"c1", "c2", "t_ref", NULL};
        /* WLF constants of polymers lie near c1 = 17.4, c2 = 51.6 K. */
        const hda_range c1 = {HDA_DIM_NONE, 0, 100, "WLF constant c1"};
        const hda_range c2 = {HDA_DIM_NONE, 0, 1000, "WLF constant c2 (kelvin)"};
        const unsigned R = HDA_REQUIRED | HDA_POSITIVE;
        if ((rc = hda_node_check_keys(wlf, keys)) ||
            (rc = hda_cfg_number_in(wlf, "c1", c1, R, &m->wlf_c1)) ||
            (rc = hda_cfg_number_in(wlf, "c2", c2, R, &m->wlf_c2)) ||
            (rc = hda_cfg_number_in(wlf, "t_ref", HDA_RANGE_TEMPERATURE, HDA_REQUIRED,
                                    &m->wlf_tref)))
            return rc;
        return HDA_OK;
    }
    return hda_node_error(e, "a master curve needs 'shift:' {temperature, a_T} or "
                             "'wlf:' {c1, c2, t_ref}");
}

/* Evaluates m without recording an error; on failure writes a sentence to
 * why and returns HDA_EINPUT.  See hda_material_modulus(). */
static int modulus_eval(const hda_material *m, double f, double t, double complex *out,
                        char *why, size_t len);

/* Reads the optional `name:` of an inline material entry e into *name
 * (unchanged when absent): a non-empty string, short enough, and not a
 * library material's name, which reports would confuse with this one.  A
 * library entry is named by its key and may not carry one.  Returns HDA_OK
 * or HDA_EINPUT naming the key. */
static int inline_name(const hda_library *lib, hda_node e, int is_inline, const char **name)
{
    hda_node n = hda_node_get(e, "name");
    if (!hda_node_present(n))
        return HDA_OK;
    if (!is_inline)
        return hda_node_error(n, "a library material is named by its key; 'name:' is for an "
                              "inline material");
    const char *text;
    int rc = hda_cfg_string(e, "name", 0, &text);
    if (rc)
        return rc;
    if (!text[strspn(text, " \t")])
        return hda_node_error(n, "an empty name; give the material a name reports can show, "
                              "or leave 'name:' out");
    if (strlen(text) >= NAME_MAX_)
        return hda_node_error(n, "material name '%s' is longer than %d characters", text,
                              NAME_MAX_ - 1);
    if (lib && hda_library_material(lib, text))
        return hda_node_error(n, "'%s' is the name of a library material; give this inline "
                              "one a name of its own, or use the library's by name", text);
    *name = text;
    return HDA_OK;
}

/* Parses a material entry e called name into a new material *out (freed
 * with material_free()).  need_source makes `source:` compulsory; lib,
 * non-NULL for an inline entry, lets its `name:` replace name. */
static int material_parse(const hda_library *lib, hda_node e, const char *name, int need_source,
                          hda_material **out)
{
    static const char *const elastic_keys[] = {"youngs_modulus", "density", "loss_factor",
                                               "poisson", "source", "name", NULL};
    static const char *const constant_keys[] = {"model", "density", "source",
                                                "youngs_modulus", "shear_modulus",
                                                "loss_factor", "thickness", "name", NULL};
    static const char *const master_keys[] = {"model", "density", "source",
                                              "youngs_modulus", "frequency",
                                              "storage_modulus", "loss_modulus", "shift",
                                              "wlf", "thickness", "name", NULL};
    static const char *const zener_keys[] = {"model", "density", "source", "youngs_modulus",
                                             "g0", "g_inf", "alpha", "tau", "thickness",
                                             "name", NULL};
    int rc;
    if ((rc = hda_node_expect_map(e, "a material entry (a mapping)")))
        return rc;
    const char *given = NULL;
    if ((rc = inline_name(lib, e, lib != NULL, &given)))
        return rc;
    if (given)
        name = given;
    if (strlen(name) >= NAME_MAX_)
        return hda_node_error(e, "material name '%s' is longer than %d characters", name,
                              NAME_MAX_ - 1);

    hda_material *m = calloc(1, sizeof *m);
    if (!m)
        return hda_error(HDA_ENOMEM, "out of memory reading material '%s'", name);
    snprintf(m->name, sizeof m->name, "%s", name);

    const char *model = NULL, *source = NULL;
    if ((rc = hda_cfg_string(e, "model", 0, &model)))
        goto fail;
    if (!model) {
        if (!hda_node_present(hda_node_get(e, "youngs_modulus")) &&
            hda_node_present(hda_node_get(e, "shear_modulus"))) {
            rc = hda_node_error(e, "a viscoelastic material needs 'model:' (one of "
                                   "constant, master-curve, fractional-zener)");
            goto fail;
        }
        m->model = HDA_VE_NONE;
        if ((rc = hda_node_check_keys(e, elastic_keys)) ||
            (rc = hda_cfg_number_in(e, "youngs_modulus", HDA_RANGE_YOUNGS_MODULUS,
                                    HDA_REQUIRED | HDA_POSITIVE, &m->youngs_modulus)) ||
            (rc = hda_cfg_number_in(e, "loss_factor", HDA_RANGE_LOSS_FACTOR, HDA_NONNEG,
                                    &m->loss_factor)))
            goto fail;
        double nu = 0.3;
        if ((rc = hda_cfg_number(e, "poisson", HDA_DIM_NONE, 0, &nu)))
            goto fail;
        if (!(nu > -1 && nu < 0.5)) {
            rc = hda_node_error(hda_node_get(e, "poisson"),
                                "Poisson's ratio must lie between -1 and 0.5, got %g", nu);
            goto fail;
        }
    } else {
        const char *const *keys;
        if (!strcmp(model, "constant")) {
            m->model = HDA_VE_CONSTANT;
            keys = constant_keys;
        } else if (!strcmp(model, "master-curve")) {
            m->model = HDA_VE_MASTER;
            keys = master_keys;
        } else if (!strcmp(model, "fractional-zener")) {
            m->model = HDA_VE_ZENER;
            keys = zener_keys;
        } else {
            rc = hda_node_error(hda_node_get(e, "model"), "unknown model '%s'; known "
                                "models: constant, master-curve, fractional-zener", model);
            goto fail;
        }
        if ((rc = hda_node_check_keys(e, keys)))
            goto fail;
        switch (m->model) {
        case HDA_VE_CONSTANT:
            if ((rc = hda_cfg_number_in(e, "shear_modulus", HDA_RANGE_MODULUS,
                                        HDA_REQUIRED | HDA_POSITIVE, &m->shear_modulus)) ||
                (rc = hda_cfg_number_in(e, "loss_factor", HDA_RANGE_LOSS_FACTOR,
                                        HDA_REQUIRED | HDA_NONNEG, &m->shear_loss_factor)))
                goto fail;
            break;
        case HDA_VE_MASTER:
            if ((rc = parse_master(e, m)))
                goto fail;
            break;
        default:
            if ((rc = hda_cfg_number_in(e, "g0", HDA_RANGE_MODULUS, HDA_REQUIRED | HDA_POSITIVE,
                                        &m->g0)) ||
                (rc = hda_cfg_number_in(e, "g_inf", HDA_RANGE_MODULUS,
                                        HDA_REQUIRED | HDA_POSITIVE, &m->ginf)) ||
                (rc = hda_cfg_number(e, "alpha", HDA_DIM_NONE, HDA_REQUIRED, &m->alpha)) ||
                (rc = hda_cfg_number_in(e, "tau", HDA_RANGE_RELAXATION_TIME,
                                        HDA_REQUIRED | HDA_POSITIVE, &m->tau)))
                goto fail;
            if (!(m->alpha > 0 && m->alpha < 1)) {
                rc = hda_node_error(hda_node_get(e, "alpha"),
                                    "the fractional order must lie strictly between 0 and 1, "
                                    "got %g", m->alpha);
                goto fail;
            }
            if (!(m->ginf > m->g0)) {
                rc = hda_node_error(hda_node_get(e, "g_inf"),
                                    "must exceed g0 (%g Pa) for a damping material", m->g0);
                goto fail;
            }
            break;
        }
        if ((rc = hda_cfg_number_in(e, "youngs_modulus", HDA_RANGE_MODULUS, HDA_POSITIVE,
                                    &m->youngs_modulus)))
            goto fail;
        if (m->youngs_modulus == 0) {
            /* An incompressible core: E = 3 G' at 20 degC and 100 Hz, or at the
             * middle of a master curve that does not reach that point. */
            double complex g;
            char why[8];
            if (modulus_eval(m, 100.0, 293.15, &g, why, sizeof why) == HDA_OK)
                m->youngs_modulus = 3 * creal(g);
            else
                m->youngs_modulus = 3 * exp(m->log_g1[m->nf / 2]);
        }
        /* The layer thicknesses a core comes in (optional). */
        if ((rc = hda_cfg_numbers_in(e, "thickness", HDA_RANGE_THICKNESS, HDA_POSITIVE,
                                     m->thickness,
                                     (int)(sizeof m->thickness / sizeof *m->thickness),
                                     &m->nthickness)))
            goto fail;
    }

    if ((rc = hda_cfg_number_in(e, "density", HDA_RANGE_DENSITY, HDA_REQUIRED | HDA_POSITIVE,
                                &m->density)) ||
        (rc = hda_cfg_string(e, "source", need_source ? HDA_REQUIRED : 0, &source)))
        goto fail;
    if (source)
        snprintf(m->source, sizeof m->source, "%s", source);
    *out = m;
    return HDA_OK;
fail:
    material_free(m);
    return rc;
}

/* ---- Building the library ---------------------------------------------- */

/* Joins the names of materials for which keep(m) holds (or of transducers)
 * into a new string; "(none)" when empty.  Returns NULL when out of memory. */
static char *join_names(const hda_library *lib, int kind)
{
    size_t len = 8;
    int count = lib->ntr > lib->nmat ? lib->ntr : lib->nmat;
    for (int i = 0; i < count; i++)
        len += NAME_MAX_ + 2;
    char *s = malloc(len);
    if (!s)
        return NULL;
    s[0] = '\0';
    size_t used = 0;
    if (kind == 3) {
        for (int i = 0; i < lib->ntr; i++)
            used += (size_t)sprintf(s + used, "%s%s", used ? ", " : "", lib->tr[i].name);
    } else {
        for (int i = 0; i < lib->nmat; i++) {
            int ve = lib->mat[i]->model != HDA_VE_NONE;
            if (kind == 0 || (kind == 1 && !ve) || (kind == 2 && ve))
                used += (size_t)sprintf(s + used, "%s%s", used ? ", " : "", lib->mat[i]->name);
        }
    }
    if (!used)
        strcpy(s, "(none)");
    return s;
}

/* Rebuilds the name lists after entries changed.  Returns HDA_OK or
 * HDA_ENOMEM. */
static int refresh_names(hda_library *lib)
{
    char **slot[4] = {&lib->mat_names, &lib->elastic_names, &lib->ve_names, &lib->tr_names};
    for (int k = 0; k < 4; k++) {
        char *s = join_names(lib, k);
        if (!s)
            return hda_error(HDA_ENOMEM, "out of memory listing library names");
        free(*slot[k]);
        *slot[k] = s;
    }
    return HDA_OK;
}

/* The index of material name in lib, -1 when absent. */
static int find_material(const hda_library *lib, const char *name)
{
    for (int i = 0; i < lib->nmat; i++)
        if (!strcmp(lib->mat[i]->name, name))
            return i;
    return -1;
}

/* The index of transducer name in lib, -1 when absent. */
static int find_transducer(const hda_library *lib, const char *name)
{
    for (int i = 0; i < lib->ntr; i++)
        if (!strcmp(lib->tr[i].name, name))
            return i;
    return -1;
}

/* Fails when a `materials:` or `transducers:` mapping holds more entries
 * than HDA_MAX_LIBRARY_ENTRIES: names are looked up one by one. */
static int check_count(hda_node map, const char *what)
{
    const int n = hda_node_len(map);
    if (n <= HDA_MAX_LIBRARY_ENTRIES)
        return HDA_OK;
    return hda_node_error(map, "at most %d %s entries, got %d", HDA_MAX_LIBRARY_ENTRIES, what, n);
}

/* Adds the entries of a `materials:` mapping, each replacing an entry of
 * the same name.  Returns HDA_OK or HDA_EINPUT/HDA_ENOMEM. */
int hda_library_add_materials(hda_library *lib, hda_node map, int need_source)
{
    if (!hda_node_present(map))
        return HDA_OK;
    int rc = hda_node_expect_map(map, "a mapping of material names to entries");
    if (rc || (rc = check_count(map, "material")))
        return rc;
    for (int i = 0; i < hda_node_len(map); i++) {
        hda_node e;
        const char *name = hda_node_key_at(map, i, &e);
        hda_material *m;
        if ((rc = material_parse(NULL, e, name, need_source, &m)))
            return rc;
        int at = find_material(lib, name);
        if (at >= 0) {
            material_free(lib->mat[at]);
            lib->mat[at] = m;
            continue;
        }
        if (grow((void **)&lib->mat, &lib->capmat, lib->nmat + 1, sizeof *lib->mat)) {
            material_free(m);
            return hda_error(HDA_ENOMEM, "out of memory adding material '%s'", name);
        }
        lib->mat[lib->nmat++] = m;
    }
    return refresh_names(lib);
}

/* Adds the entries of a `transducers:` mapping, each replacing an entry of
 * the same name; the core checks only that each is a mapping (with a
 * `source:` when need_source), the plugin that uses it checks the rest. */
int hda_library_add_transducers(hda_library *lib, hda_node map, int need_source)
{
    if (!hda_node_present(map))
        return HDA_OK;
    int rc = hda_node_expect_map(map, "a mapping of transducer names to entries");
    if (rc || (rc = check_count(map, "transducer")))
        return rc;
    for (int i = 0; i < hda_node_len(map); i++) {
        hda_node e;
        const char *name = hda_node_key_at(map, i, &e);
        const char *source = NULL;
        if ((rc = hda_node_expect_map(e, "a transducer entry (a mapping)")) ||
            (rc = hda_cfg_string(e, "source", need_source ? HDA_REQUIRED : 0, &source)))
            return rc;
        if (strlen(name) >= NAME_MAX_)
            return hda_node_error(e, "transducer name '%s' is longer than %d characters",
                                  name, NAME_MAX_ - 1);
        int at = find_transducer(lib, name);
        if (at < 0) {
            if (grow((void **)&lib->tr, &lib->captr, lib->ntr + 1, sizeof *lib->tr))
                return hda_error(HDA_ENOMEM, "out of memory adding transducer '%s'", name);
            at = lib->ntr++;
        }
        snprintf(lib->tr[at].name, sizeof lib->tr[at].name, "%s", name);
        lib->tr[at].node = e;
    }
    return refresh_names(lib);
}

/* Loads datadir/<what>.yaml, checks its `hda: 1` header, and hands its
 * `<what>:` mapping to add(). */
static int load_file(hda_library *lib, const char *datadir, const char *what,
                     int (*add)(hda_library *, hda_node, int))
{
    char path[1024];
    if (snprintf(path, sizeof path, "%s/%s.yaml", datadir, what) >= (int)sizeof path)
        return hda_error(HDA_EINPUT, "data directory name '%s' is too long", datadir);
    hda_doc *doc;
    int rc = hda_doc_load(path, &doc);
    if (rc)
        return rc;
    lib->doc[lib->ndoc++] = doc;
    hda_node root = hda_doc_root(doc);
    const char *keys[] = {"hda", what, NULL};
    long version = 0;
    if ((rc = hda_node_check_keys(root, keys)) ||
        (rc = hda_cfg_int(root, "hda", HDA_REQUIRED, &version)))
        return rc;
    if (version != 1)
        return hda_node_error(hda_node_get(root, "hda"),
                              "unsupported library version %ld (this hda reads 1)", version);
    hda_node map = hda_node_get(root, what);
    if (!hda_node_present(map))
        return hda_node_error(root, "missing required key '%s'", what);
    return add(lib, map, 1);
}

/* Loads the shipped libraries of datadir into lib.  Returns HDA_OK or
 * HDA_EINPUT/HDA_ENOMEM. */
int hda_library_load(hda_library *lib, const char *datadir)
{
    if (lib->ndoc)
        return hda_error(HDA_EINPUT, "the shipped library is already loaded");
    int rc = load_file(lib, datadir, "materials", hda_library_add_materials);
    if (rc)
        return rc;
    return load_file(lib, datadir, "transducers", hda_library_add_transducers);
}

/* ---- Look-ups ------------------------------------------------------------ */

/* The material called name, owned by lib; NULL when absent (no error is
 * recorded). */
const hda_material *hda_library_material(const hda_library *lib, const char *name)
{
    if (!lib || !name)
        return NULL;
    int i = find_material(lib, name);
    return i >= 0 ? lib->mat[i] : NULL;
}

/* The YAML node of transducer name (valid while lib and the config live);
 * an absent node when unknown. */
hda_node hda_library_transducer(const hda_library *lib, const char *name)
{
    hda_node none = {NULL, 0, ""};
    if (!lib || !name)
        return none;
    int i = find_transducer(lib, name);
    return i >= 0 ? lib->tr[i].node : none;
}

/* Comma-separated material names; owned by lib. */
const char *hda_library_material_names(const hda_library *lib)
{
    return lib && lib->mat_names ? lib->mat_names : "(none)";
}

/* Comma-separated transducer names; owned by lib. */
const char *hda_library_transducer_names(const hda_library *lib)
{
    return lib && lib->tr_names ? lib->tr_names : "(none)";
}

/* Checks that m has the kind the caller wants; v locates the message. */
static int check_kind(const hda_library *lib, hda_node v, const hda_material *m, int want_ve,
                      int is_inline)
{
    int ve = m->model != HDA_VE_NONE;
    if (ve == !!want_ve)
        return HDA_OK;
    const char *names = want_ve ? lib->ve_names : lib->elastic_names;
    if (is_inline)
        return hda_node_error(v, want_ve ? "expected a viscoelastic material (an entry with "
                                           "'model:'), got an elastic one"
                                         : "expected an elastic material (youngs_modulus, "
                                           "density), got a viscoelastic one");
    return hda_node_error(v, "material '%s' is %s; expected %s material (one of: %s)",
                          m->name, ve ? "viscoelastic" : "elastic",
                          want_ve ? "a viscoelastic" : "an elastic", names ? names : "(none)");
}

/* Resolves a `material:` value: a library name, or an inline mapping parsed
 * on the spot (and kept by lib, so the result lives as long as lib).
 * Returns HDA_OK and *out (owned by lib) or HDA_EINPUT naming the node. */
int hda_library_resolve(const hda_library *lib, hda_node value, int want_viscoelastic,
                        const hda_material **out)
{
    if (!lib)
        return hda_node_error(value, "no material library to resolve the material from");
    hda_node_kind kind = hda_node_kind_of(value);
    if (kind == HDA_NODE_NONE)
        return hda_node_error(value, "missing material (a library name or a mapping)");
    if (kind == HDA_NODE_SEQ)
        return hda_node_error(value, "expected a material name or a mapping, got a sequence");
    if (kind == HDA_NODE_SCALAR) {
        const char *name = hda_node_scalar(value);
        const hda_material *m = hda_library_material(lib, name);
        if (!m) {
            const char *names = want_viscoelastic ? lib->ve_names : lib->elastic_names;
            return hda_node_error(value, "unknown material '%s'; available %s materials: %s",
                                  name, want_viscoelastic ? "viscoelastic" : "elastic",
                                  names ? names : "(none)");
        }
        int rc = check_kind(lib, value, m, want_viscoelastic, 0);
        if (rc)
            return rc;
        *out = m;
        return HDA_OK;
    }

    inline_cache *c = lib->cache;
    for (int i = 0; i < c->n; i++) {
        if (c->e[i].doc == value.doc && c->e[i].id == value.id) {
            int rc = check_kind(lib, value, c->e[i].m, want_viscoelastic, 1);
            if (rc)
                return rc;
            *out = c->e[i].m;
            return HDA_OK;
        }
    }
    char name[NAME_MAX_];
    const char *p = value.path;
    size_t plen = strlen(p);
    if (plen >= sizeof name)
        p += plen - (sizeof name - 1); /* keep the informative tail of the path */
    memcpy(name, p, strlen(p) + 1);
    hda_material *m;
    int rc = material_parse(lib, value, name, 0, &m);
    if (rc)
        return rc;
    if ((rc = check_kind(lib, value, m, want_viscoelastic, 1))) {
        material_free(m);
        return rc;
    }
    if (grow((void **)&c->e, &c->cap, c->n + 1, sizeof *c->e)) {
        material_free(m);
        return hda_error(HDA_ENOMEM, "out of memory resolving %s", value.path);
    }
    c->e[c->n++] = (inline_entry){value.doc, value.id, m};
    *out = m;
    return HDA_OK;
}

/* ---- Evaluation ---------------------------------------------------------- */

/* Formats a reason into why (len bytes) without recording an error. */
static void say(char *why, size_t len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void say(char *why, size_t len, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, len, fmt, ap);
    va_end(ap);
}

/* Index i with x[i] <= v <= x[i+1] in ascending x[0..n-1] (v is known to lie
 * within x[0] and x[n-1]). */
static int bracket(const double *x, int n, double v)
{
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (x[mid] <= v)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* Linear interpolation of y over x at v, clamped into the table so that a
 * value a rounding error outside it is still accepted. */
static double interp(const double *x, const double *y, int n, double v)
{
    if (v <= x[0])
        return y[0];
    if (v >= x[n - 1])
        return y[n - 1];
    int i = bracket(x, n, v);
    double s = (v - x[i]) / (x[i + 1] - x[i]);
    return y[i] + s * (y[i + 1] - y[i]);
}

/* Kelvin to degrees Celsius, for messages. */
static double celsius(double k) { return k - 273.15; }

/* Evaluates m at f (Hz) and t (K) into *out; HDA_OK, or HDA_EINPUT with the
 * reason in why and no error recorded (the caller decides whether it is one). */
static int modulus_eval(const hda_material *m, double f, double t, double complex *out,
                        char *why, size_t len)
{
    switch (m->model) {
    case HDA_VE_NONE:
        *out = m->youngs_modulus * (1.0 + I * m->loss_factor);
        return HDA_OK;
    case HDA_VE_CONSTANT:
        *out = m->shear_modulus * (1.0 + I * m->shear_loss_factor);
        return HDA_OK;
    case HDA_VE_ZENER: {
        if (!(f >= 0) || !isfinite(f)) {
            say(why, len, "material '%s': frequency %g Hz must be zero or positive", m->name,
                f);
            return HDA_EINPUT;
        }
        /* (i w tau)^alpha = (w tau)^alpha e^{i alpha pi/2}, the principal power. */
        double x = pow(2.0 * M_PI * f * m->tau, m->alpha);
        double complex z = x * cexp(I * m->alpha * M_PI / 2.0);
        *out = (m->g0 + m->ginf * z) / (1.0 + z);
        return HDA_OK;
    }
    case HDA_VE_MASTER:
        break;
    default:
        say(why, len, "material '%s' has no modulus model", m->name);
        return HDA_EINPUT;
    }

    if (!(f > 0) || !isfinite(f)) {
        say(why, len, "material '%s': frequency %g Hz must be positive for a master curve",
            m->name, f);
        return HDA_EINPUT;
    }
    if (!isfinite(t)) {
        say(why, len, "material '%s': temperature is not a number", m->name);
        return HDA_EINPUT;
    }
    double ln_at;
    if (m->nt > 0) {
        double tol = 1e-9 * (m->temp[m->nt - 1] - m->temp[0]);
        if (t < m->temp[0] - tol || t > m->temp[m->nt - 1] + tol) {
            say(why, len, "material '%s': temperature %.4g \u00B0C lies outside its shift "
                "table (%.4g to %.4g \u00B0C)", m->name, celsius(t), celsius(m->temp[0]),
                celsius(m->temp[m->nt - 1]));
            return HDA_EINPUT;
        }
        ln_at = interp(m->temp, m->log_at, m->nt, t);
    } else {
        double d = t - m->wlf_tref;
        if (!(m->wlf_c2 + d > 0)) {
            say(why, len, "material '%s': temperature %.4g \u00B0C is below the WLF limit "
                "t_ref - c2 = %.4g \u00B0C", m->name, celsius(t),
                celsius(m->wlf_tref - m->wlf_c2));
            return HDA_EINPUT;
        }
        ln_at = -m->wlf_c1 * d / (m->wlf_c2 + d) * M_LN10;
    }
    double lfr = log(f) + ln_at;
    double lo = m->log_fr[0], hi = m->log_fr[m->nf - 1], tol = 1e-9 * (hi - lo);
    if (lfr < lo - tol || lfr > hi + tol) {
        say(why, len, "material '%s': reduced frequency %.4g Hz (%.4g Hz at %.4g \u00B0C) "
            "lies outside its master curve (%.4g to %.4g Hz)", m->name, exp(lfr), f,
            celsius(t), exp(lo), exp(hi));
        return HDA_EINPUT;
    }
    double g1 = exp(interp(m->log_fr, m->log_g1, m->nf, lfr));
    double g2 = exp(interp(m->log_fr, m->log_g2, m->nf, lfr));
    *out = g1 + I * g2;
    return HDA_OK;
}

/* The complex Young's modulus E(1 + i eta) of an elastic material or the
 * complex shear modulus G* of a viscoelastic one at f_hz and temp_k, in Pa.
 * Returns HDA_OK and *out, or HDA_EINPUT (recorded with hda_error()) when
 * the point lies outside the material's data. */
int hda_material_modulus(const hda_material *m, double f_hz, double temp_k, double complex *out)
{
    char why[512];
    if (!m)
        return hda_error(HDA_EINPUT, "no material given");
    if (modulus_eval(m, f_hz, temp_k, out, why, sizeof why))
        return hda_error(HDA_EINPUT, "%s", why);
    return HDA_OK;
}
