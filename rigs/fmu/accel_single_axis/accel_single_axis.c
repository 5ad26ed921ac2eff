/* Single-axis accelerometer, 10-accelerometers.md Part 1 (interface §1.12).
 *
 * Chain per communication step [t, t+h] (inputs held over the step):
 *   f_pm = f_ref + w_dot x rho + w x (w x rho) + a_extra                     (§1.2)
 *   a_i, a_p, a_o on the nominal axes; a_ie = e_i . f_pm on the exact real IA  (§1.3)
 *   d = a_ie + K2 a_i^2 + K3 a_i^3 + K4 a_i^4 + K_ip a_i a_p + K_io a_i a_o
 *       + K_po a_p a_o + K_pp a_p^2 + K_oo a_o^2 + ang_acc_sens w_dot_o + anisoinertia w_i w_p  (§1.6)
 *   q = H(s) d, exact ZOH (§1.7), or q = d with dyn_model = 0
 *   n = the five Allan terms of noise_terms.h: white(allan_N), flicker(allan_B),
 *       random walk(allan_K), ramp(allan_R), white-error quantisation(allan_Q)      (§1.10)
 *   u = u0_eff + k1_eff (q + n), range clip, rails, ADC quantisation               (§1.11)
 * with u0_eff = k1 (K0 + turn-on + s_B.B + s_BB |B|^2) + bias(dT) + s_u0 (Vs - Vnom) and
 * k1_eff = k1 (1 + sf_rel(dT) + s_k (Vs - Vnom) + r_B.B), dT = T_inst - T_H (§1.8, §1.9). */
#include <math.h>
#include "fmu_common.h"
#include "noise_terms.h"
#include "dyn2.h"
#include "accel_vibration.h"

typedef struct {
    Rng rng;
    NoiseTerms n;
    Dyn2 filt[4];     /* d (nl before), or a_ie, a_i, a_p, a_o (nl after) */
    double x[4];      /* filter inputs of the previous step */
    double T_inst;
    double turn_on;
    int powered;
    int damaged;
    double v_int, v_err;   /* delta_v_pulses: integrated velocity and its last white error */
    VibState vib;          /* shaker and acoustic inputs (accel_vibration.c) */
} State;

