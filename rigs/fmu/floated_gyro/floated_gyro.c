/* Floated single-degree-of-freedom rate-integrating gyro (20-gyros §0.3, A.2).
 *
 * Case axes: x = O (output, float axis), y = I (input), z = S (spin). The drift of §0.3 in
 * specific force on case axes (no f_O^2 term):
 *   w* = w0 + kO fO + kI fI + kS fS + kOS fO fS + kSS fS^2 + kIO fI fO + kII fI^2 + kIS fI fS
 * plus drift noise from noise_terms.h: white N, bias instability B (a flicker bank flat over
 * [drift_B_tau_min, drift_B_tau_max], or with drift_B_tau_max not above 0 one Gauss-Markov
 * process peaking at drift_tau_B), rate random walk K and ramp R, each as the exact mean over
 * the step. The float equation
 *   I b'' + f_d b' + c b = H (w_I + w*) + k_TM i
 * is stepped exactly for inputs held over the step (zero-order hold).
 *
 * Modes (discrete input `mode`, switchable at any communication point):
 *   0 open_loop        the torquer current is the input i_cmd; the pickoff u_po = k_PO b
 *   1 torque_feedback  an internal rebalance loop nulls b: the current follows its steady value
 *                      -H (w_I + w*) / k_TM with the closed-loop time constant 1/(2 pi bw);
 *                      omega_ind = -k_TM i / H = w_I + w* (eq. 3.56)
 *   2 servo            the float as in open loop with i = 0; the table servo of the rig nulls
 *                      the pickoff. omega_float (every mode) is w_I + w* + drift noise, the rate
 *                      the float integrates: the rig's kinematic servo shortcut reads it.
 * Environmental inputs (magnetic field, acoustic pressure, vibration with rectification and
 * structural modes, a vibration dose with passport shifts) are in gyro_env.c; all default off.
 * power_on false (the gyro unpowered: no spin, no torquer loop): every output is 0, nothing is
 * drawn, the float rests; only the vibration dose accrues, so passport shifts due after it apply
 * once the gyro is powered again (its loop then starts locked, as at initialisation).
 * A doStep with h = 0 evaluates the outputs at the present inputs without advancing any state
 * or drawing noise (the slow noise states are included), which the servo shortcut uses. */
#include <math.h>
#include "fmu_common.h"
#include "noise_terms.h"
#include "gyro_env.h"

typedef struct {
    Rng rng;
    NoiseTerms drift;
    double beta, beta_dot, i;
    int off;              /* unpowered at the last evaluation */
    EnvState env;
} State;

size_t model_state_size(void) { return sizeof(State); }

static double drift_model(Instance *m) {
    const double fO = RV(f_x), fI = RV(f_y), fS = RV(f_z);
    return RV(w0) + RV(kO) * fO + RV(kI) * fI + RV(kS) * fS + RV(kOS) * fO * fS
         + RV(kSS) * fS * fS + RV(kIO) * fI * fO + RV(kII) * fI * fI + RV(kIS) * fI * fS;
}

/* the float over h with torque M held: exact for I > 0 (c = 0: rate lag; c > 0: 2nd order) */
static void float_step(State *s, double I, double fd, double c, double M, double h) {
    if (h <= 0.0) return;
    if (c > 0.0) {
        double x = M / c, e = s->beta - x, ed = s->beta_dot;
        if (I > 0.0) {
            double w = sqrt(c / I), xi = fd / (2.0 * sqrt(c * I));
            double a = xi * w, ce, se;
            if (fabs(xi - 1.0) < 1e-9) { double E = exp(-a * h); ce = E; se = E * h; }
            else if (xi < 1.0) {
                double wd = w * sqrt(1.0 - xi * xi), E = exp(-a * h);
                ce = E * cos(wd * h); se = E * sin(wd * h) / wd;
            } else {
                double wd = w * sqrt(xi * xi - 1.0);
                double e1 = exp((-a + wd) * h), e2 = exp((-a - wd) * h);
                ce = 0.5 * (e1 + e2); se = 0.5 * (e1 - e2) / wd;
            }
            double en = ce * e + se * (a * e + ed);
            ed = ce * ed + se * (-w * w * e - a * ed);
            e = en;
        } else {
            e *= exp(-h * c / fd);
            ed = -c / fd * e;
        }
        s->beta = x + e;
        s->beta_dot = ed;
        return;
    }
    double v_ss = M / fd;
    if (I > 0.0) {
        double tau = I / fd, E = exp(-h / tau);
        s->beta += v_ss * h + (s->beta_dot - v_ss) * tau * (1.0 - E);
        s->beta_dot = v_ss + (s->beta_dot - v_ss) * E;
    } else {
        s->beta += v_ss * h;
        s->beta_dot = v_ss;
    }
}

