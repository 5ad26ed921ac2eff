/* Shaker and acoustic excitation of the accelerometer model; see accel_vibration.h, vib.h.
 *
 * Shaker (vib_kind 1 sine/sweep, 2 random, 3..5 shock): the table acceleration at the control
 * point is vib_amp (peak; rms for random; pulse peak for shock) along vib_dir_b, plus the in-phase
 * transverse part vib_cross_b per unit axial; a fixture resonance (vib_fix_fn, vib_fix_q) is a
 * base-excited single-degree-of-freedom transmissibility between the table and the DUT. The
 * static operating point a_s (gravity, rig kinematics) is the step's f_ref: the nonlinear
 * function d of §1.6 is evaluated on a_s + vibration, so rectification (K2, K3, K_ip, K_pp ...)
 * follows from the model itself. Its harmonics are found by a 16-point DFT over one drive period
 * (exact for the degree-4 polynomial), then filtered exactly.
 *
 * Acoustics (ac_kind 1 band noise, 2 decaying tone): n_a = S p / m along the IA (§1.9), added
 * to d after the nonlinearity; the textbook's level-to-amplitude rule n0 = S P / m, with the
 * sqrt(2) peak factor as the option acoustic_peak_factor. The band noise's spectrum is a power
 * law f^ac_slope across [ac_f_lo, ac_f_hi], or with ac_nbands > 0 the band spectrum itself
 * (octave / third-octave bands ac_band_fc_k of constant PSD ac_band_S_k; lines_init_bands). */
#include <math.h>
#include "accel_vibration.h"

#define NDFT 16
#define NHARM 4

static void axes(Instance *m, double ei[3], double ni[3], double np[3], double no[3]) {
    const double a[3] = {RV(ia_b_x), RV(ia_b_y), RV(ia_b_z)};
    const double b[3] = {RV(pa_b_x), RV(pa_b_y), RV(pa_b_z)};
    const double c[3] = {RV(oa_b_x), RV(oa_b_y), RV(oa_b_z)};
    const double so = sin(RV(delta_o)), co = cos(RV(delta_o));
    const double sp = sin(RV(delta_p)), cp = cos(RV(delta_p));
    for (int k = 0; k < 3; k++) {
        ni[k] = a[k]; np[k] = b[k]; no[k] = c[k];
        ei[k] = cp * co * a[k] + cp * so * b[k] - sp * c[k];
    }
}

/* complex projections (a_ie, a_i, a_p, a_o) of the table acceleration vector per unit amplitude */
static void proj(Instance *m, cplx T, cplx P[4]) {
    double ei[3], ni[3], np[3], no[3];
    axes(m, ei, ni, np, no);
    const double v[3] = {RV(vib_dir_b_x) + RV(vib_cross_b_x), RV(vib_dir_b_y) + RV(vib_cross_b_y),
                         RV(vib_dir_b_z) + RV(vib_cross_b_z)};
    const double *ax[4] = {ei, ni, np, no};
    for (int j = 0; j < 4; j++)
        P[j] = T * (ax[j][0] * v[0] + ax[j][1] * v[1] + ax[j][2] * v[2]);
}

static cplx fixture_T(Instance *m, double f) {
    double fn = RV(vib_fix_fn), Q = RV(vib_fix_q);
    if (!(fn > 0.0) || !(Q > 0.0)) return 1.0;
    double r = f / fn, z2 = r / Q;  /* 2 zeta r with zeta = 1/(2Q) */
    return (1.0 + I * z2) / (1.0 - r * r + I * z2);
}

/* the log sweep holds at vib_f_end (> 0) once it gets there, as the shaker's controller does */
static double sweep_end(Instance *m, double k) {
    double fe = RV(vib_f_end), f = RV(vib_freq);
    if (!(fe > 0.0) || !(f > 0.0) || (k > 0.0 ? fe <= f : fe >= f)) return INFINITY;
    return log(fe / f) / k;
}

