/* Five-term noise process for the inertest instrument FMUs (Allan terms Q, N, B, K, R).
 *
 * API (include "noise_terms.h"; it pulls in "rng.h"):
 *
 *   NoiseTerms nt;
 *   nt_init(&nt, &rng, Q, N, B, B_tau_min, B_tau_max, K, R);   once, in model_init
 *   double n = nt_sample(&nt, &rng, h, t_end);                  once per step [t_end - h, t_end]
 *   nt.white                                                    its N and Q part (an AC meter's)
 *
 * nt_sample returns the noise to add to the output *rate* (rad/s for a gyro, m/s^2 for an
 * accelerometer, or any output unit: the coefficients' units follow it) as the exact mean over
 * the step of the continuous-time processes, so the Allan variance of the sampled record at
 * tau = M h is, for every step length h and every M >= 1,
 *
 *   sigma_A^2(tau) = R^2 tau^2 / 2 + K^2 tau / 3 + (2 ln 2 / pi) B^2 + N^2 / tau + 3 Q^2 / tau^2
 *
 * (the B term within tau_min <= tau <= tau_max, flat to about 1 %). h <= 0 (the initialisation
 * evaluation) draws nothing and returns the current bias states plus R t.
 *
 * Terms, each off (drawing nothing) when its coefficient is 0, so a model whose coefficients
 * are all 0 consumes no random numbers and its other outputs stay bitwise unchanged:
 *   Q  quantization of the integrated output (angle / velocity), [unit * s]: the white-error
 *      model of the quantum q = sqrt(12) Q -- an independent U(-q/2, q/2) error e_k on the
 *      integrated output at each step end, so the step mean gets (e_k - e_{k-1}) / h.
 *   N  white rate noise (angle / velocity random walk), [unit * sqrt(s)]: step mean ~ N(0, N^2/h).
 *   B  bias instability (flicker, two-sided PSD B^2 / (2 pi f)), [unit]: a bank of first-order
 *      Gauss-Markov processes, two per decade of correlation time T_j from tau_min/100 to
 *      30 tau_max, each of variance B^2 ln(r) / pi (r = T_{j+1}/T_j), which makes the summed PSD
 *      B^2 / (2 pi f) between the bank's corner frequencies; the Allan curve of the bank is then
 *      flat at (2 ln 2 / pi) B^2 within [0.99, 1.00] for tau_min <= tau <= tau_max, rising like
 *      tau below tau_min and falling like 1/tau above the longest T_j. Each process is advanced
 *      by its exact discretisation, jointly with its exact integral over the step (a bivariate
 *      normal draw), so the step mean is exact whatever h.
 *      B_tau_max <= B_tau_min selects instead one Gauss-Markov process whose Allan deviation
 *      peaks at 0.6643 B at tau = B_tau_min (T_c = tau / 1.893, sigma = 1.0760 B; the simplest
 *      approximation of 10-accelerometers §1.10), which has no plateau.
 *   K  rate random walk, [unit / sqrt(s)]: Brownian bias b, b(t+h) = b(t) + K sqrt(h) nu, step
 *      mean drawn jointly (variance K^2 h / 3 about b(t), covariance K^2 h / 2 with the increment).
 *   R  rate ramp, [unit / s]: R t, step mean R (t_end - h / 2).
 *
 * Random numbers: all from the caller's Rng, in the fixed order N, B bank, K, Q within a step
 * (the bank's stationary start states and the first Q error in nt_init), so a model seeded from
 * its rng_seed is reproducible; give each channel its own NoiseTerms. */
#ifndef INERTEST_NOISE_TERMS_H
#define INERTEST_NOISE_TERMS_H

#include <math.h>
#include "rng.h"

#define NT_MAX_BANK 40   /* 20 decades of correlation time at two per decade */

typedef struct {
    double Q, N, B, K, R;
    int nb;                               /* processes in the bias-instability bank */
    double T[NT_MAX_BANK], var[NT_MAX_BANK], x[NT_MAX_BANK];
    double h_coef;                        /* step the cached coefficients are for */
    double phi[NT_MAX_BANK], gain_I[NT_MAX_BANK];   /* x' = phi x + a11 n1; I = gain_I x + .. */
    double a11[NT_MAX_BANK], a21[NT_MAX_BANK], a22[NT_MAX_BANK];
    double rw;                            /* K: random-walk bias at the last step end */
    double q_err;                         /* Q: error on the integrated output at the last end */
    double white;                         /* N and Q part of the last sample: zero mean, no
                                           * correlation beyond one step (B, K, R: the slow rest) */
} NoiseTerms;