static void unpowered(Instance *m, double h, int advance) {
    State *s = (State *)m->s;
    if (advance) env_dose_only(m, &s->env, m->time, h);
    s->beta = s->beta_dot = s->i = 0.0;
    s->off = 1;
    RV(omega_float) = RV(i_tm) = RV(omega_ind) = RV(beta) = RV(u_po) = 0.0;
    RV(vib_re) = RV(vib_im) = RV(vib_f) = 0.0;
    RV(vib_dose) = s->env.dose;
}

static void evaluate(Instance *m, double h, int advance) {
    State *s = (State *)m->s;
    const double H = RV(H), kTM = RV(k_TM);
    if (!IV(power_on)) { unpowered(m, h, advance); return; }
    double n = advance ? nt_sample(&s->drift, &s->rng, h, m->time + h)
                       : nt_sample(&s->drift, &s->rng, 0.0, m->time);
    double rate = RV(w_y) + drift_model(m) + n;   /* what the float integrates */
    if (env_active(m, &s->env)) rate += env_drift(m, &s->env, &s->rng, m->time, h, advance);
    int mode = IV(mode) < 0 || IV(mode) > 2 ? 1 : IV(mode);
    if (s->off) {  /* powered again: the loop starts locked */
        s->off = 0;
        if (mode == 1) s->i = -H * rate / kTM;
    }
    double i_out = s->i;
    if (mode == 1) {
        double i_ss = -H * rate / kTM;
        if (advance && h > 0.0) {
            double tau = 1.0 / (2.0 * FMU_PI * RV(tf_bandwidth));
            s->i = i_ss + (s->i - i_ss) * exp(-h / tau);
            /* the float angle the rebalance loop holds: torque imbalance over the loop lag */
            s->beta = (H * rate + kTM * s->i) * tau / RV(f_d);
            s->beta_dot = 0.0;
        }
        i_out = s->i;
        if (advance && h > 0.0 && RV(i_sigma) > 0.0) {
            double sg = RV(i_sigma);
            if (RV(fs) > 0.0) sg *= sqrt(1.0 / (RV(fs) * h));
            i_out += rng_gauss(&s->rng, sg);
        }
    } else {
        double i_in = mode == 0 ? RV(i_cmd) : 0.0;
        if (advance) float_step(s, RV(I_float), RV(f_d), RV(c_spring), H * rate + kTM * i_in, h);
        s->i = i_in;
        i_out = i_in;
    }
    RV(omega_float) = rate;
    RV(i_tm) = i_out;
    RV(omega_ind) = -kTM * i_out / H;
    RV(beta) = s->beta;
    RV(u_po) = RV(k_PO) * s->beta;
    RV(vib_re) = s->env.re;
    RV(vib_im) = s->env.im;
    RV(vib_dose) = s->env.dose;
    RV(vib_f) = s->env.f;
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    if (!(RV(H) > 0.0) || !(RV(f_d) > 0.0) || RV(k_TM) == 0.0 || RV(I_float) < 0.0
        || RV(c_spring) < 0.0 || !(RV(tf_bandwidth) > 0.0)) {
        fmu_error(m, "floated_gyro: need H > 0, f_d > 0, k_TM != 0, I_float >= 0, "
                     "c_spring >= 0, tf_bandwidth > 0");
        return 1;
    }
    if (IV(mode) < 0 || IV(mode) > 2) {
        fmu_error(m, "floated_gyro: mode %d (0 open_loop, 1 torque_feedback, 2 servo)", IV(mode));
        return 1;
    }
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(rng_seed));
    /* no quantization term (Q = 0 draws nothing): with B, K, R zero the white drift noise and
     * the other draws keep the random stream of the older noise.h model bit for bit */
    const int bank = RV(drift_B_tau_max) > 0.0;
    nt_init(&s->drift, &s->rng, 0.0, RV(drift_N), RV(drift_B),
            bank ? RV(drift_B_tau_min) : RV(drift_tau_B), bank ? RV(drift_B_tau_max) : 0.0,
            RV(drift_K), RV(drift_R));
    s->beta = s->beta_dot = 0.0;
    s->i = 0.0;
    s->env.dose = s->env.re = s->env.im = s->env.f = 0.0;
    s->off = 0;
    if (IV(mode) == 1) {  /* start locked: the loop has settled before the run */
        double rate = RV(w_y) + drift_model(m);
        s->i = -RV(H) * rate / RV(k_TM);
    }
    evaluate(m, 0.0, 0);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    m->time = t;
    evaluate(m, h, 1);
    return 0;
}
