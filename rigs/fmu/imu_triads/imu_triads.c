/* IMU accelerometer and gyro triads, 30-imu.md §1.2-§1.6 and §1.8.
 *
 *   U_a = B_a(T) + K f + M q(f) + N s(f) + n_a
 *   U_w = B_w(T) + S w + Mg f + M2g q(f) + Mg2 s(f) + n_w
 *   q(f) = (fx fy, fy fz, fz fx),  s(f) = (fx^2, fy^2, fz^2),  B(T) = B + B_tc (T - T_H)
 *   n_a, n_w = white sigma per sample at fs + the five Allan terms of noise_terms.h per channel
 *   (accel_allan_Q/N/B/K/R, gyro_allan_Q/N/B/K/R, in output units; same coefficients on x, y, z)
 *
 * Outputs are the samples at the end of each communication step, with fresh noise. */
#include <math.h>
#include "fmu_common.h"
#include "noise_terms.h"

typedef struct {
    Rng rng;
    NoiseTerms na[3], nw[3];
} State;

size_t model_state_size(void) { return sizeof(State); }

#define MAT(m, prefix) const double m[3][3] = { \
    {RV(prefix##_11), RV(prefix##_12), RV(prefix##_13)}, \
    {RV(prefix##_21), RV(prefix##_22), RV(prefix##_23)}, \
    {RV(prefix##_31), RV(prefix##_32), RV(prefix##_33)}}

static void evaluate(Instance *m, double h, int with_noise) {
    State *s = (State *)m->s;
    MAT(K, K); MAT(M, M); MAT(N, N); MAT(S, S); MAT(Mg, Mg); MAT(M2g, M2g); MAT(Mg2, Mg2);
    const double f[3] = {RV(f_x), RV(f_y), RV(f_z)};
    const double w[3] = {RV(w_x), RV(w_y), RV(w_z)};
    const double q[3] = {f[0] * f[1], f[1] * f[2], f[2] * f[0]};
    const double sq[3] = {f[0] * f[0], f[1] * f[1], f[2] * f[2]};
    const double dT = RV(T) - RV(T_H);
    const double Ba[3] = {RV(B_a_1) + RV(B_a_tc_1) * dT, RV(B_a_2) + RV(B_a_tc_2) * dT,
                          RV(B_a_3) + RV(B_a_tc_3) * dT};
    const double Bw[3] = {RV(B_w_1) + RV(B_w_tc_1) * dT, RV(B_w_2) + RV(B_w_tc_2) * dT,
                          RV(B_w_3) + RV(B_w_tc_3) * dT};
    /* white sigma per sample at fs, rescaled to the step actually taken */
    double sa = RV(accel_sigma), sw = RV(gyro_sigma);
    if (RV(fs) > 0.0 && h > 0.0) {
        double k = sqrt(1.0 / (RV(fs) * h));
        sa *= k;
        sw *= k;
    }
    double ua[3], uw[3];
    for (int j = 0; j < 3; j++) {
        double a = Ba[j], g = Bw[j];
        for (int c = 0; c < 3; c++) {
            a += K[j][c] * f[c] + M[j][c] * q[c] + N[j][c] * sq[c];
            g += S[j][c] * w[c] + Mg[j][c] * f[c] + M2g[j][c] * q[c] + Mg2[j][c] * sq[c];
        }
        ua[j] = a;
        uw[j] = g;
    }
    if (with_noise) {
        for (int j = 0; j < 3; j++) {
            ua[j] += rng_gauss(&s->rng, sa) + nt_sample(&s->na[j], &s->rng, h, m->time + h);
            uw[j] += rng_gauss(&s->rng, sw) + nt_sample(&s->nw[j], &s->rng, h, m->time + h);
        }
    }
    RV(accel_x) = ua[0]; RV(accel_y) = ua[1]; RV(accel_z) = ua[2];
    RV(gyro_x) = uw[0]; RV(gyro_y) = uw[1]; RV(gyro_z) = uw[2];
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(rng_seed));
    for (int j = 0; j < 3; j++) {
        int ba = RV(accel_allan_B_tau_max) > 0.0, bw = RV(gyro_allan_B_tau_max) > 0.0;
        nt_init(&s->na[j], &s->rng, RV(accel_allan_Q), RV(accel_allan_N), RV(accel_allan_B),
                ba ? RV(accel_allan_B_tau_min) : RV(accel_allan_tau_B),
                ba ? RV(accel_allan_B_tau_max) : 0.0, RV(accel_allan_K), RV(accel_allan_R));
        nt_init(&s->nw[j], &s->rng, RV(gyro_allan_Q), RV(gyro_allan_N), RV(gyro_allan_B),
                bw ? RV(gyro_allan_B_tau_min) : RV(gyro_allan_tau_B),
                bw ? RV(gyro_allan_B_tau_max) : 0.0, RV(gyro_allan_K), RV(gyro_allan_R));
    }
    evaluate(m, 0.0, 0);  /* noise-free outputs at the start point */
    return 0;
}

int model_step(Instance *m, double t, double h) {
    m->time = t;
    evaluate(m, h, 1);
    return 0;
}
