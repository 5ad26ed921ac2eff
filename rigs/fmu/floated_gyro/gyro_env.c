/* Environmental drift terms of the floated gyro (see gyro_env.h).
 *
 * Vibration: f(t) = f0 + a(t) d, a = A sin(phi), phi = 2 pi f_v (t - t0) (dwell) or
 * 2 pi f_v (e^{k (t - t0)} - 1) / k (log sweep, held at vib_f_end when set). The quadratic drift averaged over a step
 * is exactly  w*(f0) + (grad w*(f0) . d) A <sin phi> + (d' Q d) A^2 <sin^2 phi>  (the rectified
 * anisoelastic drift); a random excitation (rms A) contributes its expectation (d' Q d) A^2.
 * Structural modes add a rate oscillation Im(A sum_k c_k H_k(f) e^{i phi}), c_k = g_k . d,
 * H_k = 1 / (1 - r^2 + i r / Q_k), r = f / f_k. The tracking-filter phasor (vib_re, vib_im) is
 * A (grad w* . d + sum_k c_k H_k(f)) at the step-end frequency (vib_f), plus the filter's own
 * output noise: white, vib_tf_sigma per component per sample at fs (drawn after every other draw
 * of the step, so vib_tf_sigma = 0 leaves the random stream as it was). */
#include <math.h>
#include "gyro_env.h"

/* the log sweep holds at vib_f_end (> 0) once it gets there, as the shaker's controller does */
static double sweep_end(Instance *m, double k) {
    double fe = RV(vib_f_end), f = RV(vib_freq);
    if (!(fe > 0.0) || !(f > 0.0) || (k > 0.0 ? fe <= f : fe >= f)) return INFINITY;
    return log(fe / f) / k;
}

static double phase(Instance *m, double t) {
    double tau = t - RV(vib_t0), f = RV(vib_freq), k = RV(vib_sweep_k);
    if (tau < 0.0) tau = 0.0;
    if (k == 0.0) return 2.0 * FMU_PI * f * tau;
    double te = sweep_end(m, k);
    if (tau <= te) return 2.0 * FMU_PI * f * expm1(k * tau) / k;
    return 2.0 * FMU_PI * (f * expm1(k * te) / k + RV(vib_f_end) * (tau - te));
}

static double freq_at(Instance *m, double t) {
    double tau = t - RV(vib_t0), k = RV(vib_sweep_k);
    if (tau < 0.0) tau = 0.0;
    if (k == 0.0) return RV(vib_freq);
    return tau <= sweep_end(m, k) ? RV(vib_freq) * exp(k * tau) : RV(vib_f_end);
}

int env_active(Instance *m, const EnvState *e) {
    (void)e;
    return RV(B_b_x) != 0.0 || RV(B_b_y) != 0.0 || RV(B_b_z) != 0.0 || IV(vib_kind) != 0
        || IV(ac_kind) != 0 || RV(dmg_dose) > 0.0;
}

/* sum_k c_k H_k(f) for the mode gains along d */
static void modes(Instance *m, const double d[3], double f, double *re, double *im) {
    const double fn[3] = {RV(res_fn_1), RV(res_fn_2), RV(res_fn_3)};
    const double q[3] = {RV(res_q_1), RV(res_q_2), RV(res_q_3)};
    const double g[3][3] = {{RV(res_gO_1), RV(res_gI_1), RV(res_gS_1)},
                            {RV(res_gO_2), RV(res_gI_2), RV(res_gS_2)},
                            {RV(res_gO_3), RV(res_gI_3), RV(res_gS_3)}};
    *re = *im = 0.0;
    for (int k = 0; k < 3; k++) {
        if (!(fn[k] > 0.0)) continue;
        double c = g[k][0] * d[0] + g[k][1] * d[1] + g[k][2] * d[2];
        double r = f / fn[k], a = 1.0 - r * r, b = q[k] > 0.0 ? r / q[k] : 0.0, den = a * a + b * b;
        *re += c * a / den;
        *im -= c * b / den;
    }
}

