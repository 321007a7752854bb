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

/* Half-power loss factor of the receptance w(x_out)/F(x_in) (x in m) around
 * the peak inside [f_lo, f_hi]: the peak is bracketed on a coarse grid and
 * refined by golden section, the two half-power points by bisection;
 * eta = (f2 - f1) / f_peak.  HDA_ENUMERIC when the band holds no clear peak
 * or a half-power point cannot be found in it. */
typedef struct hda_half_power {
    double f_peak, f1, f2, eta, peak; /* peak = |H| at f_peak, m/N */
    int evaluations;                  /* FRF solves used */
} hda_half_power;
int hda_loss_half_power(const hda_model *m, int closed_loop, double x_in, double x_out,
                        double f_lo, double f_hi, hda_half_power *out);

#ifdef __cplusplus
}
#endif
#endif