static double drive_freq(Instance *m, double tau) {
    double k = RV(vib_sweep_k);
    if (k == 0.0) return RV(vib_freq);
    return tau <= sweep_end(m, k) ? RV(vib_freq) * exp(k * tau) : RV(vib_f_end);
}

static double drive_phase(Instance *m, double tau) {
    double k = RV(vib_sweep_k), f0 = RV(vib_freq);
    if (k == 0.0) return 2.0 * FMU_PI * f0 * tau;
    double te = sweep_end(m, k);
    if (tau <= te) return 2.0 * FMU_PI * f0 * expm1(k * tau) / k;
    return 2.0 * FMU_PI * (f0 * expm1(k * te) / k + RV(vib_f_end) * (tau - te));
}

static double pulse(int kind, double T, double tau) {
    if (tau < 0.0 || tau > T || !(T > 0.0)) return 0.0;
    double x = tau / T;
    if (kind == 3) return sin(FMU_PI * x);          /* half sine */
    if (kind == 4) return x;                         /* terminal-peak sawtooth */
    return x < 0.1 ? x / 0.1 : (x > 0.9 ? (1.0 - x) / 0.1 : 1.0);  /* trapezoid, 10 % ramps */
}

void vib_init(VibState *v, Instance *m) {
    rng_seed(&v->rng, ((uint64_t)(uint32_t)IV(rng_seed)) ^ 0x5eedc0de1234ULL);
    v->ex.q = v->ex.qd = 0.0;
    v->fr.e = v->fr.ed = 0.0;
    v->xr = 0.0;
    v->lv.n = v->la.n = 0;
    v->lv_kind = v->la_kind = 0;
    for (int q = 0; q < AC_SIG; q++) v->la_sig[q] = 0.0;
    v->used = 0;
}

double vib_static_mean(Dyn2 b, Dyn2 a, double x, double w, double xi, double h, int dyn) {
    if (!dyn || !(h > 0.0)) return x + a.e;
    return x - (a.ed - b.ed + 2.0 * xi * w * (a.e - b.e)) / (w * w * h);
}