double env_drift(Instance *m, EnvState *e, Rng *rng, double t, double h, int advance) {
    const double fO = RV(f_x), fI = RV(f_y), fS = RV(f_z);
    double out = 0.0;
    /* magnetic: s . B_b + quad |B|^2 */
    double Bx = RV(B_b_x), By = RV(B_b_y), Bz = RV(B_b_z);
    out += RV(mag_s_O) * Bx + RV(mag_s_I) * By + RV(mag_s_S) * Bz
         + RV(mag_quad) * (Bx * Bx + By * By + Bz * Bz);
    /* acoustic: p^2 (c0 + c1 w_I) plus white noise sigma p^2 per sample */
    if (IV(ac_kind) != 0) {
        double p2 = RV(ac_p) * RV(ac_p);
        out += p2 * (RV(ac_c0) + RV(ac_c1) * RV(w_y));
        if (advance && h > 0.0 && RV(ac_sigma) > 0.0) {
            double sg = RV(ac_sigma) * p2;
            if (RV(fs) > 0.0) sg *= sqrt(1.0 / (RV(fs) * h));
            out += rng_gauss(rng, sg);
        }
    }
    /* passport shifts after the vibration dose */
    int damaged = RV(dmg_dose) > 0.0 && e->dose >= RV(dmg_dose);
    double dk[3] = {0.0, 0.0, 0.0};
    if (damaged) {
        dk[0] = RV(dmg_kO); dk[1] = RV(dmg_kI); dk[2] = RV(dmg_kS);
        out += RV(dmg_w0) + dk[0] * fO + dk[1] * fI + dk[2] * fS;
    }
    e->re = e->im = e->f = 0.0;
    int kind = IV(vib_kind);
    double A = RV(vib_amp);
    if ((kind == 1 || kind == 2) && A != 0.0 && t + h > RV(vib_t0)) {
        double d[3] = {RV(vib_dir_b_x), RV(vib_dir_b_y), RV(vib_dir_b_z)};
        double gO = RV(kO) + RV(kOS) * fS + RV(kIO) * fI + dk[0];
        double gI = RV(kI) + RV(kIO) * fO + 2.0 * RV(kII) * fI + RV(kIS) * fS + dk[1];
        double gS = RV(kS) + RV(kOS) * fO + 2.0 * RV(kSS) * fS + RV(kIS) * fI + dk[2];
        double lin = gO * d[0] + gI * d[1] + gS * d[2];
        double quad = RV(kOS) * d[0] * d[2] + RV(kSS) * d[2] * d[2] + RV(kIO) * d[1] * d[0]
                    + RV(kII) * d[1] * d[1] + RV(kIS) * d[1] * d[2];
        double ms;  /* mean square of a over the step */
        if (kind == 2) {
            ms = A * A;
            out += quad * ms;
        } else {
            double p1 = phase(m, t), p2 = phase(m, t + h), dp = p2 - p1;
            double ms_sin, m_re, m_im;  /* <sin^2>, <e^{i phi}> */
            if (h > 0.0 && dp > 1e-12) {
                m_re = (sin(p2) - sin(p1)) / dp;
                m_im = (cos(p1) - cos(p2)) / dp;
                ms_sin = 0.5 - (sin(2.0 * p2) - sin(2.0 * p1)) / (4.0 * dp);
            } else {
                m_re = 0.0; m_im = 0.0; ms_sin = 0.5;  /* an evaluation at a point in time */
            }
            double hr, hi;
            modes(m, d, freq_at(m, t + h), &hr, &hi);
            /* Im((lin + H) A <e^{i phi}>) */
            out += A * ((lin + hr) * m_im + hi * m_re) + quad * A * A * ms_sin;
            ms = 0.5 * A * A;
            e->re = A * (lin + hr);
            e->im = A * hi;
            e->f = freq_at(m, t + h);
            if (advance && h > 0.0 && RV(vib_tf_sigma) > 0.0) {
                double sg = RV(vib_tf_sigma);
                if (RV(fs) > 0.0) sg *= sqrt(1.0 / (RV(fs) * h));
                e->re += rng_gauss(rng, sg);
                e->im += rng_gauss(rng, sg);
            }
        }
        if (advance && h > 0.0) e->dose += ms * h;
    }
    return out;
}

void env_dose_only(Instance *m, EnvState *e, double t, double h) {
    int kind = IV(vib_kind);
    double A = RV(vib_amp);
    e->re = e->im = e->f = 0.0;
    if ((kind == 1 || kind == 2) && A != 0.0 && h > 0.0 && t + h > RV(vib_t0))
        e->dose += (kind == 2 ? A * A : 0.5 * A * A) * h;
}