size_t model_state_size(void) { return sizeof(State); }

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross3(const double a[3], const double b[3], double o[3]) {
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double dfun(Instance *m, double aie, double ai, double ap, double ao) {
    return aie + RV(K2) * ai * ai + RV(K3) * ai * ai * ai + RV(K4) * ai * ai * ai * ai
         + RV(K_ip) * ai * ap + RV(K_io) * ai * ao + RV(K_po) * ap * ao
         + RV(K_pp) * ap * ap + RV(K_oo) * ao * ao;
}

/* filter inputs x[0..3] from the current input values; returns the dynamic extras */
static double inputs(Instance *m, double x[4], double *ai_out) {
    const double ni[3] = {RV(ia_b_x), RV(ia_b_y), RV(ia_b_z)};
    const double np[3] = {RV(pa_b_x), RV(pa_b_y), RV(pa_b_z)};
    const double no[3] = {RV(oa_b_x), RV(oa_b_y), RV(oa_b_z)};
    const double rho[3] = {RV(lever_arm_b_x), RV(lever_arm_b_y), RV(lever_arm_b_z)};
    const double w[3] = {RV(omega_b_x), RV(omega_b_y), RV(omega_b_z)};
    const double wd[3] = {RV(omega_dot_b_x), RV(omega_dot_b_y), RV(omega_dot_b_z)};
    double f[3] = {RV(f_ref_b_x) + RV(a_extra_b_x), RV(f_ref_b_y) + RV(a_extra_b_y),
                   RV(f_ref_b_z) + RV(a_extra_b_z)};
    double t1[3], t2[3], t3[3];
    cross3(wd, rho, t1);
    cross3(w, rho, t2);
    cross3(w, t2, t3);
    for (int k = 0; k < 3; k++) f[k] += t1[k] + t3[k];
    const double so = sin(RV(delta_o)), co = cos(RV(delta_o));
    const double sp = sin(RV(delta_p)), cp = cos(RV(delta_p));
    double ei[3];
    for (int k = 0; k < 3; k++) ei[k] = cp * co * ni[k] + cp * so * np[k] - sp * no[k];
    x[0] = dot3(ei, f);
    x[1] = dot3(ni, f);
    x[2] = dot3(np, f);
    x[3] = dot3(no, f);
    *ai_out = x[1];
    return RV(ang_acc_sens) * dot3(no, wd) + RV(anisoinertia) * dot3(ni, w) * dot3(np, w);
}

/* shaker / acoustic excitation over the step (accel_vibration.c): adds its part to *q; a
 * vibration peak above damage_level damages the part like a static over-range */
static int shaker_acoustic(Instance *m, State *s, const double x[4], double h, double t_end,
                           double *q) {
    double y[4];
    for (int k = 0; k < 4; k++) y[k] = s->x[k] + s->filt[k].e;
    if (!(IV(dyn_model) != 0 && RV(f0) > 0.0)) for (int k = 0; k < 4; k++) y[k] = x[k];
    if (!vib_step(&s->vib, m, dfun, x, y, h, t_end)) return 0;
    *q += s->vib.q_end;
    if (RV(damage_level) > 0.0 && s->vib.peak_ai > RV(damage_level)) s->damaged = 1;
    return 1;
}

static double poly_tc(double dT, double c1, double c2, double c3, double below, double above) {
    return c1 * dT + c2 * dT * dT + c3 * dT * dT * dT + (dT < 0.0 ? below : above) * dT;
}

/* h = step length (0 at initialisation: no new noise, no dynamics advance) */
static void evaluate(Instance *m, double h, double t_end) {
    State *s = (State *)m->s;
    int on = IV(power_on) != 0;
    if (on && !s->powered) s->turn_on = rng_gauss(&s->rng, RV(sigma_on));
    s->powered = on;

    /* thermal lag and on-board temperature sensor */
    if (RV(tau_th) > 0.0 && h > 0.0)
        s->T_inst += (RV(T_case) - s->T_inst) * (1.0 - exp(-h / RV(tau_th)));
    else if (RV(tau_th) <= 0.0)
        s->T_inst = RV(T_case);
    RV(T_sensor) = s->T_inst + (h > 0.0 ? rng_gauss(&s->rng, RV(T_sensor_noise)) : 0.0);

    double x[4], ai;
    double extra = inputs(m, x, &ai);
    if (RV(damage_level) > 0.0 && fabs(ai) > RV(damage_level)) s->damaged = 1;

    double n = nt_sample(&s->n, &s->rng, h, t_end);
    int dyn = IV(dyn_model) != 0 && RV(f0) > 0.0;
    int nl_after = IV(nl_placement) == 1;
    int n_before = IV(noise_placement) == 1;
    double w0 = 2.0 * FMU_PI * RV(f0), q, q_mean;
    if (!nl_after) {
        double dval = dfun(m, x[0], x[1], x[2], x[3]) + extra + (n_before ? n : 0.0);
        if (dyn) {
            dyn2_retarget(&s->filt[0], s->x[0], dval);
            Dyn2 before = s->filt[0];
            dyn2_step(&s->filt[0], w0, RV(xi), h);
            q_mean = vib_static_mean(before, s->filt[0], dval, w0, RV(xi), h, 1);
            s->x[0] = dval;
            q = dval + s->filt[0].e;
        } else {
            q = dval;
            q_mean = dval;
        }
    } else {
        double y[4];
        for (int k = 0; k < 4; k++) {
            if (dyn) {
                dyn2_retarget(&s->filt[k], s->x[k], x[k]);
                dyn2_step(&s->filt[k], w0, RV(xi), h);
                s->x[k] = x[k];
                y[k] = x[k] + s->filt[k].e;
            } else {
                y[k] = x[k];
            }
        }
        q = dfun(m, y[0], y[1], y[2], y[3]) + extra + (n_before ? n : 0.0);
        q_mean = q;
    }
    int vib_on = shaker_acoustic(m, s, x, h, t_end, &q);
    RV(q_ind) = q;

    double y = n_before ? q : q + n;
    int sat = 0;
    if (RV(range) > 0.0 && fabs(y) > RV(range)) { y = copysign(RV(range), y); sat = 1; }
    if (vib_on && RV(range) > 0.0 && fabs(y) + s->vib.peak_q > RV(range)) sat = 1;

    const double dT = s->T_inst - RV(T_H);
    const double B[3] = {RV(B_b_x), RV(B_b_y), RV(B_b_z)};
    const double sB[3] = {RV(mag_sens_bias_x), RV(mag_sens_bias_y), RV(mag_sens_bias_z)};
    const double rB[3] = {RV(mag_sens_sf_x), RV(mag_sens_sf_y), RV(mag_sens_sf_z)};
    double K0 = RV(K0) + s->turn_on + (s->damaged ? RV(damage_shift_bias) : 0.0)
              + dot3(sB, B) + RV(mag_sens_bias_quad) * dot3(B, B);
    double k1 = RV(k1);
    double u0 = k1 * K0 + poly_tc(dT, RV(bias_tempco), RV(bias_tempco_2), RV(bias_tempco_3),
                                  RV(bias_tempco_below), RV(bias_tempco_above));
    double rel = 1.0 + poly_tc(dT, RV(scale_factor_tempco_rel), RV(scale_factor_tempco_rel_2),
                               RV(scale_factor_tempco_rel_3), RV(scale_factor_tempco_rel_below),
                               RV(scale_factor_tempco_rel_above))
               + dot3(rB, B) + (s->damaged ? RV(damage_shift_sf_rel) : 0.0);
    double Vs = RV(V_supply) > 0.0 ? RV(V_supply) : RV(V_nom);
    if (IV(ratiometric)) {
        double r = RV(V_nom) > 0.0 ? Vs / RV(V_nom) : 1.0;
        u0 *= r;
        rel *= r;
    } else {
        u0 += RV(supply_sens_bias) * (Vs - RV(V_nom));
        rel += RV(supply_sens_sf_rel) * (Vs - RV(V_nom));
    }
    double u = u0 + k1 * rel * y;
    vib_outputs(&s->vib, m, u0, k1 * rel, q_mean, n_before ? 0.0 : n, h > 0.0 ? s->n.white : 0.0,
                h, t_end, on);
    if (RV(u_max) > RV(u_min)) {
        if (u > RV(u_max)) { u = RV(u_max); sat = 1; }
        if (u < RV(u_min)) { u = RV(u_min); sat = 1; }
    }
    if (IV(output_kind) == 3) {
        /* delta-v pulses over the step: integrated velocity with white quantisation (§1.10) */
        double qv = sqrt(12.0) * RV(allan_Q);
        double dv = u * h;
        s->v_int += dv;
        if (qv > 0.0) {
            double err = h > 0.0 ? (rng_uniform(&s->rng) - 0.5) * qv : s->v_err;
            u = (dv + err - s->v_err) / qv;
            s->v_err = err;
        } else {
            u = dv;
        }
    } else if (RV(adc_lsb) > 0.0) {
        u = RV(adc_lsb) * nearbyint(u / RV(adc_lsb));
    }
    if (!on) { u = 0.0; sat = 0; }
    RV(u) = u;
    IV(saturated) = sat;
}

/* the five noise terms; allan_Q acts here only for analog outputs (delta_v_pulses quantises
 * the pulses themselves, below) */
static void noise_terms_init(Instance *m, State *s) {
    double Q = IV(output_kind) == 3 ? 0.0 : RV(allan_Q);
    int bank = RV(allan_B_tau_max) > 0.0;
    nt_init(&s->n, &s->rng, Q, RV(allan_N), RV(allan_B),
            bank ? RV(allan_B_tau_min) : RV(allan_tau_B), bank ? RV(allan_B_tau_max) : 0.0,
            RV(allan_K), RV(allan_R));
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(rng_seed));
    noise_terms_init(m, s);
    s->T_inst = RV(T_case);
    s->powered = 0;
    vib_init(&s->vib, m);
    /* filters start in steady state at the initial inputs */
    double x[4], ai;
    double extra = inputs(m, x, &ai);
    for (int k = 0; k < 4; k++) { s->filt[k].e = 0.0; s->filt[k].ed = 0.0; s->x[k] = x[k]; }
    s->x[0] = IV(nl_placement) == 1 ? x[0] : dfun(m, x[0], x[1], x[2], x[3]) + extra;
    evaluate(m, 0.0, m->time);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    evaluate(m, h, t + h);
    return 0;
}
