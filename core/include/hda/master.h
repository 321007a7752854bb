/* A master curve fitted to identified modulus points: WLF shift factors and a
 * fractional Zener model, its residuals, and the materials entry it writes.
 *
 * The model (docs/master-curve.md):
 *   log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref),   f_R = f a_T,
 *   G*(f, T) = (G0 + Ginf (i 2 pi f_R tau)^alpha) / (1 + (i 2 pi f_R tau)^alpha),
 * fitted by least squares on ln G' and ln eta (NLopt BOBYQA, several starts).
 * Points at one temperature only fit no shift: C1 = C2 = 0, a_T = 1, and the
 * fit (and its materials entry) holds at that temperature alone.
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

/* Every parameter and figure of merit of a fit, for reports. */
typedef struct hda_master_params {
    int shifted;          /* 1: C1, C2 fitted; 0: one temperature, a_T = 1 */
    double c1;            /* WLF C1 (dimensionless, log10 a_T); 0 when unshifted */
    double c2;            /* WLF C2 [K]; 0 when unshifted */
    double t_ref_k;       /* reference temperature [K] */
    double g0, g_inf;     /* relaxed and glassy moduli [Pa] */
    double alpha;         /* fractional order, 0 < alpha < 1 */
    double tau;           /* relaxation time at T_ref [s] */
    int n;                /* points fitted */
    double t_min_k, t_max_k;         /* measured temperatures [K] */
    double fr_min_hz, fr_max_hz;     /* reduced frequencies f a_T covered [Hz] */
    double rms_storage, max_storage; /* |relative residual| of G' over the points */
    double rms_eta, max_eta;         /* |relative residual| of eta over the points */
} hda_master_params;

/* Fits shift factors and a fractional Zener model to the n points p.
 * t_ref_k <= 0 chooses the median of the distinct measured temperatures.
 * Unknowns: 4 (G0, Ginf, alpha, tau), plus 2 (C1, C2) with more than one
 * temperature; n must be at least that.  Returns HDA_OK and *out (free with
 * hda_master_fit_free()), HDA_EINPUT for too few points, a non-finite or
 * non-positive value, or a T_ref outside (T_min - 50 K, T_max + 50 K), and
 * HDA_ENUMERIC when the optimizer fails (each with hda_errmsg()). */
int hda_master_fit_points(const hda_modulus_point *p, int n, double t_ref_k,
                          hda_master_fit **out);

/* Frees fit; NULL is allowed. */
void hda_master_fit_free(hda_master_fit *fit);

/* The fitted complex modulus G' + i G'' at f_hz (> 0) and temp_k.  HDA_EINPUT
 * when temp_k lies at or below the WLF limit T_ref - C2, or f is not positive. */
int hda_master_fit_modulus(const hda_master_fit *fit, double f_hz, double temp_k,
                           double complex *g);

/* log10 a_T at temp_k (0 for an unshifted fit); HDA_EINPUT as above. */
int hda_master_fit_log_shift(const hda_master_fit *fit, double temp_k, double *log10_at);

/* Per point p[i]: (fit - measured) / measured of G' into rel_storage[i] and
 * of eta into rel_eta[i] (either array may be NULL).  Returns HDA_OK, or
 * HDA_EINPUT for a bad point or one outside the fit's temperature range. */
int hda_master_fit_residuals(const hda_master_fit *fit, const hda_modulus_point *p, int n,
                             double *rel_storage, double *rel_eta);

/* All parameters and the residual summary of the fitted points. */
void hda_master_fit_params(const hda_master_fit *fit, hda_master_params *out);

/* The i-th named parameter (i = 0, 1, ...): name ("c1", "c2", "t_ref", "g0",
 * "g_inf", "alpha", "tau"), value and unit ("", "K", "Pa", "s") in SI.
 * Returns HDA_OK, or HDA_EINPUT past the last one (a loop's end). */
int hda_master_fit_param(const hda_master_fit *fit, int i, const char **name, double *value,
                         const char **unit);

/* Writes a materials entry named name (indented for a `materials:` mapping,
 * two spaces) with source: source, density [kg/m^3], as a `master-curve`
 * model: the fitted curve tabulated at 10 points a decade over the reduced
 * frequencies measured widened by 3 decades each side, with `wlf:` (or, for
 * an unshifted fit, a flat shift table over T +- 0.5 K).  Any config loads
 * it; hda_material_modulus() then agrees with hda_master_fit_modulus() to
 * 0.1 % inside that range.  HDA_EINPUT for a bad name or density,
 * HDA_ENUMERIC when out cannot be written. */
int hda_master_fit_write_material(const hda_master_fit *fit, const char *name,
                                  const char *source, double density, FILE *out);

#ifdef __cplusplus
}
#endif
#endif
