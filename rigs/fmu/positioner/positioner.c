/* Rotary positioner with 1..3 axes, 01-equipment.md §3.1, §3.6, §3.7.
 *
 * Per axis k:
 *  - reference generator (§3.7 item 1), evaluated analytically: time-optimal trapezoidal
 *    position moves from the current reference state with rate and acceleration limits; rate
 *    commands ramp at the acceleration limit; "stop" decelerates to rest.
 *  - tracking loop (§3.7 item 2): e = theta - theta_r obeys
 *      e'' + 2 zeta wn e' + wn^2 e = d(t)
 *    (the reference acceleration is fed forward), integrated exactly per internal substep with
 *    d(t) (E8 once-per-rev ripple plus white acceleration disturbance) held over the substep.
 *    Without disturbances e stays 0 and no substeps are taken, so any communication step is exact.
 *  - error model (§3.6): E1 zero offset, E2 per-move setting error (blended in over the move),
 *    E3 readout noise + quantisation (meas only), E4/E8 constant relative scale error.
 *      theta_loop = theta_r + e                           (what the axis encoder frame sees)
 *      true_angle = theta_loop (1 + scale) + E1 + E2
 *      meas_angle = quantise(theta_loop + readout noise)
 * Spindle tilt (E5) is exported as par_tilt_x/y for the rig kinematics. */
#include <math.h>
#include "fmu_common.h"
#include "rng.h"
#include "dyn2.h"

#define NAX 3

typedef struct {
    /* reference plan: from (t0, p0, v0) through nseg constant-acceleration segments, then
     * constant velocity v_end; position plans snap to target at t_end */
    double t0, p0, v0, dur[3], acc[3], t_end, v_end, target;
    int nseg, pos_plan;
    /* last applied command */
    int mode;
    double c_angle, c_rate, c_accel, rate_cmd;
    /* E2 setting error blended over the move */
    double eps_prev, eps_new, move_start;
    /* tracking error state (Dyn2 on e with input d / wn^2) */
    Dyn2 err;
    double d_prev;   /* disturbance of the previous substep, in input units d / wn^2 */
} Axis;

typedef struct {
    Rng rng;
    Axis ax[NAX];
    int n_axes;
} State;

size_t model_state_size(void) { return sizeof(State); }

/* value references per axis */
#define VR3(name) {VR_##name##_1, VR_##name##_2, VR_##name##_3}
static const int V_MODE[NAX] = VR3(cmd_mode), V_ANGLE[NAX] = VR3(cmd_angle),
    V_RATE[NAX] = VR3(cmd_rate), V_ACC[NAX] = VR3(cmd_accel), P_RMAX[NAX] = VR3(par_rate_max),
    P_AMAX[NAX] = VR3(par_accel_max), P_ANG0[NAX] = VR3(par_angle0), P_WN[NAX] = VR3(par_wn),
    P_ZETA[NAX] = VR3(par_zeta), P_ZERO[NAX] = VR3(par_zero_offset),
    P_SIG[NAX] = VR3(par_angle_sigma), P_LSB[NAX] = VR3(par_encoder_lsb),
    P_RDN[NAX] = VR3(par_readout_noise), P_SCALE[NAX] = VR3(par_scale_error),
    P_RATEN[NAX] = VR3(par_rate_noise), P_DIST[NAX] = VR3(par_dist_accel),
    P_RIP[NAX] = VR3(par_ripple), P_RIPPH[NAX] = VR3(par_ripple_phase),
    P_TOL[NAX] = VR3(par_pos_tol), O_ANG[NAX] = VR3(true_angle), O_RATE[NAX] = VR3(true_rate),
    O_ACC[NAX] = VR3(true_accel), O_MANG[NAX] = VR3(meas_angle), O_MRATE[NAX] = VR3(meas_rate),
    O_INPOS[NAX] = VR3(sts_in_position), O_RSTAB[NAX] = VR3(sts_rate_stable);

/* ---- reference generator ------------------------------------------------------------------ */

static void plan_reset(Axis *x, double t, double p, double v) {
    x->t0 = t; x->p0 = p; x->v0 = v; x->nseg = 0; x->t_end = t; x->v_end = v; x->pos_plan = 0;
}

static void plan_add(Axis *x, double dur, double acc) {
    if (dur <= 0.0) return;
    x->dur[x->nseg] = dur;
    x->acc[x->nseg] = acc;
    x->nseg++;
    x->t_end += dur;
}

static void plan_eval(const Axis *x, double t, double *p, double *v, double *a) {
    double tau = t - x->t0, pp = x->p0, vv = x->v0;
    for (int i = 0; i < x->nseg; i++) {
        double d = x->dur[i], ac = x->acc[i];
        if (tau <= d) {
            *p = pp + vv * tau + 0.5 * ac * tau * tau;
            *v = vv + ac * tau;
            *a = ac;
            return;
        }
        pp += vv * d + 0.5 * ac * d * d;
        vv += ac * d;
        tau -= d;
    }
    if (x->pos_plan) { *p = x->target; *v = 0.0; *a = 0.0; return; }
    *p = pp + x->v_end * tau;
    *v = x->v_end;
    *a = 0.0;
}