/* ------------------------------------------------------------ exact path */
static void exact_step(VibState *v, Instance *m, DFun d, const double x[4], const double y[4],
                       double h, double t0s, double w0, double xi, int dyn, double *q_int,
                       cplx *ph_int) {
    int shaker = IV(vib_kind) == 1 && RV(vib_freq) > 0.0;
    int tone = IV(ac_kind) == 2 && RV(ac_tone_f) > 0.0;
    int nl_after = IV(nl_placement) == 1;
    double k = RV(vib_sweep_k);
    int n = (shaker && k != 0.0) ? (int)ceil(h * fabs(k) / 1e-4) : 1;
    if (n > 256) n = 256;
    double dt = h / n;
    for (int j = 0; j < n; j++) {
        double tj = t0s + j * dt;
        ExpInput in = {0};
        int drive = -1;
        double th0 = 0.0;
        double tau = tj - RV(vib_t0);
        if (shaker && tau + dt > 0.0) {
            if (tau < 0.0) tau = 0.0;
            double fm = drive_freq(m, tau + 0.5 * dt), wm = 2.0 * FMU_PI * fm;
            th0 = drive_phase(m, tau);
            cplx P[4];
            proj(m, RV(vib_amp) * fixture_T(m, fm), P);
            const double *xs = x;
            if (nl_after) {  /* filter each axis first: d acts on the filtered motion */
                cplx Hs = (dyn ? vib_H(I * wm, w0, xi) : 1.0) * cexp(-I * wm * RV(delay));
                for (int q = 0; q < 4; q++) P[q] *= Hs;
                xs = y;
            }
            double ds = d(m, xs[0], xs[1], xs[2], xs[3]);
            cplx D[NHARM + 1] = {0};
            for (int q = 0; q < NDFT; q++) {
                double ph = 2.0 * FMU_PI * q / NDFT;
                cplx e = cexp(I * ph);
                double dv = d(m, xs[0] + creal(P[0] * e), xs[1] + creal(P[1] * e),
                              xs[2] + creal(P[2] * e), xs[3] + creal(P[3] * e));
                for (int hk = 0; hk <= NHARM; hk++) D[hk] += dv * cexp(-I * (double)hk * ph);
            }
            double pk = fabs(x[1]) + cabs(P[1]);
            if (pk > v->peak_ai) v->peak_ai = pk;
            in.s[0] = 0.0;
            in.c[0] = D[0] / NDFT - ds;
            double bound = cabs(in.c[0]);
            for (int hk = 1; hk <= NHARM; hk++) {
                cplx c = 2.0 * D[hk] / NDFT * cexp(I * hk * th0);
                if (!nl_after) c *= cexp(-I * hk * wm * RV(delay));
                in.s[hk] = I * hk * wm;
                in.c[hk] = c;
                bound += cabs(c) * (dyn && !nl_after ? cabs(vib_H(in.s[hk], w0, xi)) : 1.0);
            }
            if (bound > v->peak_q) v->peak_q = bound;
            in.n = NHARM + 1;
            drive = 1;
        }
        double ta = tj - RV(ac_t0);
        if (tone && ta + dt > 0.0) {
            if (ta < 0.0) ta = 0.0;
            double n0 = RV(acoustic_mass) > 0.0 ? RV(acoustic_area) * RV(ac_p) / RV(acoustic_mass) : 0.0;
            if (IV(acoustic_peak_factor)) n0 *= sqrt(2.0);
            double wa = 2.0 * FMU_PI * RV(ac_tone_f), al = RV(ac_tone_decay);
            in.s[in.n] = -al + I * wa;
            in.c[in.n] = n0 * exp(-al * ta) * cexp(I * (wa * ta + RV(ac_tone_phase) - 0.5 * FMU_PI));
            in.n++;
        }
        /* nl after dynamics: the harmonics are already filtered, the tone is not */
        if (nl_after && drive >= 0) {
            ExpInput a = in, b = in;
            a.n = NHARM + 1;
            b.n = in.n - a.n;
            for (int q = 0; q < b.n; q++) { b.s[q] = in.s[a.n + q]; b.c[q] = in.c[a.n + q]; }
            double qi = 0.0;
            ExactPath pa = {0};
            vib_exact_piece(&pa, &a, w0, xi, 0, dt, drive, th0, &qi, ph_int);
            ExactPath pb = v->ex;
            double qb = 0.0;
            cplx dummy = 0.0;
            vib_exact_piece(&pb, &b, w0, xi, dyn, dt, -1, 0.0, &qb, &dummy);
            v->ex.q = pb.q;
            v->ex.qd = pb.qd;
            v->q_end = pa.q;  /* algebraic part at the piece end */
            *q_int += qi + qb;
        } else {
            vib_exact_piece(&v->ex, &in, w0, xi, dyn, dt, drive, th0, q_int, ph_int);
            v->q_end = 0.0;
        }
    }
    v->q_end += v->ex.q;
}

/* ------------------------------------------------------------ acoustic frames */
/* Acoustic band noise: the chamber's generator re-draws the phases of its lines every frame of
 * AC_FRAME_CYCLES periods of the band's lower edge, the last AC_FADE of a frame cross-fading
 * into the next by cos / sin windows (constant power, the line powers unchanged): a random band
 * noise whose mean square over a record scatters as a random field's does. With fixed phases
 * it would be a deterministic multi-sine, whose record mean square is far steadier than the
 * record's batch means say (an rms meter's u would over-cover). Frame 0 keeps the phases of
 * lines_init; outside the fades one set of rotating phasors runs, as without frames. A fade of
 * 4 periods of f_lo keeps the switching's spectrum off DC (a shorter one leaked into the record
 * means beyond the band's residue that vib.accel_acoustic allows for). */
#define AC_FRAME_CYCLES 8.0
#define AC_FADE 0.5

typedef struct {
    long k;          /* frame of the A phasors (-1: none yet) */
    int b_on;        /* the B phasors (frame k + 1) run: inside the fade */
    double ca[VIB_LINES], sa[VIB_LINES], cb[VIB_LINES], sb[VIB_LINES];
    double cr[VIB_LINES], sr[VIB_LINES];
    double cx, sx, cdx, sdx;  /* the fade's cos / sin window and its rotation per sub-step */
} AcGen;

