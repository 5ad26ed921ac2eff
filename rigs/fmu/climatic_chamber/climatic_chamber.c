/* Climatic (thermal) chamber, 01-equipment.md §11: three-node lumped thermal network
 *   C_a T_a' = P_h - P_c - G_aw (T_a - T_w) - G_ao (T_a - T_d)
 *   C_w T_w' = G_aw (T_a - T_w) - G_we (T_w - T_env)
 *   C_d T_d' = G_ao (T_a - T_d) + P_out
 * Controller: ramp-limited setpoint T_set -> target; PI law on the air temperature plus a
 * model-based feed-forward of the ramp and the losses; heater power P_h = P_h,max * duty (PWM
 * averaged over its period). Stage selection (textbook): T_set < T_stage_low -> cascade
 * refrigeration at constant capacity plus heater; T_stage_low..T_stage_high -> single-stage
 * compressor on/off with hysteresis on T_air plus heater; above -> heater only.
 * Integrated with Heun substeps of at most par_dt_internal and a quarter of the fastest time
 * constant, so any communication step (1 s ... 60 s and more) is stable. */
#include <math.h>
#include "fmu_common.h"
#include "rng.h"

typedef struct {
    Rng rng;
    double Ta, Tw, Td, Tset, target, integ, Ph, Pc, duty;
    double ramp_t0, ramp_T0, ramp_r;   /* active ramp: T_set(t) = T0 +- r (t - t0), clipped */
    int comp_on, stage;
} State;

size_t model_state_size(void) { return sizeof(State); }

static double G_ao(Instance *m) {
    return RV(par_tau_out) > 0.0 ? RV(par_C_out) / RV(par_tau_out) : RV(par_G_ao);
}

static void derivs(Instance *m, const double T[3], double P_net, double dT[3]) {
    double gao = G_ao(m);
    double qaw = RV(par_G_aw) * (T[0] - T[1]), qao = gao * (T[0] - T[2]);
    dT[0] = (P_net - qaw - qao) / RV(par_C_air);
    dT[1] = (qaw - RV(par_G_we) * (T[1] - RV(par_T_env))) / RV(par_C_wall);
    dT[2] = (qao + RV(par_P_out)) / RV(par_C_out);
}

static int stage_of(Instance *m, double Tset) {
    if (Tset < RV(par_T_stage_low)) return 2;
    if (Tset <= RV(par_T_stage_high)) return 1;
    return 0;
}

/* controller for one substep: sets s->Ph, s->Pc, s->duty, s->stage, s->comp_on */
static void control(Instance *m, State *s, double rate_set, double dt) {
    double e = s->Tset - s->Ta;
    double ff = 0.0;
    if (IV(par_ff))
        ff = RV(par_C_air) * rate_set + RV(par_G_aw) * (s->Tset - s->Tw) + G_ao(m) * (s->Tset - s->Td);
    double want = ff + RV(par_Kp) * e + s->integ;
    double Phmax = RV(par_P_heat_max), Ph, Pc;
    s->stage = stage_of(m, s->Tset);
    if (IV(par_stage_logic)) {
        if (s->stage == 2) {
            s->comp_on = 1;
            Pc = RV(par_Q_cool_cascade) * (IV(par_cascade_half) ? 0.5 : 1.0);
        } else if (s->stage == 1) {
            if (s->Ta > s->Tset + RV(par_hyst)) s->comp_on = 1;
            else if (s->Ta < s->Tset - RV(par_hyst)) s->comp_on = 0;
            Pc = s->comp_on ? RV(par_Q_cool_single) : 0.0;
        } else {
            s->comp_on = 0;
            Pc = 0.0;
        }
        Ph = fmin(Phmax, fmax(0.0, want + Pc));
    } else {
        Ph = fmin(Phmax, fmax(0.0, want));
        Pc = fmin(RV(par_Q_cool_cascade), fmax(0.0, -want));
        s->comp_on = Pc > 0.0;
    }
    double got = Ph - Pc, short_by = want - got;
    /* conditional integration (anti-windup) */
    int blocked = fabs(short_by) > 1e-9 * (1.0 + fabs(want)) && short_by * e > 0.0;
    if (RV(par_Ti) > 0.0 && !blocked) s->integ += RV(par_Kp) / RV(par_Ti) * e * dt;
    s->Ph = Ph;
    s->Pc = Pc;
    s->duty = Phmax > 0.0 ? Ph / Phmax : 0.0;
}