/* time-optimal move from (p, v) to rest at target with |v| <= vmax, |a| <= amax */
static void plan_move(Axis *x, double t, double p, double v, double target, double vmax, double amax) {
    plan_reset(x, t, p, v);
    x->pos_plan = 1;
    x->target = target;
    x->v_end = 0.0;
    double D = target - p, dstop = v * fabs(v) / (2.0 * amax), s;
    if (D - dstop > 0.0) s = 1.0;
    else if (D - dstop < 0.0) s = -1.0;
    else if (v != 0.0) s = v > 0.0 ? 1.0 : -1.0;
    else return;  /* already there, at rest */
    double u0 = s * v, Ds = s * D;
    double up = sqrt(fmax(0.0, 0.5 * (2.0 * amax * Ds + u0 * u0)));
    if (up <= vmax) {
        plan_add(x, (up - u0) / amax, s * amax);
        plan_add(x, up / amax, -s * amax);
    } else if (u0 <= vmax) {
        double d1 = (vmax * vmax - u0 * u0) / (2.0 * amax), d3 = vmax * vmax / (2.0 * amax);
        plan_add(x, (vmax - u0) / amax, s * amax);
        plan_add(x, (Ds - d1 - d3) / vmax, 0.0);
        plan_add(x, vmax / amax, -s * amax);
    } else {
        double d1 = (u0 * u0 - vmax * vmax) / (2.0 * amax), d3 = vmax * vmax / (2.0 * amax);
        plan_add(x, (u0 - vmax) / amax, -s * amax);
        plan_add(x, (Ds - d1 - d3) / vmax, 0.0);
        plan_add(x, vmax / amax, -s * amax);
    }
}

static void plan_rate(Axis *x, double t, double p, double v, double rate, double amax) {
    plan_reset(x, t, p, v);
    double dv = rate - v;
    plan_add(x, fabs(dv) / amax, dv >= 0.0 ? amax : -amax);
    x->v_end = rate;
}

static double eps_at(const Axis *x, double p) {
    double span = x->target - x->move_start, f = 1.0;
    if (span != 0.0) f = fmin(1.0, fmax(0.0, (p - x->move_start) / span));
    return x->eps_prev + (x->eps_new - x->eps_prev) * f;
}

/* apply new commands at time t (called at the start of each step and at initialisation) */
static int apply_commands(Instance *m, State *s, int k, double t, int first) {
    Axis *x = &s->ax[k];
    int mode = m->iv[V_MODE[k]];
    double ang = m->r[V_ANGLE[k]], rate = m->r[V_RATE[k]], acc = m->r[V_ACC[k]];
    if (!first && mode == x->mode && ang == x->c_angle && rate == x->c_rate && acc == x->c_accel)
        return 0;
    if (mode < 0 || mode > 2) {
        fmu_error(m, "cmd_mode_%d = %d is not 0 (position), 1 (rate) or 2 (stop)", k + 1, mode);
        return -1;
    }
    double rmax = m->r[P_RMAX[k]], amax = m->r[P_AMAX[k]];
    double a = acc > 0.0 ? fmin(acc, amax) : amax;
    double p, v, ac;
    plan_eval(x, t, &p, &v, &ac);
    if (mode == 0) {
        double vmax = fabs(rate) > 0.0 ? fmin(fabs(rate), rmax) : rmax;
        int new_move = first || x->mode != 0 || ang != x->c_angle;
        if (new_move) {
            double eps_now = first ? 0.0 : eps_at(x, p);
            x->eps_prev = eps_now;
            x->eps_new = (first && ang == p) ? 0.0 : rng_gauss(&s->rng, m->r[P_SIG[k]]);
            x->move_start = p;
        }
        plan_move(x, t, p, v, ang, vmax, a);
        if (new_move && x->target == x->move_start) x->eps_prev = x->eps_new;
    } else {
        /* leaving position mode freezes the setting error at its current value */
        if (x->mode == 0 || first) {
            double e = first ? 0.0 : eps_at(x, p);
            x->eps_prev = x->eps_new = e;
            x->move_start = x->target = p;
        }
        double r = mode == 1 ? fmax(-rmax, fmin(rmax, rate)) : 0.0;
        plan_rate(x, t, p, v, r, a);
        x->rate_cmd = r;
    }
    x->mode = mode; x->c_angle = ang; x->c_rate = rate; x->c_accel = acc;
    return 0;
}

/* ---- outputs -------------------------------------------------------------------------------- */

