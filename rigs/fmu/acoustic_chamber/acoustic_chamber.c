/* Acoustic chamber or horn stand (01-equipment §10): SPL to pressure, band spectrum.
 *
 * The overall level follows its command with a first-order lag par_tau (in dB, from the
 * threshold of hearing when the source switches on); the pressure spectrum is a power law
 * f^par_slope across [par_f_lo, par_f_hi] (pink by default). P = P_min 10^(L/20) with
 * P_min = 2e-5 Pa (10-accelerometers §1.9). Errors: A1 band error (one draw per run), A2
 * microphone-to-DUT difference, A3 microphone sensitivity, A4 fluctuation per step. The DUT's
 * pressure time series is synthesised by the instrument model from true_p_rms and the band. */
#include <math.h>
#include "fmu_common.h"
#include "rng.h"

#define P_MIN 2e-5

typedef struct { Rng rng; double L, a1; int on; } State;

size_t model_state_size(void) { return sizeof(State); }

/* integral of f^slope over [a, b] */
static double pint(double a, double b, double slope) {
    if (!(b > a)) return 0.0;
    if (fabs(slope + 1.0) < 1e-12) return log(b / a);
    return (pow(b, slope + 1.0) - pow(a, slope + 1.0)) / (slope + 1.0);
}

static void evaluate(Instance *m, double h) {
    State *s = (State *)m->s;
    double cmd = RV(cmd_spl);
    int on = cmd > 0.0;
    if (on && !s->on) s->L = 0.0;
    s->on = on;
    if (on) {
        if (RV(par_tau) > 0.0 && h > 0.0) s->L += (cmd - s->L) * (1.0 - exp(-h / RV(par_tau)));
        else if (!(RV(par_tau) > 0.0)) s->L = cmd;
    }
    double fl = h > 0.0 ? rng_gauss(&s->rng, RV(par_fluct)) : 0.0;
    double Ld = s->L + s->a1 + RV(par_spatial_error);
    double Lm = s->L + s->a1 + RV(par_mic_error) + fl;
    RV(true_spl) = on ? Ld : 0.0;
    RV(true_p_rms) = on ? P_MIN * pow(10.0, Ld / 20.0) : 0.0;
    RV(meas_spl) = on ? Lm : 0.0;
    RV(f_lo) = RV(par_f_lo);
    RV(f_hi) = RV(par_f_hi);
    RV(slope) = RV(par_slope);
    const double fc[8] = {63, 125, 250, 500, 1000, 2000, 4000, 8000};
    double tot = pint(RV(par_f_lo), RV(par_f_hi), RV(par_slope));
    double *band[8] = {&RV(band_spl_1), &RV(band_spl_2), &RV(band_spl_3), &RV(band_spl_4),
                       &RV(band_spl_5), &RV(band_spl_6), &RV(band_spl_7), &RV(band_spl_8)};
    for (int k = 0; k < 8; k++) {
        double a = fmax(fc[k] / sqrt(2.0), RV(par_f_lo)), b = fmin(fc[k] * sqrt(2.0), RV(par_f_hi));
        double fr = tot > 0.0 ? pint(a, b, RV(par_slope)) / tot : 0.0;
        *band[k] = (on && fr > 0.0) ? Lm + 10.0 * log10(fr) : 0.0;
    }
    IV(sts_spl_stable) = on && fabs(Lm - cmd) <= RV(par_stable_band);
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(par_rng_seed));
    s->a1 = rng_gauss(&s->rng, RV(par_band_error));
    s->L = 0.0;
    s->on = 0;
    evaluate(m, 0.0);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    (void)t;
    evaluate(m, h);
    return 0;
}
