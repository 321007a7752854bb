/* Loss factors of a beam with a uniform structural loss factor, where all
 * three methods have the exact answer eta_b (stiffness-proportional damping). */
#include <complex.h>
#include <string.h>
#include "hda/hda.h"
#include "unit.h"

static hda_model *damped_cantilever(double eta, int ne)
{
    hda_beam b = {0.2868, 0.040, 0.002, 70e9, 2700, eta, {HDA_BC_CLAMPED, HDA_BC_FREE}};
    hda_model *m = NULL;
    CU_ASSERT_FATAL(hda_model_new(&b, 293.15, &m) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_mesh(m, ne) == HDA_OK);
    CU_ASSERT_FATAL(hda_model_assemble(m) == HDA_OK);
    return m;
}

static void test_three_ways_agree(void)
{
    const double eta_b = 0.0237;
    hda_model *m = damped_cantilever(eta_b, 60);
    double *phi = malloc((size_t)m->ndof * sizeof *phi);
    for (int r = 1; r <= 3; r++) {
        double f, eta_mse, eta_c, fc, frac[1];
        CU_ASSERT_FATAL(hda_mode_at_own_frequency(m, r, 0, &f, phi) == HDA_OK);
        CU_ASSERT(hda_loss_mse(m, f, phi, &eta_mse, frac) == HDA_OK);
        UNIT_REL(eta_mse, eta_b, 1e-12);
        UNIT_REL(frac[0], 1.0, 1e-12);
        CU_ASSERT(hda_loss_complex(m, f, phi, &fc, &eta_c, NULL) == HDA_OK);
        UNIT_REL(eta_c, eta_b, 1e-9);
        /* undamped frequency f; damped Re lambda equals omega^2: same f */
        UNIT_REL(fc, f, 1e-9);
        hda_half_power hp;
        CU_ASSERT(hda_loss_half_power(m, 0, 0.02 * 0.2868, 0.2868, f / 1.5, f * 1.5, &hp) == HDA_OK);
        /* for hysteretic damping the half-power width is eta to O(eta^2) */
        UNIT_REL(hp.eta, eta_b, 0.01);
        UNIT_REL(hp.f_peak, f, 1e-3);
        CU_ASSERT(hp.evaluations < 250);
    }
    free(phi);
    hda_model_free(m);
}

static void test_half_power_errors(void)
{
    hda_model *m = damped_cantilever(0.01, 30);
    hda_half_power hp;
    /* a band between modes holds no peak */
    CU_ASSERT(hda_loss_half_power(m, 0, 0.0057, 0.2868, 40, 90, &hp) == HDA_ENUMERIC);
    CU_ASSERT(strstr(hda_errmsg(), "no resonance peak") != NULL);
    CU_ASSERT(hda_loss_half_power(m, 0, 0.0057, 0.2868, 90, 40, &hp) == HDA_EINPUT);
    /* a band too narrow to hold the half-power points */
    CU_ASSERT(hda_loss_half_power(m, 0, 0.0057, 0.2868, 19.9, 20.15, &hp) == HDA_ENUMERIC);
    hda_model_free(m);
}

static void test_energy_ratio_bare(void)
{
    hda_model *m = damped_cantilever(0.01, 20);
    double *phi = malloc((size_t)m->ndof * sizeof *phi), f, ratio = -1;
    CU_ASSERT_FATAL(hda_mode_at_own_frequency(m, 1, 0, &f, phi) == HDA_OK);
    CU_ASSERT(hda_energy_ratio(m, f, phi, &ratio) == HDA_OK);
    CU_ASSERT_EQUAL(ratio, 0.0); /* the base is no damping layer */
    free(phi);
    hda_model_free(m);
}

int main(void)
{
    static const unit_test tests[] = {
        {"MSE, complex and half-power equal eta_b", test_three_ways_agree},
        {"half-power errors", test_half_power_errors},
        {"energy ratio of a bare beam", test_energy_ratio_bare},
        {NULL, NULL}};
    return unit_run("loss", tests);
}