static void outputs(Instance *m, State *s, int k, double t, int with_noise) {
    Axis *x = &s->ax[k];
    double p, v, a;
    plan_eval(x, t, &p, &v, &a);
    double wn = m->r[P_WN[k]], z = m->r[P_ZETA[k]];
    double e = x->err.e + x->d_prev, ed = x->err.ed;
    double edd = wn * wn * x->d_prev - 2.0 * z * wn * ed - wn * wn * e;
    double th = p + e, thd = v + ed, thdd = a + edd;
    double sc = 1.0 + m->r[P_SCALE[k]];
    double eps = x->pos_plan ? eps_at(x, p) : x->eps_new;
    m->r[O_ANG[k]] = th * sc + m->r[P_ZERO[k]] + eps;
    m->r[O_RATE[k]] = thd * sc;
    m->r[O_ACC[k]] = thdd * sc;
    double meas = th + (with_noise ? rng_gauss(&s->rng, m->r[P_RDN[k]]) : 0.0);
    double lsb = m->r[P_LSB[k]];
    if (lsb > 0.0) meas = lsb * nearbyint(meas / lsb);
    m->r[O_MANG[k]] = meas;
    m->r[O_MRATE[k]] = thd + (with_noise ? rng_gauss(&s->rng, m->r[P_RATEN[k]]) : 0.0);
    int done = t >= x->t_end - 1e-12;
    double rtol_target = x->mode == 1 ? x->rate_cmd : 0.0;
    double rtol = fmax(1e-4 * fabs(rtol_target), 0.001 * FMU_PI / 180.0);
    int rate_ok = done && fabs(thd - rtol_target) <= rtol;
    double ptol = fmax(m->r[P_TOL[k]], lsb);
    m->iv[O_INPOS[k]] = x->mode == 0 && rate_ok && fabs(meas - x->target) <= ptol;
    m->iv[O_RSTAB[k]] = rate_ok;
}

static void zero_outputs(Instance *m, int k) {
    m->r[O_ANG[k]] = m->r[O_RATE[k]] = m->r[O_ACC[k]] = 0.0;
    m->r[O_MANG[k]] = m->r[O_MRATE[k]] = 0.0;
    m->iv[O_INPOS[k]] = m->iv[O_RSTAB[k]] = 0;
}

/* ---- FMI entry points ------------------------------------------------------------------------- */

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    s->n_axes = IV(par_n_axes);
    if (s->n_axes < 1 || s->n_axes > NAX) {
        fmu_error(m, "par_n_axes = %d must be 1, 2 or 3", s->n_axes);
        return -1;
    }
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(par_rng_seed));
    for (int k = 0; k < NAX; k++) {
        if (k >= s->n_axes) { zero_outputs(m, k); continue; }
        if (!(m->r[P_RMAX[k]] > 0.0) || !(m->r[P_AMAX[k]] > 0.0) || !(m->r[P_WN[k]] > 0.0)) {
            fmu_error(m, "axis %d: par_rate_max, par_accel_max and par_wn must be > 0", k + 1);
            return -1;
        }
        Axis *x = &s->ax[k];
        plan_reset(x, m->time, m->r[P_ANG0[k]], 0.0);
        x->pos_plan = 1;
        x->target = x->move_start = m->r[P_ANG0[k]];
        x->mode = 0;
        if (apply_commands(m, s, k, m->time, 1) != 0) return -1;
        outputs(m, s, k, m->time, 0);
    }
    return 0;
}

int model_step(Instance *m, double t, double h) {
    State *s = (State *)m->s;
    const double dt_max = RV(par_dt_internal) > 0.0 ? RV(par_dt_internal) : 1e-3;
    for (int k = 0; k < s->n_axes; k++) {
        Axis *x = &s->ax[k];
        if (apply_commands(m, s, k, t, 0) != 0) return -1;
        double wn = m->r[P_WN[k]], z = m->r[P_ZETA[k]];
        double sig = m->r[P_DIST[k]], rip = m->r[P_RIP[k]];
        int disturbed = sig != 0.0 || rip != 0.0;
        if (disturbed || x->err.e != 0.0 || x->err.ed != 0.0 || x->d_prev != 0.0) {
            int n = (int)ceil(h / dt_max - 1e-9);
            if (n < 1) n = 1;
            double dt = h / n;
            for (int i = 0; i < n; i++) {
                double d = 0.0;
                if (disturbed) {
                    double p, v, a;
                    plan_eval(x, t + i * dt, &p, &v, &a);
                    d = rip * sin(p + x->err.e + x->d_prev + m->r[P_RIPPH[k]])
                      + rng_gauss(&s->rng, sig);
                }
                double dn = d / (wn * wn);
                dyn2_retarget(&x->err, x->d_prev, dn);
                x->d_prev = dn;
                dyn2_step(&x->err, wn, z, dt);
            }
            /* a decayed transient is snapped to zero so the exact fast path resumes */
            if (!disturbed && fabs(x->err.e) < 1e-18 && fabs(x->err.ed) < 1e-18) {
                x->err.e = x->err.ed = x->d_prev = 0.0;
            }
        }
        outputs(m, s, k, t + h, 1);
    }
    return 0;
}
