/* Block (triad) of mechanical gyros, 20-gyros A.4: three single-degree-of-freedom gyros, each
 * with its own case axes e_O, e_I, e_S given in block axes, scale factor S_i, electrical null
 * u0_i and the drift coefficients of 20-gyros §0.3 (eq. 3.17, specific force):
 *
 *   U_i = u0_i + S_i (e_I . w + w*_i),   f_O = e_O . f, f_I = e_I . f, f_S = e_S . f,
 *   w*_i = w0 + kO f_O + kI f_I + kS f_S + kOS f_O f_S + kSS f_S^2 + kIO f_I f_O
 *        + kII f_I^2 + kIS f_I f_S.
 *
 * Each gyro is evaluated in its own case axes; the block matrices of eq. 3.120 (B_w, M_w, M_g,
 * M_2g, M_g2) are not used here: rigs/fmu/truth.py derives them from the same parameters by the
 * spec's rows rule, so a dry run compares the rule with this per-gyro physics.
 * Noise per output: white gyro_sigma per sample at fs plus the five Allan terms of
 * noise_terms.h (gyro_allan_*, output units, the same coefficients on the three gyros).
 * Outputs are the samples at the end of each communication step, with fresh noise. */
#include <math.h>
#include "fmu_common.h"
#include "noise_terms.h"

typedef struct {
    Rng rng;
    NoiseTerms n[3];
} State;

typedef struct {
    double eO[3], eI[3], eS[3];
    double S, u0, w0, kO, kI, kS, kOS, kSS, kIO, kII, kIS;
} Gyro;

size_t model_state_size(void) { return sizeof(State); }

#define AXIS(a, i) {RV(a##_##i##_1), RV(a##_##i##_2), RV(a##_##i##_3)}
#define GYRO(i) {AXIS(eO, i), AXIS(eI, i), AXIS(eS, i), RV(S_##i), RV(u0_##i), RV(w0_##i), \
    RV(kO_##i), RV(kI_##i), RV(kS_##i), RV(kOS_##i), RV(kSS_##i), RV(kIO_##i), RV(kII_##i), \
    RV(kIS_##i)}

static double dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* one gyro's output (no noise) for block-axis specific force f and rate w */
static double gyro_output(const Gyro *g, const double f[3], const double w[3]) {
    const double fO = dot(g->eO, f), fI = dot(g->eI, f), fS = dot(g->eS, f);
    const double drift = g->w0 + g->kO * fO + g->kI * fI + g->kS * fS + g->kOS * fO * fS
        + g->kSS * fS * fS + g->kIO * fI * fO + g->kII * fI * fI + g->kIS * fI * fS;
    return g->u0 + g->S * (dot(g->eI, w) + drift);
}

static void evaluate(Instance *m, double h, int with_noise) {
    State *s = (State *)m->s;
    const Gyro gy[3] = {GYRO(1), GYRO(2), GYRO(3)};
    const double f[3] = {RV(f_x), RV(f_y), RV(f_z)};
    const double w[3] = {RV(w_x), RV(w_y), RV(w_z)};
    double sw = RV(gyro_sigma);
    if (RV(fs) > 0.0 && h > 0.0)
        sw *= sqrt(1.0 / (RV(fs) * h));  /* white sigma per sample at fs, rescaled to the step */
    double u[3];
    for (int j = 0; j < 3; j++) {
        u[j] = gyro_output(&gy[j], f, w);
        if (with_noise)
            u[j] += rng_gauss(&s->rng, sw) + nt_sample(&s->n[j], &s->rng, h, m->time + h);
    }
    RV(gyro_x) = u[0]; RV(gyro_y) = u[1]; RV(gyro_z) = u[2];
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    const Gyro gy[3] = {GYRO(1), GYRO(2), GYRO(3)};
    for (int j = 0; j < 3; j++) {
        const double nO = dot(gy[j].eO, gy[j].eO), nI = dot(gy[j].eI, gy[j].eI),
                     nS = dot(gy[j].eS, gy[j].eS);
        if (fabs(nO - 1.0) > 1e-6 || fabs(nI - 1.0) > 1e-6 || fabs(nS - 1.0) > 1e-6) {
            fmu_error(m, "gyro %d: the axes e_O, e_I, e_S must be unit vectors (|e|^2 = %g, %g, %g)",
                      j + 1, nO, nI, nS);
            return 1;
        }
    }
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(rng_seed));
    const int bank = RV(gyro_allan_B_tau_max) > 0.0;
    for (int j = 0; j < 3; j++)
        nt_init(&s->n[j], &s->rng, RV(gyro_allan_Q), RV(gyro_allan_N), RV(gyro_allan_B),
                bank ? RV(gyro_allan_B_tau_min) : RV(gyro_allan_tau_B),
                bank ? RV(gyro_allan_B_tau_max) : 0.0, RV(gyro_allan_K), RV(gyro_allan_R));
    evaluate(m, 0.0, 0);  /* noise-free outputs at the start point */
    return 0;
}

int model_step(Instance *m, double t, double h) {
    m->time = t;
    evaluate(m, h, 1);
    return 0;
}