static void outputs(Instance *m, State *s, int with_noise) {
    double sg = with_noise ? RV(par_sensor_noise) : 0.0;
    RV(true_T_air) = s->Ta;
    RV(true_T_wall) = s->Tw;
    RV(true_T_out) = s->Td + RV(par_T_out_offset);
    RV(meas_T_air) = s->Ta + RV(par_air_sensor_offset) + rng_gauss(&s->rng, sg);
    RV(meas_T_out) = s->Td + RV(par_T_out_offset) + RV(par_out_sensor_offset) + rng_gauss(&s->rng, sg);
    RV(meas_T_set) = s->Tset;
    RV(true_P_heat) = s->Ph;
    RV(true_P_cool) = s->Pc;
    RV(sts_heater_duty) = s->duty;
    IV(sts_ramp_done) = s->Tset == s->target;
    IV(sts_compressor_on) = s->comp_on;
    IV(sts_stage) = s->stage;
}

static double ramp_rate(Instance *m) {
    double rmax = RV(par_ramp_max), r = RV(cmd_ramp) > 0.0 ? RV(cmd_ramp) : rmax;
    return rmax > 0.0 ? fmin(r, rmax) : r;
}

/* a new target or ramp rate restarts the ramp from the active setpoint */
static void read_target(Instance *m, State *s, double t) {
    double target = RV(cmd_T_set) > 0.0 ? RV(cmd_T_set) : s->Tset, r = ramp_rate(m);
    if (target != s->target || r != s->ramp_r) {
        s->target = target;
        s->ramp_r = r;
        s->ramp_t0 = t;
        s->ramp_T0 = s->Tset;
    }
}

static double setpoint_at(const State *s, double t) {
    if (!(s->ramp_r > 0.0)) return s->target;
    double gap = s->target - s->ramp_T0, run = s->ramp_r * (t - s->ramp_t0);
    return run >= fabs(gap) ? s->target : s->ramp_T0 + copysign(run, gap);
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    if (!(RV(par_C_air) > 0.0 && RV(par_C_wall) > 0.0 && RV(par_C_out) > 0.0)) {
        fmu_error(m, "par_C_air, par_C_wall and par_C_out must be > 0");
        return -1;
    }
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(par_rng_seed));
    double Te = RV(par_T_env);
    s->Ta = RV(par_T_air0) > 0.0 ? RV(par_T_air0) : Te;
    s->Tw = RV(par_T_wall0) > 0.0 ? RV(par_T_wall0) : Te;
    s->Td = RV(par_T_out0) > 0.0 ? RV(par_T_out0) : Te;
    s->Tset = s->Ta;
    s->integ = 0.0;
    s->comp_on = 0;
    s->target = -1.0;
    read_target(m, s, m->time);
    control(m, s, 0.0, 0.0);
    outputs(m, s, 0);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    State *s = (State *)m->s;
    read_target(m, s, t);
    /* substep: a quarter of the fastest time constant, at most par_dt_internal */
    double Ca = RV(par_C_air), gao = G_ao(m);
    double tau = Ca / (fabs(RV(par_Kp)) + RV(par_G_aw) + gao);
    tau = fmin(tau, RV(par_C_wall) / (RV(par_G_aw) + RV(par_G_we)));
    if (gao > 0.0) tau = fmin(tau, RV(par_C_out) / gao);
    double dt_max = fmin(RV(par_dt_internal) > 0.0 ? RV(par_dt_internal) : 0.1, 0.25 * tau);
    int n = (int)ceil(h / dt_max - 1e-9);
    if (n < 1) n = 1;
    double dt = h / n;
    for (int i = 0; i < n; i++) {
        /* ramp generator */
        double before = s->Tset;
        s->Tset = setpoint_at(s, t + (i + 1) * dt);
        double rate_set = (s->Tset - before) / dt;
        control(m, s, rate_set, dt);
        /* Heun step with the control held over the substep */
        double T0[3] = {s->Ta, s->Tw, s->Td}, k1[3], k2[3], T1[3];
        double P = s->Ph - s->Pc;
        derivs(m, T0, P, k1);
        for (int j = 0; j < 3; j++) T1[j] = T0[j] + dt * k1[j];
        derivs(m, T1, P, k2);
        s->Ta = T0[0] + 0.5 * dt * (k1[0] + k2[0]);
        s->Tw = T0[1] + 0.5 * dt * (k1[1] + k2[1]);
        s->Td = T0[2] + 0.5 * dt * (k1[2] + k2[2]);
    }
    outputs(m, s, 1);
    return 0;
}
