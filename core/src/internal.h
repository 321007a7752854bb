/* Private declarations shared between libhda's source files (not installed). */
#ifndef HDA_INTERNAL_H
#define HDA_INTERNAL_H

#include "hda/hda.h"

/* Assembly services of model.c, exported to plugins through the host table. */
const hda_model *hda_build_model(const hda_build *b);
int hda_build_layer(hda_build *b, const char *name, int damping, int *layer);
int hda_build_term(hda_build *b, int layer, hda_modulus_fn modulus, void *data, int *term);
int hda_build_add(hda_build *b, int term, int element, unsigned fields, const double *local);
int hda_build_add_dofs(hda_build *b, int term, int n, const int *dofs, const double *local);
int hda_build_own_dof(const hda_build *b, int i, int *dof);
int hda_build_node(const hda_build *b, int *node);
int hda_build_loop(hda_build *b, const double *B, const double *C, hda_gain_fn gain, void *data);
int hda_build_mass(hda_build *b, double kg);

/* Strain energy 1/2 Re(m_t) u^T S_t u of each stiffness term (nterm). */
int hda_energy_terms(const hda_model *m, double f_hz, const double *u, double *Ut);

/* x^T K(f) x (unconjugated) summed element by element, free of the
 * cancellation of the assembled product on fine meshes. */
int hda_stiffness_form(const hda_model *m, double f_hz, const double complex *x,
                       double complex *out);

/* The sum of the frequency-independent stiffness terms a workspace holds
 * ('U' band, (kd + 1) x ndof), and the indices of the others (frf.c). */
const double complex *hda_frf_ws_constant(const hda_frf_ws *ws, const int **vary, int *nvary);

/* A reduced model of the receptance r . u, (K(f) - omega^2 M - loops) u = F
 * (closed_loop: the model's loops included), on the span of full solutions
 * at up to kmax frequencies: exact at each of them, and close beside them
 * (frf_rom.c).  F and r (ndof) must outlive it. */
typedef struct hda_frf_rom hda_frf_rom;
int hda_frf_rom_new(const hda_model *m, int closed_loop, const double *F, const double *r,
                    int kmax, hda_frf_rom **out);
void hda_frf_rom_free(hda_frf_rom *rom);
/* A full solve at f_hz: the receptance there into *h_full, and the solution
 * into the basis (*added 0 when the basis is full or holds it already). */
int hda_frf_rom_add(hda_frf_rom *rom, double f_hz, double complex *h_full, int *added);
/* The reduced model's receptance at f_hz (a k x k solve). */
int hda_frf_rom_eval(hda_frf_rom *rom, double f_hz, double complex *h);
/* Snapshots in the basis. */
int hda_frf_rom_size(const hda_frf_rom *rom);

/* hda_loss_half_power by full solves throughout, without the reduced
 * receptance it first tries: the reference the tests hold it to. */
int hda_loss_half_power_full(const hda_model *m, int closed_loop, double x_in, double x_out,
                             double f_lo, double f_hi, hda_half_power *out);

/* Reads file, or standard input for "-", whole into a new NUL-terminated
 * *text (caller frees) of *len bytes, refusing what is no regular file or
 * larger than HDA_MAX_INPUT_BYTES; what names the expected content
 * ("config file") in messages (yamlnode.c). */
int hda_read_input(const char *file, const char *what, char **text, size_t *len);

/* The warnings of one task of the worker pool, as hda_warn() would have
 * printed them; lost is set when one could not be kept (out of memory). */
typedef struct hda_warn_buf {
    char *text;
    size_t len, cap;
    int lost;
} hda_warn_buf;

/* While buf is set (NULL: none), hda_warn() on the calling thread appends
 * its line to buf instead of printing it (parallel.c). */
void hda_warn_capture(hda_warn_buf *buf);
/* Prints what buf holds on stderr, as hda_warn() would have (the progress
 * bar taken off the line first), and empties and frees it. */
void hda_warn_replay(hda_warn_buf *buf);
/* The buffer hda_warn() appends to on this thread, NULL when it prints. */
hda_warn_buf *hda_warn_capturing(void);
/* A line (without its newline) on stderr among the warnings, in their
 * order: kept in the thread's buffer when it captures, else printed at
 * once around the progress bar.  Not subject to the verbosity. */
void hda_warn_line(const char *line);

/* Tolerances of the peak and half-power search (search.c): the peak in ln f
 * (Brent's tol), a half-power point's |H|^2 relative to the level, and its
 * bracket relative to its distance from the peak in ln f. */
typedef struct hda_search_tol {
    double peak, cross, cross_rel;
} hda_search_tol;
/* hda_peak_search and hda_half_power_search with the tolerances tol (theirs:
 * 1e-8, 1e-12 and 1e-7). */
int hda_peak_search_tol(hda_magnitude_fn mag, void *data, double f_lo, double f_hi, int grid,
                        const hda_search_tol *tol, hda_half_power *out);
int hda_half_power_search_tol(hda_magnitude_fn mag, void *data, double f_lo, double f_hi,
                              int grid, const hda_search_tol *tol, hda_half_power *out);

#endif