static double frame_phase(const VibState *v, long k, int i) {
    if (k == 0) return v->la.ph[i];
    uint64_t x = v->la_salt + (uint64_t)k * VIB_LINES + (uint64_t)i;
    uint64_t z = rng_splitmix64(&x);
    return 2.0 * FMU_PI * (((double)(z >> 11) + 0.5) * (1.0 / 9007199254740992.0));
}

static void ac_phasors(const VibState *v, long k, double t, double *c, double *s) {
    for (int i = 0; i < v->la.n; i++) {
        double th = 2.0 * FMU_PI * v->la.f[i] * t + frame_phase(v, k, i);
        c[i] = cos(th); s[i] = sin(th);
    }
}

static void ac_gen_init(AcGen *G, const VibState *v, double dt) {
    G->k = -1;
    G->b_on = 0;
    double dx = 0.5 * FMU_PI * dt / (v->la_frame * AC_FADE);
    G->cdx = cos(dx); G->sdx = sin(dx);
    for (int i = 0; i < v->la.n; i++) {
        double w = 2.0 * FMU_PI * v->la.f[i];
        G->cr[i] = cos(w * dt); G->sr[i] = sin(w * dt);
    }
}

static inline void ac_rotate(double *c, double *s, double cr, double sr) {
    double cn = *c * cr - *s * sr;
    *s = *s * cr + *c * sr;
    *c = cn;
}

/* the lines' sum at t (from ac_t0, per unit pressure), then the phasors advanced a sub-step */
static double ac_gen_sample(AcGen *G, const VibState *v, double t) {
    long k = t > 0.0 ? (long)floor(t / v->la_frame) : 0;
    double tau = t > 0.0 ? t / v->la_frame - (double)k : 0.0;
    if (k != G->k) { ac_phasors(v, k, t, G->ca, G->sa); G->k = k; G->b_on = 0; }
    const double *amp = v->la.amp;
    double sum = 0.0;
    if (tau >= 1.0 - AC_FADE) {
        if (!G->b_on) {
            ac_phasors(v, k + 1, t, G->cb, G->sb);
            double x = 0.5 * FMU_PI * (tau - (1.0 - AC_FADE)) / AC_FADE;
            G->cx = cos(x); G->sx = sin(x);
            G->b_on = 1;
        }
        double s0 = 0.0, s1 = 0.0;
        for (int i = 0; i < v->la.n; i++) {
            s0 += amp[i] * G->sa[i];
            s1 += amp[i] * G->sb[i];
            ac_rotate(&G->ca[i], &G->sa[i], G->cr[i], G->sr[i]);
            ac_rotate(&G->cb[i], &G->sb[i], G->cr[i], G->sr[i]);
        }
        sum = G->cx * s0 + G->sx * s1;
        ac_rotate(&G->cx, &G->sx, G->cdx, G->sdx);
    } else {
        for (int i = 0; i < v->la.n; i++) {
            sum += amp[i] * G->sa[i];
            ac_rotate(&G->ca[i], &G->sa[i], G->cr[i], G->sr[i]);
        }
    }
    return sum;
}

/* what the acoustic lines are drawn from: the power law (f_lo, f_hi, slope), or the band
 * spectrum (count, ratio, each band's centre and PSD). A change without a new ac_t0 (the
 * source's band reaching its outputs a step after its command) draws the lines anew. */
static void ac_signature(Instance *m, double sig[AC_SIG]) {
    for (int q = 0; q < AC_SIG; q++) sig[q] = 0.0;
    int nb = (int)RV(ac_nbands);
    if (nb > 0) {
        if (nb > AC_BANDS) nb = AC_BANDS;
        const double *S = &RV(ac_band_S_1), *F = &RV(ac_band_fc_1);
        sig[0] = -nb; sig[1] = RV(ac_band_ratio);
        for (int b = 0; b < nb; b++) { sig[2 + b] = F[b]; sig[2 + AC_BANDS + b] = S[b]; }
    } else {
        sig[0] = RV(ac_f_lo); sig[1] = RV(ac_f_hi); sig[2] = RV(ac_slope);
    }
}

