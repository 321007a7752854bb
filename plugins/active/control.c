/* The PPF controller H(w) of eq. 54, the amplifier A(w) of App. N.3.2 and
 * the loop factor s A H the core's Woodbury solve multiplies B C^T with. */
#include <math.h>
#include "active.h"

double complex pz_ppf(const pz_ctrl *c, double w)
{
    const double wc = 2 * M_PI * c->fc, wc2 = wc * wc;
    return c->g * wc2 / (wc2 - w * w + 2.0 * I * c->zeta * wc * w);
}

double complex pz_amp_response(const pz_amp *a, double w)
{
    double complex A = a->gain;
    if (a->bandwidth > 0)
        for (int k = 0; k < a->order; k++)
            A /= 1.0 + I * w / (2 * M_PI * a->bandwidth);
    if (a->delay > 0)
        A *= cexp(-I * w * a->delay);
    return A;
}

double complex pz_ctrl_gain(const pz_ctrl *c, double w)
{
    return c->polarity * pz_amp_response(&c->amp, w) * pz_ppf(c, w);
}

/* The core calls this for every frequency of a closed-loop solve; it reads
 * the controller in place, so tuning changes take effect without assembly. */
int pz_gain_fn(void *data, double w, double complex *g)
{
    *g = pz_ctrl_gain(data, w);
    return HDA_OK;
}
