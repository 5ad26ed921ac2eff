/* Rate gyro / generic single-axis rate sensor, 20-gyros.md A.1 (static characteristic).
 *
 * Chain per communication step [t, t+h] (inputs held over the step), in the order of A.1:
 *   1. omega_in = e_I . omega_b + m_g . f_b + n_r          e_I = norm(x + delta_y y + delta_z z)
 *   2. play operator:   w_h = min(max(w_h, omega_in - h), omega_in + h)
 *   3. dead zone d and threshold t_th:  phi(w_h)
 *   4. y = S(run) (1 + A/2 sgn phi) phi (1 + kappa_S dT) + c2 phi^2 + c3 phi^3 + c4 phi^4
 *   5. u = u0 + du0(run) + kappa_0 dT + y + n_u, clipped to the outputs at +-omega_max
 * dT = T_inst - T0 (T_inst: the case temperature through the lag tau_th). n_r holds the Allan
 * terms of the input rate: N, B (flicker bank over [allan_B_tau_min, allan_B_tau_max], or one
 * Gauss-Markov process at allan_tau_B), K and R from noise_terms.h, and Q as white errors of
 * the accumulated angle (drawn here, after the other terms, as before), n_u white
 * output noise (sigma_u per sample at fs). run_index selects a per-run draw of scale factor and
 * bias (sigma_S_run, sigma_u0_run), a pure function of (rng_seed, run_index). output_kind 2
 * counts pulses of the frequency difference (u = whole pulses over the step / h). */
#include <math.h>
#include "fmu_common.h"
#include "noise_terms.h"

typedef struct {
    Rng rng;
    NoiseTerms n;
    double w_h;         /* play-operator state */
    double T_inst;
    double q_err;       /* last white error of the accumulated angle (allan_Q) */
    double cycles;      /* output_kind 2: accumulated pulses, fractional part carried */
    int run;            /* run_index of the current per-run draw (-1: none yet) */
    double dS, du0;     /* per-run relative scale-factor and bias offsets */
} State;

size_t model_state_size(void) { return sizeof(State); }

static double input_rate(Instance *m) {
    double e[3] = {1.0, RV(delta_y), RV(delta_z)};
    const double nrm = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    return (e[0] * RV(omega_b_x) + e[1] * RV(omega_b_y) + e[2] * RV(omega_b_z)) / nrm
         + RV(m_g_x) * RV(f_b_x) + RV(m_g_y) * RV(f_b_y) + RV(m_g_z) * RV(f_b_z);
}

static double dead_zone(double w, double d, double t) {
    const double a = fabs(w);
    if (a <= d) return 0.0;
    if (t > d && a < t) return copysign((a - d) * t / (t - d), w);
    return w;
}

static double characteristic(Instance *m, const State *s, double phi, double dT) {
    const double S = RV(S0) * (1.0 + s->dS);
    const double sg = phi > 0.0 ? 1.0 : (phi < 0.0 ? -1.0 : 0.0);
    const double p2 = phi * phi;
    return S * (1.0 + 0.5 * RV(A) * sg) * phi * (1.0 + RV(kappa_S) * dT)
         + RV(c2) * p2 + RV(c3) * p2 * phi + RV(c4) * p2 * p2;
}

static void draw_run(Instance *m, State *s) {
    const int k = IV(run_index);
    if (k == s->run) return;
    s->run = k;
    Rng r;
    rng_seed(&r, ((uint64_t)(uint32_t)IV(rng_seed) << 32) ^ (uint64_t)(uint32_t)k ^ 0x5DEECE66DULL);
    s->dS = rng_gauss(&r, RV(sigma_S_run));
    s->du0 = rng_gauss(&r, RV(sigma_u0_run));
}

/* h = step length (0 at initialisation: no noise, the play operator starts at omega_in) */
static void evaluate(Instance *m, double h, double t_end) {
    State *s = (State *)m->s;
    draw_run(m, s);
    if (RV(tau_th) > 0.0 && h > 0.0)
        s->T_inst += (RV(T_case) - s->T_inst) * (1.0 - exp(-h / RV(tau_th)));
    else if (RV(tau_th) <= 0.0)
        s->T_inst = RV(T_case);
    RV(T_sensor) = s->T_inst;
    const double dT = s->T_inst - RV(T0);

    const double w_true = input_rate(m);
    double w = w_true;
    if (h > 0.0) {
        w += nt_sample(&s->n, &s->rng, h, t_end);
        if (RV(allan_Q) > 0.0) {
            const double e = (rng_uniform(&s->rng) - 0.5) * sqrt(12.0) * RV(allan_Q);
            w += (e - s->q_err) / h;
            s->q_err = e;
        }
        const double hw = RV(h);
        if (w - hw > s->w_h) s->w_h = w - hw;
        if (w + hw < s->w_h) s->w_h = w + hw;
    } else {
        s->w_h = w;
    }
    RV(omega_in) = w_true;

    double phi = dead_zone(s->w_h, RV(d), RV(t_th));
    const double base = RV(u0) + s->du0 + RV(kappa_0) * dT;
    double u = base + characteristic(m, s, phi, dT);
    double su = RV(sigma_u);
    if (RV(fs) > 0.0 && h > 0.0) su *= sqrt(1.0 / (RV(fs) * h));
    if (h > 0.0) u += rng_gauss(&s->rng, su);
    int sat = 0;
    const double wm = RV(omega_max);
    if (wm > 0.0) {
        double lo = base + characteristic(m, s, -wm, dT), hi = base + characteristic(m, s, wm, dT);
        if (lo > hi) { double x = lo; lo = hi; hi = x; }
        if (fabs(phi) > wm) sat = 1;
        if (u > hi) u = hi;
        if (u < lo) u = lo;
    }
    if (IV(output_kind) == 2 && h > 0.0) {
        /* frequency difference: whole pulses counted over the step, the fraction carried */
        const double c0 = floor(s->cycles);
        s->cycles += u * h;
        u = (floor(s->cycles) - c0) / h;
    }
    if (!IV(power_on)) { u = 0.0; sat = 0; }
    RV(u) = u;
    IV(saturated) = sat;
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    if (IV(output_kind) < 0 || IV(output_kind) > 3) {
        fmu_error(m, "output_kind must be 0 (voltage), 1 (current), 2 (frequency) or 3 (phase)");
        return 1;
    }
    if (RV(d) < 0.0 || RV(t_th) < 0.0 || RV(h) < 0.0 || RV(omega_max) < 0.0) {
        fmu_error(m, "d, t_th, h and omega_max must not be negative");
        return 1;
    }
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(rng_seed));
    /* Q stays this model's own angle error (no draw at initialisation): zero coefficients
     * and the white terms keep their random streams bit for bit */
    const int bank = RV(allan_B_tau_max) > 0.0;
    nt_init(&s->n, &s->rng, 0.0, RV(allan_N), RV(allan_B),
            bank ? RV(allan_B_tau_min) : RV(allan_tau_B), bank ? RV(allan_B_tau_max) : 0.0,
            RV(allan_K), RV(allan_R));
    s->T_inst = RV(T_case);
    s->run = -1;
    s->q_err = 0.0;
    s->cycles = 0.0;
    evaluate(m, 0.0, m->time);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    evaluate(m, h, t + h);
    return 0;
}
