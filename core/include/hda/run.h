/* The analysis of a config as an object (create, run, read, free): modes,
 * bands, the three loss factors, energies and masses that analyze, sweep,
 * plot and verify report.
 *
 * A library user runs an analysis like this (errors: hda_errmsg()):
 *
 *     hda_config *cfg;
 *     hda_plugins plugins = {0};
 *     hda_analysis *a = NULL;
 *     hda_plugins_load_dirs(&plugins, "/usr/local/lib/hda/plugins");
 *     if (hda_config_load("beam.yaml", "/usr/local/share/hda", &cfg))
 *         return 2;
 *     hda_analysis_opts opts = hda_analysis_defaults();   // every patch, checked
 *     int rc = hda_analysis_new(cfg, &plugins, &opts, &a);
 *     if (!rc)
 *         rc = hda_analysis_run(a);
 *     const hda_analysis_result *res = rc ? NULL : hda_analysis_result_of(a);
 *     for (int r = 1; res && r <= res->nmodes; r++)
 *         printf("mode %d: %.3f Hz, eta %g\n", r, res->mode[r - 1].f,
 *                res->mode[r - 1].has_hp ? res->mode[r - 1].hp.eta : NAN);
 *     hda_analysis_free(a);
 *     hda_config_free(cfg);
 *     hda_plugins_unload(&plugins);
 */
#ifndef HDA_RUN_H
#define HDA_RUN_H

#include "hda/analysis.h"
#include "hda/model.h"

