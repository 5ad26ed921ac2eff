/* Acoustic chamber or horn stand (01-equipment §10): SPL to pressure, band spectrum.
 *
 * The overall level follows its command with a first-order lag par_tau (in dB, from the
 * threshold of hearing when the source switches on); the pressure spectrum is a power law
 * f^par_slope across [par_f_lo, par_f_hi] (pink by default). P = P_min 10^(L/20) with
 * P_min = 2e-5 Pa (10-accelerometers §1.9). A commanded spectrum replaces the rig band: a named
 * shape (cmd_shape, cmd_slope: the exponent across the rig band) or band levels (cmd_nbands
 * octave / third-octave bands, cmd_band_fc_k, cmd_band_spl_k: their shape, the overall held at
 * cmd_spl); the microphone's octave bands follow it. The outputs f_lo, f_hi, slope are the
 * band as a power law: for band levels, the least-squares exponent of the bands' densities
 * between the outer band edges; the rig hands a DUT model the band levels themselves
 * (rigs/fmu/vibration.py band_psd), the power law only for a shape or no spectrum. Errors: A1 band error (one draw per run), A2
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

#define NB 24

/* the commanded band spectrum: band power fractions, PSD densities, edges; returns the count */
static int bands(Instance *m, double fc[NB], double frac[NB], double dens[NB], double *r2) {
    int n = (int)RV(cmd_nbands);
    if (n <= 0) return 0;
    if (n > NB) n = NB;
    const double *F = &RV(cmd_band_fc_1), *L = &RV(cmd_band_spl_1);
    double r = sqrt(RV(cmd_band_ratio) > 1.0 ? RV(cmd_band_ratio) : 2.0), tot = 0.0;
    for (int k = 0; k < n; k++) {
        fc[k] = F[k];
        frac[k] = pow(10.0, L[k] / 10.0);
        tot += frac[k];
    }
    for (int k = 0; k < n; k++) {
        frac[k] /= tot;
        dens[k] = frac[k] / (fc[k] * (r - 1.0 / r));
    }
    *r2 = r;
    return n;
}

/* power fraction of the band spectrum inside [a, b] (piecewise-constant PSD per band) */
static double band_share(int n, const double fc[NB], const double dens[NB], double r,
                         double a, double b) {
    double s = 0.0;
    for (int k = 0; k < n; k++) {
        double lo = fmax(a, fc[k] / r), hi = fmin(b, fc[k] * r);
        if (hi > lo) s += dens[k] * (hi - lo);
    }
    return s;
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
    double fc[NB], frac[NB], dens[NB], r = 1.0;
    int n = bands(m, fc, frac, dens, &r);
    double f_lo = RV(cmd_f_lo) > 0.0 ? RV(cmd_f_lo) : RV(par_f_lo);
    double f_hi = RV(cmd_f_hi) > 0.0 ? RV(cmd_f_hi) : RV(par_f_hi), slope = (RV(cmd_shape) != 0.0) ? RV(cmd_slope) : RV(par_slope);
    if (n > 0) {
        /* the DUT models take a power law across a band: the least-squares exponent of the
         * bands' PSD densities over log f, between the outer band edges */
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (int k = 0; k < n; k++) {
            double x = log(fc[k]), y = log(dens[k]);
            sx += x; sy += y; sxx += x * x; sxy += x * y;
        }
        double den = n * sxx - sx * sx;
        slope = n > 1 && den > 0.0 ? (n * sxy - sx * sy) / den : 0.0;
        f_lo = fc[0] / r;
        f_hi = fc[n - 1] * r;
    }
    RV(f_lo) = f_lo;
    RV(f_hi) = f_hi;
    RV(slope) = slope;
    const double oc[8] = {62.5, 125, 250, 500, 1000, 2000, 4000, 8000};  /* exact base-2 centres */
    double tot = pint(f_lo, f_hi, slope);
    double *band[8] = {&RV(band_spl_1), &RV(band_spl_2), &RV(band_spl_3), &RV(band_spl_4),
                       &RV(band_spl_5), &RV(band_spl_6), &RV(band_spl_7), &RV(band_spl_8)};
    for (int k = 0; k < 8; k++) {
        double a = oc[k] / sqrt(2.0), b = oc[k] * sqrt(2.0), fr;
        if (n > 0) fr = band_share(n, fc, dens, r, a, b);
        else {
            a = fmax(a, f_lo);
            b = fmin(b, f_hi);
            fr = tot > 0.0 ? pint(a, b, slope) / tot : 0.0;
        }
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