/* 2u - 2(1 - e^-u) - (1 - e^-u)^2 = 2u^3/3 - u^4/2 + 7u^5/30 - ..., without cancellation */
static inline double nt_int_var(double u) {
    if (u < 1e-3) return u * u * u * (2.0 / 3.0 - u * (0.5 - u * 7.0 / 30.0));
    double e = -expm1(-u);
    return 2.0 * u - 2.0 * e - e * e;
}

static inline void nt_init(NoiseTerms *c, Rng *r, double Q, double N, double B,
                           double B_tau_min, double B_tau_max, double K, double R) {
    c->Q = Q; c->N = N; c->B = B; c->K = K; c->R = R;
    c->nb = 0; c->h_coef = -1.0; c->rw = 0.0; c->q_err = 0.0; c->white = 0.0;
    if (B != 0.0 && B_tau_min > 0.0) {
        if (B_tau_max <= B_tau_min) {
            c->nb = 1;
            c->T[0] = B_tau_min / 1.893;
            c->var[0] = (1.0760 * B) * (1.0760 * B);
        } else {
            double lo = log10(B_tau_min / 100.0), hi = log10(B_tau_max * 30.0);
            int n = (int)ceil(2.0 * (hi - lo)) + 1;
            if (n > NT_MAX_BANK) n = NT_MAX_BANK;
            double step = (hi - lo) / (n - 1);
            double v = B * B * step * log(10.0) / 3.14159265358979323846;
            c->nb = n;
            for (int j = 0; j < n; j++) { c->T[j] = pow(10.0, lo + j * step); c->var[j] = v; }
        }
        for (int j = 0; j < c->nb; j++) c->x[j] = rng_gauss(r, sqrt(c->var[j]));  /* stationary */
    }
    if (Q != 0.0) c->q_err = (rng_uniform(r) - 0.5) * sqrt(12.0) * Q;
}

static inline void nt_coefficients(NoiseTerms *c, double h) {
    for (int j = 0; j < c->nb; j++) {
        double T = c->T[j], u = h / T, s2 = c->var[j];
        double phi = exp(-u), e = -expm1(-u);
        double v1 = s2 * e * (2.0 - e);               /* var of x(t+h) given x(t) */
        double v2 = s2 * T * T * nt_int_var(u);       /* var of the integral over the step */
        double cv = s2 * T * e * e;                   /* their covariance */
        c->phi[j] = phi;
        c->gain_I[j] = T * e;
        c->a11[j] = sqrt(v1);
        c->a21[j] = v1 > 0.0 ? cv / c->a11[j] : 0.0;
        double rest = v2 - c->a21[j] * c->a21[j];
        c->a22[j] = rest > 0.0 ? sqrt(rest) : 0.0;
    }
    c->h_coef = h;
}

static inline double nt_sample(NoiseTerms *c, Rng *r, double h, double t_end) {
    double bank = 0.0;
    c->white = 0.0;
    if (h <= 0.0) {
        for (int j = 0; j < c->nb; j++) bank += c->x[j];
        return bank + c->rw + c->R * t_end;
    }
    double v = 0.0, w = 0.0;
    if (c->N != 0.0) v += w = rng_gauss(r, c->N / sqrt(h));
    if (c->nb > 0) {
        if (h != c->h_coef) nt_coefficients(c, h);
        for (int j = 0; j < c->nb; j++) {
            double n1 = rng_normal(r), n2 = rng_normal(r);
            double I = c->gain_I[j] * c->x[j] + c->a21[j] * n1 + c->a22[j] * n2;
            c->x[j] = c->phi[j] * c->x[j] + c->a11[j] * n1;
            bank += I;
        }
        v += bank / h;
    }
    if (c->K != 0.0) {
        double n1 = rng_normal(r), n2 = rng_normal(r), sh = c->K * sqrt(h);
        v += c->rw + sh * (0.5 * n1 + n2 / sqrt(12.0));
        c->rw += sh * n1;
    } else {
        v += c->rw;
    }
    if (c->Q != 0.0) {
        double e = (rng_uniform(r) - 0.5) * sqrt(12.0) * c->Q;
        double dq = (e - c->q_err) / h;
        v += dq;
        w += dq;
        c->q_err = e;
    }
    c->white = w;
    return v + c->R * (t_end - 0.5 * h);
}

#endif
