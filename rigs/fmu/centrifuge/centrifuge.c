/* Centrifuge arm, 01-equipment.md §4: ramp-limited rate profile, arm angle, effective radius.
 *
 * The arm rate moves toward its target at a constant angular acceleration (cmd_rate_dot, or
 * par_rate_dot_max; par_rate_dot_stop when stopping) and then holds it; the arm angle is the
 * exact integral over the piecewise-constant acceleration, so any communication step gives the
 * same profile. The true radius is R = (R0 + dR)(1 + kappa w^2) (C3, C4); the rate readback has
 * a relative error and white noise (C1). A counter-rotating stage on the arm turns at minus the
 * arm rate when cmd_stage_mode = 1. The rig computes the DUT's specific force from these
 * outputs (conventions §8). */
#include <math.h>
#include "fmu_common.h"
#include "rng.h"

typedef struct {
    Rng rng;
    double w, wd, theta, stage;
} State;

size_t model_state_size(void) { return sizeof(State); }

static double target(Instance *m) {
    if (IV(cmd_mode) != 1) return 0.0;
    double w = RV(cmd_rate);
    if (RV(par_rate_max) > 0.0 && fabs(w) > RV(par_rate_max)) w = copysign(RV(par_rate_max), w);
    return w;
}

static double ramp(Instance *m) {
    double a = IV(cmd_mode) == 1 ? (RV(cmd_rate_dot) > 0.0 ? RV(cmd_rate_dot) : RV(par_rate_dot_max))
                                 : RV(par_rate_dot_stop);
    return a > 0.0 ? a : 1.0;
}

static void outputs(Instance *m, State *s, double h) {
    RV(true_rate) = s->w;
    RV(true_rate_dot) = s->wd;
    RV(true_angle) = s->theta;
    RV(true_radius) = (RV(par_radius) + RV(par_radius_error)) * (1.0 + RV(par_stretch) * s->w * s->w);
    RV(meas_rate) = s->w * (1.0 + RV(par_rate_scale_error))
                  + (h > 0.0 ? rng_gauss(&s->rng, RV(par_rate_noise)) : 0.0);
    int counter = IV(cmd_stage_mode) == 1;
    RV(stage_rate) = counter ? -s->w : 0.0;
    RV(stage_angle) = s->stage;
    double tgt = target(m);
    IV(sts_at_speed) = IV(cmd_mode) == 1 && s->wd == 0.0 && fabs(s->w - tgt) <= RV(par_stable_tol);
    IV(sts_stopped) = s->w == 0.0;
}

int model_init(Instance *m) {
    State *s = (State *)m->s;
    VAR_TABLE_USED();
    rng_seed(&s->rng, (uint64_t)(uint32_t)IV(par_rng_seed));
    s->w = s->wd = s->theta = s->stage = 0.0;
    outputs(m, s, 0.0);
    return 0;
}

int model_step(Instance *m, double t, double h) {
    (void)t;
    State *s = (State *)m->s;
    double tgt = target(m), a = ramp(m), w0 = s->w;
    double dw = tgt - w0;
    double t_r = fabs(dw) / a;   /* time to reach the target */
    double sg = dw > 0.0 ? 1.0 : (dw < 0.0 ? -1.0 : 0.0);
    double dtheta;
    if (t_r >= h) {
        dtheta = w0 * h + 0.5 * sg * a * h * h;
        s->w = w0 + sg * a * h;
        s->wd = sg * a;
        if (t_r == h) { s->w = tgt; s->wd = 0.0; }
    } else {
        dtheta = w0 * t_r + 0.5 * sg * a * t_r * t_r + tgt * (h - t_r);
        s->w = tgt;
        s->wd = 0.0;
    }
    s->theta += dtheta;
    if (IV(cmd_stage_mode) == 1) s->stage -= dtheta;
    outputs(m, s, h);
    return 0;
}
