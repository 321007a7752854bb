/* Loss factors over a config's temperature range: the half-power loss factor
 * of a response peak with the model's moduli taken at each temperature. */
#include <math.h>
#include "hda/error.h"
#include "hda/run.h"

int hda_response_over_temperature(hda_model *m, int n, const double *t, double f_lo,
                                  double f_hi, hda_half_power *hp, unsigned char *ok)
{
    /* The moduli read m->temperature at every solve: setting it is all a
     * temperature takes (the controllers stay as tuned at the reference). */
    const double t0 = m->temperature;
    int rc = HDA_OK;
    for (int k = 0; k < n && !rc; k++) {
        m->temperature = t[k];
        rc = hda_response_half_power(m, f_lo, f_hi, &hp[k]);
        ok[k] = !rc && isfinite(hp[k].eta) && isfinite(hp[k].f_peak);
        if (rc == HDA_ENUMERIC) { /* no peak in the band at this temperature */
            hda_error_clear();
            rc = HDA_OK;
        }
    }
    m->temperature = t0;
    return rc;
}

double hda_worst_over_temperature(int n, const hda_half_power *hp, const unsigned char *ok,
                                  int *at)
{
    double worst = INFINITY;
    *at = -1;
    for (int k = 0; k < n; k++) {
        const double eta = ok[k] ? hp[k].eta : 0;
        if (eta < worst) {
            worst = eta;
            *at = k;
        }
    }
    return n ? worst : 0;
}
