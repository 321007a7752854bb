/* Material identification from beam tests (THEORY §13): a layer's complex
 * modulus from measured resonances, by ASTM E756's closed forms and by
 * inverting hda's own model (docs/identify.md). */
#ifndef HDA_IDENTIFY_H
#define HDA_IDENTIFY_H

#include <complex.h>
#include "hda/config.h"
#include "hda/model.h"

#ifdef __cplusplus
extern "C" {
#endif

struct hda_plugins;

/* The most measured points one identification reads. */
#define HDA_MAX_MEASURED 256

/* Which layer of the identified patch is unknown (`identify.layer`). */
typedef enum hda_identify_layer {
    HDA_IDENTIFY_CORE = 0,  /* a cld patch's viscoelastic core: G* (sandwich specimen) */
    HDA_IDENTIFY_FREE_LAYER /* a cld patch's constraining layer over a thin stiff bond,
                             * standing for the free layer of an Oberst beam: E* */
} hda_identify_layer;

/* What is identified (`identify.fit`). */
typedef enum hda_identify_fit {
    HDA_IDENTIFY_POINTWISE = 0, /* one modulus per measured point, from its f and eta */
    HDA_IDENTIFY_CONSTANT       /* one modulus for all points, from their loss factors */
} hda_identify_fit;

/* One measured resonance of the specimen. */
typedef struct hda_measured {
    int mode;        /* 1-based bending mode */
    double temp_k;   /* K */
    double bare_hz;  /* the bare beam's frequency of the mode, 0 when not given */
    double f_hz;     /* the specimen's, 0 when not given (constant fit only) */
    double eta;      /* the specimen's loss factor */
    char where[256]; /* "file:line:column: measured[2]" or "file.csv:4", for notes */
} hda_measured;

/* What `identify:` and `measured:` (or a CSV) say. */
typedef struct hda_identify_spec {
    int patch; /* 0-based index into cfg->patch */
    hda_identify_layer layer;
    hda_identify_fit fit;
    int npoint;
    hda_measured point[HDA_MAX_MEASURED];
    char source[256]; /* the file the points came from */
} hda_identify_spec;

/* Reads the config's `identify:` block (patch: 1-based, default 1; layer:
 * core | free-layer, default core; fit: pointwise | constant, default
 * pointwise) and its `measured:` list into *spec (strict keys, located
 * errors, HDA_EINPUT).  With want_points 0 a missing `measured:` is no
 * error (the points come from a CSV); given, it is refused then, so that a
 * run never silently ignores one of two sources. */
int hda_identify_spec_read(const hda_config *cfg, int want_points, hda_identify_spec *spec);

/* Checks one point as the readers leave it (mode within the config's
 * analysis, a frequency where the fit needs one, finite positive values);
 * HDA_EINPUT naming p->where. */
int hda_identify_point_check(const hda_config *cfg, const hda_identify_spec *spec,
                             const hda_measured *p);

/* ASTM E756's reduction of one point (valid only for a standard
 * specimen). */
typedef struct hda_astm_point {
    int ok;            /* 0: not applicable, why says it */
    double storage;    /* G' (sandwich) or E' (Oberst), Pa */
    double eta;        /* the layer's loss factor */
    char why[200];
} hda_astm_point;

/* The FE inversion of one point, or of all of them (constant fit). */
typedef struct hda_fe_point {
    int status;        /* HDA_OK, or HDA_ENUMERIC: not converged (note says why) */
    double storage, eta;
    int iterations;
    double residual;   /* max |ln(model/measured)| over f and eta at the end */
    double f_model, eta_model; /* what the model gives with the result */
    char note[640];
} hda_fe_point;

typedef struct hda_identify_result {
    int npoint;
    /* "sandwich" or "oberst", or NULL with not_standard saying why */
    const char *standard;
    char not_standard[200];
    hda_astm_point astm[HDA_MAX_MEASURED];
    hda_fe_point fe[HDA_MAX_MEASURED]; /* constant fit: fe[i].f_model/eta_model per point,
                                        * storage/eta/iterations the common result */
    int nfailed;       /* FE points that did not converge */
    double density;    /* of the identified layer's material, kg/m^3 */
} hda_identify_result;

/* Identifies spec's layer from spec's points on the specimen cfg describes
 * (models built with plugins).  Fills *res (the caller's; nothing to free).
 * Returns HDA_OK even when points fail to converge (res->nfailed counts
 * them, each with a located note), HDA_EINPUT for a specimen whose patch
 * has no such layer, another status for a failure of the model. */
int hda_identify_run(const hda_config *cfg, const struct hda_plugins *plugins,
                     const hda_identify_spec *spec, hda_identify_result *res);

/* ASTM E756 alone on one point of cfg's specimen (what hda_identify_run
 * reports).  Returns 1 when the specimen is standard (then *astm holds the
 * point's reduction or why it is not applicable), 0 with why filled. */
int hda_identify_astm(const hda_config *cfg, const hda_identify_spec *spec,
                      const hda_measured *p, hda_astm_point *astm, const char **kind,
                      char *why, size_t whylen);

/* The forward model: mode r's complex-eigenvalue frequency and loss factor
 * of cfg's specimen at temp_k with spec's layer given the modulus of
 * material mat scaled by scale (mat NULL: the constant modulus g).  Used
 * by the synthetic tests to make measurements.  f_guess: near the mode. */
int hda_identify_forward(const hda_config *cfg, const struct hda_plugins *plugins,
                         const hda_identify_spec *spec, int r, double temp_k,
                         const hda_material *mat, double scale, double complex g, double f_guess,
                         double *f_hz, double *eta);

#ifdef __cplusplus
}
#endif
#endif