static int ac_signature_changed(const VibState *v, const double sig[AC_SIG]) {
    for (int q = 0; q < AC_SIG; q++)
        if (sig[q] != v->la_sig[q]) return 1;
    return 0;
}

/* ------------------------------------------------------------ sampled path */
static int sampled_active(Instance *m) {
    int k = IV(vib_kind);
    return (k >= 2 && k <= 5) || IV(ac_kind) == 1;
}

static void sampled_step(VibState *v, Instance *m, DFun d, const double x[4], double h,
                         double t0s, double w0, double xi, int dyn, double *q_int) {
    int kind = IV(vib_kind), rnd = kind == 2, shock = kind >= 3 && kind <= 5;
    int acn = IV(ac_kind) == 1;
    if (rnd && (v->lv_kind != 2 || v->lv_t0 != RV(vib_t0))) {
        double bf[6] = {RV(vib_psd_f_1), RV(vib_psd_f_2), RV(vib_psd_f_3), RV(vib_psd_f_4),
                        RV(vib_psd_f_5), RV(vib_psd_f_6)};
        double bs[6] = {RV(vib_psd_S_1), RV(vib_psd_S_2), RV(vib_psd_S_3), RV(vib_psd_S_4),
                        RV(vib_psd_S_5), RV(vib_psd_S_6)};
        int np = IV(vib_psd_n) < 0 ? 0 : (IV(vib_psd_n) > 6 ? 6 : IV(vib_psd_n));
        double lo = np > 0 ? bf[0] : RV(vib_band_lo), hi = np > 0 ? bf[np - 1] : RV(vib_band_hi);
        lines_init(&v->lv, &v->rng, lo, hi, np, bf, bs, 0.0, 1.0);
        v->lv_t0 = RV(vib_t0);
    }
    v->lv_kind = kind;
    double sig[AC_SIG];
    if (acn) ac_signature(m, sig);
    if (acn && (v->la_kind != 1 || v->la_t0 != RV(ac_t0) || ac_signature_changed(v, sig))) {
        double S = RV(acoustic_mass) > 0.0 ? RV(acoustic_area) / RV(acoustic_mass) : 0.0;
        for (int q = 0; q < AC_SIG; q++) v->la_sig[q] = sig[q];
        int nb = (int)RV(ac_nbands);
        double f_lo = RV(ac_f_lo);
        if (nb > 0) {  /* a band spectrum: its bands, not a power law */
            if (nb > AC_BANDS) nb = AC_BANDS;
            lines_init_bands(&v->la, &v->rng, nb, &RV(ac_band_fc_1), &RV(ac_band_S_1),
                             RV(ac_band_ratio), S);
            f_lo = RV(ac_band_fc_1) / sqrt(RV(ac_band_ratio));
        } else {
            lines_init(&v->la, &v->rng, RV(ac_f_lo), RV(ac_f_hi), 0, NULL, NULL, RV(ac_slope), S);
        }
        v->la_salt = rng_next(&v->rng);
        v->la_frame = AC_FRAME_CYCLES / f_lo;
        v->la_t0 = RV(ac_t0);
    }
    v->la_kind = IV(ac_kind);
    double ftop = dyn ? RV(f0) : 0.0;
    if (rnd) for (int i = 0; i < v->lv.n; i++) ftop = fmax(ftop, v->lv.f[i]);
    if (acn) for (int i = 0; i < v->la.n; i++) ftop = fmax(ftop, v->la.f[i]);
    double tp = t0s - RV(vib_t0);
    int pulse_now = shock && tp + h > 0.0 && tp < RV(vib_pulse_T);
    if (pulse_now) ftop = fmax(ftop, 4.0 / RV(vib_pulse_T));
    int on = (rnd && v->lv.n) || pulse_now || (acn && v->la.n);
    long n = on ? (long)ceil(h * ftop * 16.0) : 1;
    if (n < 1) n = 1;
    if (n > 400000) n = 400000;
    double dt = h / n;
    /* line projections (fixture transmissibility per line) and rotating phasors */
    cplx P[VIB_LINES][4];
    double c[VIB_LINES], s[VIB_LINES], cr[VIB_LINES], sr[VIB_LINES];
    double tm0 = t0s + 0.5 * dt;
    if (rnd && v->lv.n) {
        for (int i = 0; i < v->lv.n; i++) {
            proj(m, RV(vib_amp) * v->lv.amp[i] * fixture_T(m, v->lv.f[i]), P[i]);
            double w = 2.0 * FMU_PI * v->lv.f[i], th = w * (tm0 - RV(vib_t0)) + v->lv.ph[i];
            c[i] = cos(th); s[i] = sin(th); cr[i] = cos(w * dt); sr[i] = sin(w * dt);
        }
    }
    AcGen G;
    if (acn && v->la.n) ac_gen_init(&G, v, dt);
    cplx Pd[4];
    if (pulse_now) proj(m, 1.0, Pd);
    double ds = d(m, x[0], x[1], x[2], x[3]);
    double qi = 0.0, q2 = 0.0;
    for (long j = 0; j < n; j++) {
        double r = 0.0;
        if (on) {
            double a[4] = {0.0, 0.0, 0.0, 0.0};
            if (rnd && v->lv.n) {
                for (int i = 0; i < v->lv.n; i++) {
                    for (int q = 0; q < 4; q++) a[q] += creal(P[i][q]) * c[i] - cimag(P[i][q]) * s[i];
                    double cn = c[i] * cr[i] - s[i] * sr[i];
                    s[i] = s[i] * cr[i] + c[i] * sr[i];
                    c[i] = cn;
                }
            }
            if (pulse_now) {
                double p = RV(vib_amp) * pulse(kind, RV(vib_pulse_T), t0s + (j + 0.5) * dt - RV(vib_t0));
                for (int q = 0; q < 4; q++) a[q] += creal(Pd[q]) * p;
            }
            if ((rnd && v->lv.n) || pulse_now) {
                r = d(m, x[0] + a[0], x[1] + a[1], x[2] + a[2], x[3] + a[3]) - ds;
                double pk = fabs(x[1] + a[1]);
                if (pk > v->peak_ai) v->peak_ai = pk;
            }
            if (acn && v->la.n) {
                r += RV(ac_p) * ac_gen_sample(&G, v, tm0 + j * dt - RV(ac_t0));
            }
        }
        if (dyn) {
            Dyn2 b = v->fr;
            dyn2_retarget(&v->fr, v->xr, r);
            b.e = v->fr.e;
            dyn2_step(&v->fr, w0, xi, dt);
            v->xr = r;
            qi += r * dt - (v->fr.ed - b.ed + 2.0 * xi * w0 * (v->fr.e - b.e)) / (w0 * w0);
        } else {
            v->xr = r;
            v->fr.e = 0.0;
            qi += r * dt;
        }
        double qe = v->xr + v->fr.e;
        q2 += qe * qe * dt;
        if (fabs(qe) > v->peak_q) v->peak_q = fabs(qe);
    }
    *q_int += qi;
    v->q_ms = q2 / h;
    v->q_smean = qi / h;
    v->q_end += v->xr + v->fr.e;
}

