/* Single-axis optical gyro: fibre-optic (20-gyros A.5) or ring laser (A.6), by `gyro_type`.
 *
 * Input rate about the IA:  w_I = ia . w_b  (the rig's w_b includes Earth rate).
 * Rate seen by the optics:  w_eff = (1 + eps_S + sf_tc dT) [w_I (1 + asym/2 sgn w_I) + nl3 w_I^3
 *                                   + omega0 + bias_tc dT + n(t)]
 * n(t): angle random walk N, bias instability B (flicker bank over [allan_B_tau_min,
 *       allan_B_tau_max], or one Gauss-Markov process at allan_tau_B), rate random walk K, rate
 *       ramp R, each the exact step mean (noise_terms.h).
 *
 * FOG: the output angle is the integral of w_eff (Sagnac phase / h_nom), plus an independent
 *      uniform angle error of width sqrt(12) Q per sample (white quantisation noise, Allan Q).
 * RLG: the beat phase psi obeys the Adler equation
 *          dpsi/dt = 2 pi h [w_eff + dtheta_d/dt - Omega_L sin(psi + psi0)],  h = 4 S / (L lambda)
 *      solved in closed form over sub-steps of constant rate (exact when the dither is off);
 *      counts n_c = floor(k_c psi / 2 pi), output angle n_c / (k_c h) minus the nominal dither
 *      angle theta_A sin(2 pi f_d t) (dither stripping). Count quantisation is the physical Q,
 *      separate from N.
 * Outputs per communication step: the output angle increment `dtheta`, `omega_out` = dtheta / h,
 * and the raw RLG count increment `counts`. Beyond `rate_range` the rate word saturates (FOG)
 * or the fringe count is lost (RLG: no counts). */
#include <math.h>
#include "fmu_common.h"
#include "noise_terms.h"

#define C_LIGHT 299792458.0
#define TWO_PI (2.0 * FMU_PI)

typedef struct {
    Rng rng;
    NoiseTerms n;
    double theta;      /* FOG: true output angle (rad) */
    double q_prev;     /* FOG: angle error of the previous sample (white quantisation) */
    double out_prev;   /* output angle at the previous sample */
    double phi;        /* RLG: psi + psi0, unwrapped */
    double nc_prev;    /* RLG: counts at the previous sample */
    double h;          /* nominal Sagnac factor */
} State;

size_t model_state_size(void) { return sizeof(State); }

static double input_rate(Instance *m) {
    return RV(ia_x) * RV(w_x) + RV(ia_y) * RV(w_y) + RV(ia_z) * RV(w_z);
}

/* Rate seen by the optics, without noise. */
static double effective_rate(Instance *m, double wI) {
    double dT = RV(T) - RV(T_H);
    double sgn = wI > 0.0 ? 1.0 : (wI < 0.0 ? -1.0 : 0.0);
    double w = wI * (1.0 + 0.5 * RV(asym) * sgn) + RV(nl3) * wI * wI * wI;
    return (1.0 + RV(eps_S) + RV(sf_tc) * dT) * (w + RV(omega0) + RV(bias_tc) * dT);
}

/* Adler equation dphi/dt = k (a - b sin phi), |a| > b: closed form through the monotonic
 * phase map Theta(phi) = 2 atan((A tan(phi/2) - b) / w), dTheta/dt = k w, w = sqrt(A^2 - b^2). */
static double adler_rotating(double phi, double k, double a, double b, double dt) {
    double sgn = a > 0.0 ? 1.0 : -1.0, A = fabs(a), x = sgn * phi;
    double w = sqrt(A * A - b * b);
    double m0 = floor((x + FMU_PI) / TWO_PI), r0 = x - TWO_PI * m0;
    double T0 = 2.0 * atan((A * tan(0.5 * r0) - b) / w);
    double T1 = T0 + k * w * dt;
    double j = floor((T1 + FMU_PI) / TWO_PI), s = T1 - TWO_PI * j;
    double r1 = 2.0 * atan((w * tan(0.5 * s) + b) / A);
    return sgn * (TWO_PI * (m0 + j) + r1);
}

/* |a| <= b (inside the lock-in band): RK4 toward the stable point, linear decay near it. */
static double adler_locked(double phi, double k, double a, double b, double dt) {
    double s = asin(a / b), c = sqrt(fmax(b * b - a * a, 0.0));
    double hk = 0.05 / (k * b);
    double t = 0.0;
    while (t < dt) {
        double d = phi - s, wrap = TWO_PI * floor((d + FMU_PI) / TWO_PI);
        double delta = d - wrap;
        if (fabs(delta) < 1e-6 && c > 0.0) {  /* linearised: delta' = -k c delta */
            return s + wrap + delta * exp(-k * c * (dt - t));
        }
        double hh = fmin(hk, dt - t);
        double k1 = k * (a - b * sin(phi));
        double k2 = k * (a - b * sin(phi + 0.5 * hh * k1));
        double k3 = k * (a - b * sin(phi + 0.5 * hh * k2));
        double k4 = k * (a - b * sin(phi + hh * k3));
        phi += hh * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
        t += hh;
    }
    return phi;
}