#ifdef __cplusplus
extern "C" {
#endif

struct hda_plugins;

/* What hda_analysis_run computes besides the modes (bit flags). */
#define HDA_ANALYSIS_COMPLEX 1u    /* the complex-eigenvalue loss factor */
#define HDA_ANALYSIS_HALF_POWER 2u /* the half-power loss factor (FRF solves: the slow part) */
#define HDA_ANALYSIS_ALL (HDA_ANALYSIS_COMPLEX | HDA_ANALYSIS_HALF_POWER)

typedef struct hda_analysis_opts {
    int modes;                 /* bending modes to report; 0: the config's analysis.modes */
    /* keep[p] nonzero keeps the config's patch p (nkeep == cfg->npatch
     * entries, each 0 or 1); NULL keeps every patch. */
    const unsigned char *keep;
    int nkeep;
    int check;                 /* 1: run each patch's patch_check in hda_analysis_new */
    unsigned what;             /* HDA_ANALYSIS_* */
    /* Modes the loss factors are computed for: select[r - 1] nonzero for
     * mode r (modes entries); NULL: every mode.  Frequencies are found for
     * all, as the bands need them. */
    const unsigned char *select;
    /* 1: a mode, MSE or bare mode that cannot be found is a note on that
     * mode (found = 0) and the run goes on, as a sweep point needs; 0: the
     * run fails with its status. */
    int keep_going;
    /* hda_progress() label of the half-power loop; NULL reports nothing
     * (required inside hda_parallel_for tasks). */
    const char *progress;
} hda_analysis_opts;

/* Every patch, checked, every loss factor, the config's number of modes,
 * failures fatal, progress as "analyze: half-power bands". */
hda_analysis_opts hda_analysis_defaults(void);

#define HDA_NOTE_LEN 160

/* One bending mode's results; a value whose has_ flag is 0 was not found,
 * and the matching note says why (never NaN in a printed field). */
typedef struct hda_mode_result {
    int index;          /* r, 1-based among the bending modes */
    int found;          /* f (and f_bare) are valid */
    double f;           /* Hz, the patched beam at its own frequency */
    double f_bare;      /* Hz, the bare beam's (same mesh rule) */
    int has_mse;
    double mse;         /* modal strain energy loss factor (blind to active loops) */
    int has_complex;
    double complex_eta, f_complex; /* complex eigenvalue: eta and the damped frequency, Hz */
    int has_hp;
    hda_half_power hp;  /* half-power: eta, f_peak, f1, f2 (closed loop) */
    char note[HDA_NOTE_LEN];         /* why the mode was not found (keep_going) */
    char complex_note[HDA_NOTE_LEN]; /* why there is no complex eta */
    char hp_note[HDA_NOTE_LEN];      /* why there is no half-power eta */
    double *energy;     /* nlayer_names shares of the mode's strain energy, 0..1 */
} hda_mode_result;

typedef struct hda_analysis_result {
    int nmodes;
    hda_mode_result *mode;   /* mode[r - 1] is bending mode r */
    double f_next;           /* Hz, mode nmodes + 1 (bounds the last band); 0 when not found */
    int nlayer_names;        /* distinct layer names, in order of first appearance */
    const char **layer_name; /* pointers into the model's layers */
    double beam_mass;        /* kg */
    int active;              /* the model has active loops (MSE does not see them) */
} hda_analysis_result;

typedef struct hda_analysis hda_analysis;

/* Builds the model of cfg with the kept patches through
 * hda_model_from_config_subset() (checked when opts->check), ready to run.
 * opts NULL: hda_analysis_defaults().  cfg and plugins must outlive *out.
 * Returns HDA_OK, HDA_EINPUT for bad options (a keep array of the wrong
 * length or with values other than 0 and 1, modes outside 1..HDA_MAX_MODES,
 * a select array without modes), or the model's failure (HDA_EINPUT,
 * HDA_EPLUGIN for a patch whose method is not loaded, HDA_ENUMERIC for a
 * failed check); *out is NULL then. */
int hda_analysis_new(const hda_config *cfg, const struct hda_plugins *plugins,
                     const hda_analysis_opts *opts, hda_analysis **out);

/* Runs each kept patch's patch_check on the model (when opts->check was 0):
 * HDA_OK or the first failing check's status. */
int hda_analysis_check(hda_analysis *a);

/* Computes the results: the bare beam's modes, each patched mode at its own
 * frequency, MSE and energies per layer name, the complex loss factor and
 * the half-power one in the band hda_mode_band() gives between the
 * neighbouring patched modes.  A loss factor that fails or is not finite is
 * has_X = 0 with its note (never an error).  Returns HDA_OK or a status;
 * run once. */
int hda_analysis_run(hda_analysis *a);

/* The results after hda_analysis_run (NULL before). */
const hda_analysis_result *hda_analysis_result_of(const hda_analysis *a);

/* The analysed model (masses: m->beam_mass, m->patch[p].mass), e.g. to call
 * each patch's patch_report on: the report stays the plugin's. */
hda_model *hda_analysis_model(hda_analysis *a);

/* Frees a (NULL is fine), at any stage. */
void hda_analysis_free(hda_analysis *a);

/* The half-power loss factor of the receptance analysis.force_at ->
 * analysis.response_at of the config m was built from (m->cfg), loops
 * closed, around the peak in [f_lo, f_hi]: the one response every command
 * ranks and reports.  HDA_EINPUT when m has no config. */
int hda_response_half_power(const hda_model *m, double f_lo, double f_hi, hda_half_power *out);
/* hda_response_half_power at each of the n temperatures t (K) into hp[k],
 * with ok[k] 0 where the band holds no peak at t[k]; m's temperature is
 * restored.  HDA_OK, or the first failure other than a missing peak. */
int hda_response_over_temperature(hda_model *m, int n, const double *t, double f_lo,
                                  double f_hi, hda_half_power *hp, unsigned char *ok);
/* The smallest loss factor of n from hda_response_over_temperature, a
 * temperature without a peak counting as 0; *at gets its index. */
double hda_worst_over_temperature(int n, const hda_half_power *hp, const unsigned char *ok,
                                  int *at);
/* After hda_analysis_run on a config with a temperature range: mode r's
 * half-power loss factors at the range's temperatures (hda_config_temperatures)
 * through *t, *hp and *ok as hda_response_over_temperature gives them.
 * Returns their number; 0 for one temperature or a mode not analysed. */
int hda_analysis_over_temperature(const hda_analysis *a, int r, const double **t,
                                  const hda_half_power **hp, const unsigned char **ok);
/* The largest |H| of that same response in [f_lo, f_hi] (out->f_peak,
 * out->peak), by hda_loss_peak(): HDA_ENUMERIC, with the edge in out, when
 * it lies at an edge of the band. */
int hda_response_peak(const hda_model *m, double f_lo, double f_hi, hda_half_power *out);

#ifdef __cplusplus
}
#endif
#endif