int vib_step(VibState *v, Instance *m, DFun d, const double x[4], const double y[4],
             double h, double t_end) {
    int exact = (IV(vib_kind) == 1 && RV(vib_freq) > 0.0) || (IV(ac_kind) == 2 && RV(ac_tone_f) > 0.0);
    int samp = sampled_active(m);
    int ring_ex = v->ex.q != 0.0 || v->ex.qd != 0.0;
    int ring_s = v->fr.e != 0.0 || v->fr.ed != 0.0 || v->xr != 0.0;
    v->q_end = 0.0;
    v->q_mean = 0.0;
    v->phasor = 0.0;
    v->peak_ai = 0.0;
    v->peak_q = 0.0;
    v->q_ms = 0.0;
    v->q_smean = 0.0;
    if (!(exact || samp || ring_ex || ring_s) || !(h > 0.0)) return v->used;
    v->used = 1;
    int dyn = IV(dyn_model) != 0 && RV(f0) > 0.0;
    double w0 = 2.0 * FMU_PI * RV(f0), xi = RV(xi);
    double t0s = t_end - h, q_int = 0.0;
    cplx ph_int = 0.0;
    if (exact || ring_ex) exact_step(v, m, d, x, y, h, t0s, w0, xi, dyn, &q_int, &ph_int);
    if (samp || ring_s) sampled_step(v, m, d, x, h, t0s, w0, xi, dyn, &q_int);
    v->q_mean = q_int / h;
    v->phasor = ph_int / h;
    return 1;
}

