/* Electrodynamic shaker with its closed-loop vibration controller (01-equipment §5).
 *
 * Plant (steady state at the drive frequency): m x'' + h x' + c x = Bl i, L i' + r i + Bl x' = U,
 *   X/U(jw) = Bl / ((c - m w^2 + j h w)(r + j w L) + j w Bl^2),  m = armature + fixture + payload.
 * Controller: the level is measured by the control accelerometer (sensitivity error V6) and the
 * drive amplitude is updated every par_n_cycles drive cycles, A <- A (A_t / A)^gamma, from a soft
 * start at half the target; the residual level error V1 is one draw per command. The drive is
 * held at the first limit it would exceed (voltage, current, force, stroke, velocity) and
 * sts_alarm is raised. Outputs are amplitudes; the time history at the DUT (sine, log sweep,
 * random lines, shock pulse, fixture resonance V5, transverse motion V3) is synthesised by the
 * instrument model from these outputs, sub-stepped inside its own doStep. */
#include <math.h>
#include <complex.h>
#include "fmu_common.h"
#include "rng.h"

typedef struct {
    Rng rng;
    int mode;
    double t0, err, cross_angle, cycles, t_cmd;
} State;

size_t model_state_size(void) { return sizeof(State); }

static double freq_now(Instance *m, double t) {
    double f = RV(cmd_freq);
    if (IV(cmd_mode) == 2 && RV(cmd_sweep_k) != 0.0) {
        f = RV(cmd_freq) * exp(RV(cmd_sweep_k) * fmax(t - RV(cmd_t0), 0.0));
        if (RV(cmd_f_end) > 0.0)
            f = RV(cmd_sweep_k) > 0.0 ? fmin(f, RV(cmd_f_end)) : fmax(f, RV(cmd_f_end));
    }
    return f;
}

static void evaluate(Instance *m, double h, double t) {
    State *s = (State *)m->s;
    int mode = IV(cmd_mode);
    if (mode != s->mode || RV(cmd_t0) != s->t0) {
        s->mode = mode;
        s->t0 = RV(cmd_t0);
        s->err = rng_gauss(&s->rng, RV(par_level_sigma));
        s->cycles = 0.0;
    }
    double gain = 1.0 + RV(par_ctrl_sens_error);
    double A = 0.0, f = 0.0, U = 0.0, i = 0.0, x = 0.0, v = 0.0;
    int reached = 0, alarm = 0;
    if (mode >= 1 && mode <= 4 && RV(cmd_level) > 0.0 && t >= RV(cmd_t0)) {
        f = (mode == 1 || mode == 2) ? freq_now(m, t) : 0.0;
        double target = RV(cmd_level) * (1.0 + s->err) / gain;
        if (mode == 1 || mode == 2) {
            s->cycles += h * f;
            double n_up = floor(s->cycles / fmax(RV(par_n_cycles), 1.0));
            A = target * exp(pow(1.0 - RV(par_gamma), n_up) * log(0.5));
        } else {
            A = target;  /* random rms / shock peak: the pulse or the equalised spectrum */
        }
        double mass = RV(par_m_armature) + RV(par_m_fixture) + RV(par_m_payload);
        if (f > 0.0) {
            double w = 2.0 * FMU_PI * f;
            double complex XU = RV(par_Bl) / ((RV(par_c) - mass * w * w + I * RV(par_h) * w)
                                              * (RV(par_r) + I * w * RV(par_L))
                                              + I * w * RV(par_Bl) * RV(par_Bl));
            double G = w * w * cabs(XU);  /* table acceleration per drive volt */
            double Ze = cabs(RV(par_r) + I * w * RV(par_L));
            double ipu = cabs(1.0 - RV(par_Bl) * I * w * XU) / Ze;  /* coil current per volt */
            double lim = INFINITY;
            if (RV(par_U_max) > 0.0) lim = fmin(lim, RV(par_U_max) * G);
            if (RV(par_I_max) > 0.0 && ipu > 0.0) lim = fmin(lim, RV(par_I_max) / ipu * G);
            if (RV(par_F_max) > 0.0) lim = fmin(lim, RV(par_F_max) / mass);
            if (RV(par_x_max) > 0.0) lim = fmin(lim, RV(par_x_max) * w * w);
            if (RV(par_v_max) > 0.0) lim = fmin(lim, RV(par_v_max) * w);
            if (A > lim) { A = lim; alarm = 1; }
            U = A / G;
            i = U * ipu;
            x = A / (w * w);
            v = A / w;
        } else if (RV(par_F_max) > 0.0 && A * mass > RV(par_F_max)) {
            A = RV(par_F_max) / mass;
            alarm = 1;
        }
        reached = !alarm && fabs(A / target - 1.0) < 0.01;
        RV(force_pk) = mass * A;
    } else {
        RV(force_pk) = 0.0;
    }
    RV(true_a) = A;
    RV(meas_a) = gain * A;
    RV(cur_freq) = f;
    RV(drive_U) = U;
    RV(coil_i) = i;
    RV(disp_pk) = x;
    RV(vel_pk) = v;
    RV(cross_1) = RV(par_cross_ratio) * cos(s->cross_angle);
    RV(cross_2) = RV(par_cross_ratio) * sin(s->cross_angle);
    RV(ctrl_gain) = gain;
    IV(sts_level_reached) = reached;
    IV(sts_alarm) = alarm;
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(par_rng_seed));
    s->cross_angle = RV(par_cross_angle) >= 0.0 ? RV(par_cross_angle)
                                                 : 2.0 * FMU_PI * rng_uniform(&s->rng);
    s->mode = -1;
    evaluate(m, 0.0, m->time);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    evaluate(m, h, t + h);
    return 0;
}
