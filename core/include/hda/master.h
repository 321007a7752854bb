/* A master curve fitted to identified modulus points: WLF shift factors and
 * a smoothed tabulated curve of G' and eta over reduced frequency, its
 * residuals, and the materials entry it writes.
 *
 * The model (docs/master-curve.md):
 *   log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref),   f_R = f a_T,
 *   ln G' and ln eta piecewise linear in log10 f_R between nodes at every
 *   half decade (the library's own `master-curve` form), the node values
 *   by least squares on ln G' and ln eta with a penalty on their second
 *   differences (the smoothing); continued along the end segments (G' never
 *   falling) for one decade beyond the reduced range measured, where the
 *   fit ends.
 * C1, C2 by NLopt BOBYQA (several starts) on the penalized sum of squares,
 * the node values for each shift by linear least squares (LAPACK).  A
 * smoothed table rather than a fractional Zener model: measured curves
 * (ISD112's own) need not obey the one relation between G' and eta that a
 * 4-parameter model imposes, which misses ISD112 by 5-12 %.  Points at one
 * temperature only fit no shift: C1 = C2 = 0, a_T = 1, and the fit (and its
 * materials entry) holds within 0.5 K of that temperature alone.
 *
 * The plot of a fit lives in the hda command (core/cli/plot.h):
 *   int cli_plot_master(const hda_master_fit *fit, const hda_modulus_point *p, int n,
 *                       const char *file);
 * writes G' and eta against reduced frequency f a_T (log axes), the fitted
 * curve and the points per temperature, to file (.svg or .png). */
#ifndef HDA_MASTER_H
#define HDA_MASTER_H

#include <complex.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* One identified point: the core's complex modulus at one frequency and
 * temperature (G' or E', whichever was identified; the fit does not care). */
typedef struct hda_modulus_point {
    double f_hz, temp_k; /* where it was identified: Hz, kelvin */
    double storage;      /* G' or E' [Pa], > 0 */
    double eta;          /* loss factor G''/G', > 0 */
} hda_modulus_point;

typedef struct hda_master_fit hda_master_fit;

/* Points whose temperatures lie closer than this [K] share one temperature
 * (thermocouple resolution): for the fit, and for grouping them in a plot. */
#define HDA_MASTER_SAME_TEMPERATURE_K 0.01

/* Every parameter and figure of merit of a fit, for reports. */
typedef struct hda_master_params {
    int shifted;          /* 1: C1, C2 fitted; 0: one temperature, a_T = 1 */
    double c1;            /* WLF C1 (dimensionless, log10 a_T); 0 when unshifted */
    double c2;            /* WLF C2 [K]; 0 when unshifted */
    double t_ref_k;       /* reference temperature [K] */
    double smoothing;     /* the penalty's weight lambda (dimensionless) */
    int nnode;            /* nodes of the curves, >= 2 */
    const double *node_log10_hz;    /* node[k]: log10 f_R [Hz], every half decade */
    const double *node_ln_storage;  /* ln G' [ln Pa] at node k */
    const double *node_ln_eta;      /* ln eta at node k; all three owned by the fit */
    int n;                           /* points fitted */
    double t_min_k, t_max_k;         /* measured temperatures [K] */
    double fr_min_hz, fr_max_hz;     /* reduced frequencies f a_T measured [Hz] */
    double rms_storage, max_storage; /* |relative residual| of G' over the points */
    double rms_eta, max_eta;         /* |relative residual| of eta over the points */
} hda_master_params;

/* Fits shift factors and the curves to the n points p.  t_ref_k <= 0
 * chooses the median of the distinct measured temperatures (the lower of the
 * two middle ones for an even count); see HDA_MASTER_SAME_TEMPERATURE_K.
 * Unknowns per curve: its slope and level, plus C1, C2 with more than one
 * temperature (the nodes beyond a line are the smoothing's); n must be at
 * least that: 2 points, or 4 over temperatures.  A fit whose reduced range
 * would span more than 40 decades is refused.  Returns HDA_OK and *out
 * (free with hda_master_fit_free()), HDA_EINPUT for too few points, a
 * non-finite or non-positive value, or a T_ref outside the library's
 * temperatures (73.15 to 773.15 K) for a point or T_ref, and HDA_ENUMERIC
 * when the optimizer fails or the shifted points leave more than a decade
 * between neighbouring reduced frequencies (the points do not determine
 * the shift); each with hda_errmsg(). */
int hda_master_fit_points(const hda_modulus_point *p, int n, double t_ref_k,
                          hda_master_fit **out);

/* Frees fit; NULL is allowed. */
void hda_master_fit_free(hda_master_fit *fit);

/* The fitted complex modulus G' + i G'' at f_hz (> 0) and temp_k.  HDA_EINPUT
 * when temp_k lies at or below the WLF limit T_ref - C2 (or, unshifted, more
 * than 0.5 K from the one temperature), f is not positive, or f a_T lies
 * more than one decade outside the reduced range measured. */
int hda_master_fit_modulus(const hda_master_fit *fit, double f_hz, double temp_k,
                           double complex *g);

/* log10 a_T at temp_k (0 for an unshifted fit); HDA_EINPUT at or below the
 * WLF limit. */
int hda_master_fit_log_shift(const hda_master_fit *fit, double temp_k, double *log10_at);

/* The reduced frequencies [Hz] hda_master_fit_modulus() accepts: the range
 * measured widened by one decade each side. */
void hda_master_fit_range(const hda_master_fit *fit, double *fr_lo_hz, double *fr_hi_hz);

/* Per point p[i]: (fit - measured) / measured of G' into rel_storage[i] and
 * of eta into rel_eta[i] (either array may be NULL).  Returns HDA_OK, or
 * HDA_EINPUT for a bad point or one the fit refuses (as above). */
int hda_master_fit_residuals(const hda_master_fit *fit, const hda_modulus_point *p, int n,
                             double *rel_storage, double *rel_eta);

/* All parameters and the residual summary of the fitted points. */
void hda_master_fit_params(const hda_master_fit *fit, hda_master_params *out);

/* The i-th named scalar parameter (i = 0, 1, ...): name ("c1", "c2",
 * "t_ref", "smoothing"), value and unit ("" or "K"); the nodes are in
 * hda_master_params.  Returns HDA_OK, or HDA_EINPUT past the last one (a
 * loop's end; no error recorded). */
int hda_master_fit_param(const hda_master_fit *fit, int i, const char **name, double *value,
                         const char **unit);

/* Writes a materials entry named name (indented for a `materials:` mapping,
 * two spaces) with source: source, density [kg/m^3], as a `master-curve`
 * model: the fit's nodes and the two ends of hda_master_fit_range() (cut
 * where the library's modulus range, 100 Pa to 1e13 Pa, ends), with `wlf:`
 * (or, for an unshifted fit, a flat shift table over T +- 0.5 K).  Any
 * config loads it, and the library interpolates it as the fit does:
 * hda_material_modulus() agrees with hda_master_fit_modulus() to 1e-6.
 * HDA_EINPUT for a bad name (1 to 63 of A-Z a-z 0-9 - _ . +), an empty
 * source or a density outside 1 to 30000 kg/m^3, HDA_ENUMERIC when out
 * cannot be written. */
int hda_master_fit_write_material(const hda_master_fit *fit, const char *name,
                                  const char *source, double density, FILE *out);

#ifdef __cplusplus
}
#endif
#endif