static double adler(double phi, double k, double a, double b, double dt) {
    if (b <= 0.0) return phi + k * a * dt;
    if (fabs(a) > b) return adler_rotating(phi, k, a, b, dt);
    return adler_locked(phi, k, a, b, dt);
}

static double dither_angle(Instance *m, double t) {
    return IV(dither) ? RV(theta_A) * sin(TWO_PI * RV(f_d) * t) : 0.0;
}

static void step_fog(Instance *m, State *s, double t, double h, double w) {
    s->theta += w * h;
    double q = sqrt(12.0) * RV(allan_Q);
    double e = q > 0.0 ? q * (rng_uniform(&s->rng) - 0.5) : 0.0;
    double out = s->theta + e;
    double d = out - s->out_prev;
    double lim = RV(rate_range);
    if (lim > 0.0 && fabs(d) > lim * h) d = (d > 0.0 ? lim : -lim) * h;  /* word saturates */
    s->out_prev = out;
    RV(dtheta) = d;
    RV(omega_out) = h > 0.0 ? d / h : 0.0;
    RV(counts) = 0.0;
    (void)t;
}

static void step_rlg(Instance *m, State *s, double t, double h, double w, double wI) {
    double k = TWO_PI * s->h, b = RV(Omega_L);
    int nsub = 1;
    if (IV(dither) && RV(f_d) > 0.0) {
        int per = IV(n_sub) > 0 ? IV(n_sub) : 32;
        nsub = (int)ceil(h * RV(f_d) * per - 1e-9);
        if (nsub < 1) nsub = 1;
    }
    double dt = h / nsub, scale = 1.0 + RV(eps_S) + RV(sf_tc) * (RV(T) - RV(T_H));
    for (int i = 0; i < nsub; i++) {
        double t0 = t + i * dt, t1 = t0 + dt;
        double wd = (dither_angle(m, t1) - dither_angle(m, t0)) / dt;
        s->phi = adler(s->phi, k, w + scale * wd, b, dt);
    }
    double lim = RV(rate_range);
    double kc = IV(k_c) > 0 ? (double)IV(k_c) : 1.0;
    double nc = floor(kc * (s->phi - RV(psi0)) / TWO_PI);
    double dn = nc - s->nc_prev;
    s->nc_prev = nc;
    if (lim > 0.0 && fabs(wI) > lim) dn = 0.0;  /* fringe count lost */
    double out = nc / (kc * s->h) - dither_angle(m, t + h);
    double d = out - s->out_prev;
    if (lim > 0.0 && fabs(wI) > lim) d = 0.0;
    s->out_prev = out;
    RV(counts) = dn;
    RV(dtheta) = d;
    RV(omega_out) = h > 0.0 ? d / h : 0.0;
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(rng_seed));
    /* Q is the FOG's own angle error below (the RLG's is its count): none from noise_terms */
    int bank = RV(allan_B_tau_max) > 0.0;
    nt_init(&s->n, &s->rng, 0.0, RV(allan_N), RV(allan_B),
            bank ? RV(allan_B_tau_min) : RV(allan_tau_B), bank ? RV(allan_B_tau_max) : 0.0,
            RV(allan_K), RV(allan_R));
    if (IV(gyro_type) == 1) {
        if (!(RV(L_path) > 0.0 && RV(wavelength) > 0.0 && RV(S_area) > 0.0)) {
            fmu_error(m, "RLG needs positive S_area, L_path and wavelength");
            return 1;
        }
        s->h = 4.0 * RV(S_area) / (RV(L_path) * RV(wavelength));
        s->phi = RV(psi0);
        double kc = IV(k_c) > 0 ? (double)IV(k_c) : 1.0;
        s->nc_prev = floor(kc * (s->phi - RV(psi0)) / TWO_PI);
        s->out_prev = s->nc_prev / (kc * s->h) - dither_angle(m, 0.0);
    } else if (IV(gyro_type) == 0) {
        if (!(RV(wavelength) > 0.0)) {
            fmu_error(m, "FOG needs a positive wavelength");
            return 1;
        }
        s->h = TWO_PI * RV(L_fibre) * RV(D_coil) / (RV(wavelength) * C_LIGHT);
    } else {
        fmu_error(m, "gyro_type must be 0 (FOG) or 1 (RLG), got %d", IV(gyro_type));
        return 1;
    }
    RV(h_nom) = s->h;
    RV(omega_out) = 0.0;
    RV(dtheta) = 0.0;
    RV(counts) = 0.0;
    return 0;
}

int model_step(Instance *m, double t, double h) {
    State *s = (State *)m->s;
    m->time = t;
    if (h <= 0.0) return 0;
    double wI = input_rate(m);
    double scale = 1.0 + RV(eps_S) + RV(sf_tc) * (RV(T) - RV(T_H));
    double w = effective_rate(m, wI) + scale * nt_sample(&s->n, &s->rng, h, t + h);
    if (IV(gyro_type) == 1)
        step_rlg(m, s, t, h, w, wI);
    else
        step_fog(m, s, t, h, w);
    return 0;
}