/* u_ms: the output of a step is the model's sampled path q_s(t) plus the step's noise; the
 * noise's white part nw (allan_N, allan_Q: zero mean, uncorrelated beyond a step) is the step
 * mean that u and u_mean carry, held over the step, so the step's mean square is
 *   (1/h) int (q_s + nw)^2 dt = q_ms + 2 nw q_smean + nw^2,   E[nw^2] = N^2/h (+ 2 Q^2/h^2),
 * the noise floor a record's mean of u_ms shows with no excitation (the sample variance of u).
 * The slow terms (allan_B, K, R) are left out: an AC-coupled rms meter removes them with the
 * static output. With noise_placement 'before' nw is taken as it is (the static filter passes a
 * step-held noise unchanged for f0 >> 1/h). */
void vib_outputs(VibState *v, Instance *m, double u0, double k1rel, double q_mean_static,
                 double n, double nw, double h, double t_end, int on) {
    double shaker_sine = IV(vib_kind) == 1 && RV(vib_freq) > 0.0 && t_end > RV(vib_t0);
    cplx ph = v->phasor;
    cplx ctrl = 0.0;
    if (shaker_sine && h > 0.0) {
        double sN = sqrt(2.0 / h);
        if (RV(allan_N) > 0.0)
            ph += rng_gauss(&v->rng, RV(allan_N) * sN) + I * rng_gauss(&v->rng, RV(allan_N) * sN);
        ctrl = RV(vib_ctrl_gain) * RV(vib_amp) * cexp(I * RV(vib_ctrl_phase));
        if (RV(vib_ctrl_noise) > 0.0)
            ctrl += rng_gauss(&v->rng, RV(vib_ctrl_noise) * sN)
                  + I * rng_gauss(&v->rng, RV(vib_ctrl_noise) * sN);
        /* the mean drive frequency over the step: the phasor is the step's mean too, so a
         * sweep's (f, H) pairs carry no half-step lag (k h / 2 relative) */
        double t1 = t_end - RV(vib_t0), t0 = fmax(t1 - h, 0.0);
        RV(u_freq) = (RV(vib_sweep_k) != 0.0 && t1 > t0)
            ? (drive_phase(m, t1) - drive_phase(m, t0)) / (2.0 * FMU_PI * (t1 - t0))
            : drive_freq(m, t1);
    } else if (IV(vib_kind) == 2 && t_end > RV(vib_t0)) {
        ctrl = RV(vib_ctrl_gain) * RV(vib_amp);  /* control rms */
        RV(u_freq) = 0.0;
    } else {
        RV(u_freq) = 0.0;
    }
    if (!on) { ph = 0.0; ctrl = 0.0; }
    RV(u_dre) = creal(k1rel * ph);
    RV(u_dim) = cimag(k1rel * ph);
    RV(u_ctrl_re) = creal(ctrl);
    RV(u_ctrl_im) = cimag(ctrl);
    RV(u_mean) = on ? u0 + k1rel * (q_mean_static + v->q_mean + n) : 0.0;
    RV(u_ms) = on ? k1rel * k1rel * (v->q_ms + (2.0 * v->q_smean + nw) * nw) : 0.0;
}
