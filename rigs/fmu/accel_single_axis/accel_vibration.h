/* Shaker and acoustic inputs of the accelerometer model (10-accelerometers §1.7, §1.9, §3E):
 * the excitation the rig forwards from the shaker / acoustic FMUs is synthesised and integrated
 * here, sub-stepped inside one doStep (common/vib.h). Every input defaults to "off": a model
 * that never sees an excitation runs none of this code and its outputs are unchanged. */
#ifndef ACCEL_VIBRATION_H
#define ACCEL_VIBRATION_H

#include "fmu_common.h"
#include "vib.h"

typedef double (*DFun)(Instance *m, double aie, double ai, double ap, double ao);

#define AC_BANDS 24  /* band inputs ac_band_fc_k, ac_band_S_k (relative PSDs: the shape) */
#define AC_SIG (2 + 2 * AC_BANDS)  /* what acoustic lines are drawn from (ac_signature) */

typedef struct {
    Rng rng;
    ExactPath ex;          /* sine / sweep / acoustic tone */
    Dyn2 fr;               /* sampled path: random / shock / acoustic band noise */
    double xr;
    Lines lv, la;          /* random vibration lines, acoustic lines */
    double lv_t0, la_t0;
    uint64_t la_salt;      /* acoustic lines: seed of the phases of frames 1, 2, ... */
    double la_frame;       /* and the frame length */
    double la_sig[AC_SIG]; /* the band they were drawn for (ac_signature) */
    int lv_kind, la_kind, used;
    double q_end, q_mean;  /* addition to q at the step end, and its mean over the step */
    cplx phasor;           /* tracking-filter phasor of q at the drive frequency */
    double peak_ai;        /* peak |a_i| over the step (damage) and of q (saturation) */
    double peak_q;
    double q_ms;           /* mean square of the sampled path over the step */
    double q_smean;        /* and its mean over the step */
} VibState;

void vib_init(VibState *v, Instance *m);
/* advance over [t_end - h, t_end]; x: static projections (a_ie, a_i, a_p, a_o) of the step,
 * y: the filtered ones (nl after dynamics); returns nonzero when anything was integrated */
int vib_step(VibState *v, Instance *m, DFun d, const double x[4], const double y[4],
             double h, double t_end);
/* mean of the static ZOH path over a step from (e0, ed0) to f (input x held) */
double vib_static_mean(Dyn2 before, Dyn2 after, double x, double w, double xi, double h, int dyn);
/* the new outputs: step mean of u, DUT and control phasors, drive frequency, and the mean
 * square u_ms of the sampled path plus the step's white noise nw (held over the step as u
 * holds it: what an AC-coupled rms meter on the output reads) */
void vib_outputs(VibState *v, Instance *m, double u0, double k1rel, double q_mean_static,
                 double n, double nw, double h, double t_end, int on);

#endif
