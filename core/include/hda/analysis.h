/* Loss factors three ways (THEORY §6): modal strain energy, complex
 * eigenvalue, half-power bandwidth of the frequency response. */
#ifndef HDA_ANALYSIS_H
#define HDA_ANALYSIS_H

#include "hda/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Modal strain energy loss factor of vector phi with the stiffness at f:
 * eta = sum_j eta_j U_j / sum_j U_j over terms, eta_j = Im m_j / Re m_j.
 * layer_fraction (nlayer entries, may be NULL) receives each layer's share of
 * the strain energy. */
int hda_loss_mse(const hda_model *m, double f_hz, const double *phi, double *eta,
                 double *layer_fraction);

/* Strain-energy ratio phi_system (eq. 2): energy in layers flagged damping
 * over the total, for vector phi at f. */
int hda_energy_ratio(const hda_model *m, double f_hz, const double *phi, double *ratio);

/* The r-th (1-based) elastic bending mode with the stiffness evaluated at
 * that mode's own frequency (fixed-point iteration for frequency-dependent
 * moduli).  On return *f_hz is the frequency and phi (ndof) the M-normalised
 * vector. */
int hda_mode_at_own_frequency(const hda_model *m, int r, double f_guess, double *f_hz,
                              double *phi);

/* Complex eigenvalue (K*(f) - lambda M) phi = 0 nearest the real mode phi0
 * with frequency f0, by Rayleigh-quotient iteration on the complex
 * symmetric band factorisation, re-evaluating K* at f = sqrt(Re lambda)/2pi
 * until it converges.  Gives the damped frequency and eta = Im/Re lambda;
 * phi_out (ndof complex, may be NULL) receives the complex mode. */
int hda_loss_complex(const hda_model *m, double f0, const double *phi0, double *f_hz,
                     double *eta, double complex *phi_out);

/* Half-power figures of a resonance peak: eta = (f2 - f1) / f_peak, with
 * |H(f1)| = |H(f2)| = peak / sqrt(2). */
typedef struct hda_half_power {
    double f_peak, f1, f2, eta, peak; /* peak = |H| at f_peak, in the response's unit */
    int evaluations;                  /* magnitude evaluations (FRF solves) used */
} hda_half_power;

/* A function of one variable to maximise, into *value; HDA_OK or a status. */
typedef int (*hda_objective_fn)(void *data, double x, double *value);

/* Brent's method: a local maximum of fn on [a, b], from x in [a, b] whose
 * value fx is known, to about tol in x; *x_best and *f_best.  fn's failure
 * status is returned as is.  Golden-section steps keep it safe on a value
 * that jumps (an inadmissible setting scored low), parabolic ones make it
 * fast where the curve is smooth: about 6 to 10 evaluations on a peak. */
int hda_maximize(hda_objective_fn fn, void *data, double a, double b, double x, double fx,
                 double tol, double *x_best, double *f_best);

/* |H| of a response at f_hz into *mag; HDA_OK or a status (with hda_error). */
typedef int (*hda_magnitude_fn)(void *data, double f_hz, double *mag);

/* The largest |H| in [f_lo, f_hi]: bracketed on a grid of `grid` points
 * (at least 8) even in ln f, refined by Brent's method to 1e-8 in ln f;
 * out->f_peak and out->peak.  HDA_ENUMERIC when the largest grid value lies
 * at an edge of the band ("no resonance peak"); out then holds that edge. */
int hda_peak_search(hda_magnitude_fn mag, void *data, double f_lo, double f_hi, int grid,
                    hda_half_power *out);

/* hda_peak_search, then the two half-power points by the Illinois method in
 * ln f, each to 1e-12 in ln|H|; every field of out.  HDA_ENUMERIC when the
 * band holds no clear peak or a half-power point lies outside it (out then
 * holds the peak).  A grid of 48 points and about 25 more evaluations is
 * typical. */
int hda_half_power_search(hda_magnitude_fn mag, void *data, double f_lo, double f_hi, int grid,
                          hda_half_power *out);

/* hda_half_power_search on n measured samples (f increasing, Hz; mag > 0,
 * any unit) in [f_lo, f_hi], on the curve through them that is linear in
 * (ln f, ln|H|) between samples and, over the samples around the band's
 * largest within 10 % of it (at least it and its two neighbours), the
 * least-squares parabola in ln f: the peak interpolated between samples
 * with their noise averaged, each half-power point by linear interpolation
 * in ln f.  A band the samples stop short of shrinks to them.  HDA_EINPUT
 * for samples out of order or not positive; HDA_ENUMERIC when the band
 * holds fewer than three samples, its largest is at an edge, or a
 * half-power point lies beyond it; out->evaluations counts interpolant
 * evaluations. */
int hda_half_power_sampled(const double *f, const double *mag, int n, double f_lo, double f_hi,
                           hda_half_power *out);

/* The band a mode at f is taken in, between its neighbours: from the
 * geometric mean with the mode below (f / 3 when f_below <= 0: none) to that
 * with the mode above (3 f when f_above <= 0).  The one band rule of analyze,
 * sweep, design and verify. */
void hda_mode_band(double f_below, double f, double f_above, double band[2]);

/* Half-power loss factor of the receptance w(x_out)/F(x_in) (x in m, |H| in
 * m/N) around the peak inside [f_lo, f_hi], by the search of
 * hda_half_power_search on a 48-point grid, the peak to 1e-7 in ln f and the
 * half-power points to 1e-6 (eta to about 1e-5).  The search runs on a
 * reduced model of the receptance built from about 11 full-model solves
 * and checked against full solves at the result's frequencies (the error
 * they imply for eta below 1e-6 of it); where that check fails, on
 * full-model solves throughout (about 70). */
int hda_loss_half_power(const hda_model *m, int closed_loop, double x_in, double x_out,
                        double f_lo, double f_hi, hda_half_power *out);
/* The largest |H| of the same receptance in [f_lo, f_hi] by hda_peak_search
 * (out->f_peak and out->peak; HDA_ENUMERIC, with the edge in out, when it
 * lies at an edge of the band). */
int hda_loss_peak(const hda_model *m, int closed_loop, double x_in, double x_out, double f_lo,
                  double f_hi, hda_half_power *out);

#ifdef __cplusplus
}
#endif
#endif
