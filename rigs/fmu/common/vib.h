/* Vibration and acoustic inputs of an instrument model, integrated inside one doStep.
 *
 * Two paths, both linear second-order lags H(s) = w^2/(s^2 + 2 xi w s + w^2) (10-accel §1.7):
 *
 * - Exact path (sine dwell, log sweep, decaying acoustic tone). Over a piece of the step the
 *   input is a finite sum of complex exponentials v(tau) = sum_k Re(C_k e^{s_k tau}); its
 *   particular solution is sum_k Re(H(s_k) C_k e^{s_k tau}) and the rest e = q - q_p obeys the
 *   homogeneous equation, propagated exactly (dyn2_step with a zero input). A dwell is exact for
 *   any step length; a log sweep is cut into pieces at the mid-piece frequency (phase error of
 *   order k^2 w dt^3). Means, and the tracking-filter phasor at the drive frequency, are
 *   integrated in closed form.
 * - Sampled path (random vibration, shock pulses, acoustic band noise): the input is evaluated
 *   at sub-step midpoints, at least 16 per period of the highest frequency, and held over each
 *   sub-step (exact ZOH), so a kHz input costs sub-steps in C, not communication steps.
 *
 * Random signals are sums of up to VIB_LINES sines with random phases (seeded), log-spaced
 * across the band with amplitudes sqrt(2 S(f) df) from a one-sided PSD, as vibration controllers
 * synthesise their drive. */
#ifndef INERTEST_VIB_H
#define INERTEST_VIB_H

#include <complex.h>
#include <math.h>
#include "dyn2.h"
#include "rng.h"

typedef double complex cplx;

#define VIB_TERMS 8
#define VIB_LINES 64

typedef struct { int n; cplx s[VIB_TERMS], c[VIB_TERMS]; } ExpInput;

static inline cplx vib_H(cplx s, double w, double xi) {
    return w * w / (s * s + 2.0 * xi * w * s + w * w);
}

/* (e^{z h} - 1)/z, with its limit h at z -> 0 */
static inline cplx vib_F(cplx z, double h) {
    if (cabs(z * h) < 1e-8) return h * (1.0 + 0.5 * z * h);
    return (cexp(z * h) - 1.0) / z;
}

/* particular solution and its rate at tau */
static inline void vib_part(const ExpInput *in, double w, double xi, int dyn, double tau,
                            double *q, double *qd) {
    double a = 0.0, b = 0.0;
    for (int k = 0; k < in->n; k++) {
        cplx Hs = dyn ? vib_H(in->s[k], w, xi) : 1.0;
        cplx z = Hs * in->c[k] * cexp(in->s[k] * tau);
        a += creal(z);
        b += creal(in->s[k] * z);
    }
    *q = a;
    *qd = b;
}

/* integral of e(tau) e^{-j wr tau} over [0, h] for the homogeneous motion from (e0, ed0) */
static inline cplx vib_trans_int(double e0, double ed0, double w, double xi, double wr, double h) {
    double a = xi * w;
    cplx r = csqrt((cplx)(a * a - w * w));
    cplx l1 = -a + r, l2 = -a - r, jw = I * wr;
    if (cabs(l1 - l2) > 1e-7 * w) {
        cplx al = (ed0 - l2 * e0) / (l1 - l2), be = e0 - al;
        return al * vib_F(l1 - jw, h) + be * vib_F(l2 - jw, h);
    }
    /* critical damping: e = (e0 + (ed0 + w e0) tau) e^{-w tau} */
    cplx z = -w - jw;
    cplx i0 = vib_F(z, h);
    cplx i1 = cabs(z * h) < 1e-8 ? h * h / 2.0 : (cexp(z * h) * (z * h - 1.0) + 1.0) / (z * z);
    return e0 * i0 + (ed0 + w * e0) * i1;
}

typedef struct {
    double q, qd;   /* exact-path state */
    double mean;    /* mean of q over the last step */
    cplx phasor;    /* tracking-filter phasor of q at the drive frequency (last step) */
} ExactPath;

/* Advance the exact path over [0, h] with input `in` (tau measured from the piece start).
 * `drive` >= 0 is the index of the fundamental in `in` (its s = j wr, the drive phase th0 at
 * tau = 0): an ideal tracking filter returns its steady-state phasor plus the projection of
 * the transient. Adds the integral of q to *q_int and h times the phasor to *ph_int. */
static inline void vib_exact_piece(ExactPath *p, const ExpInput *in, double w, double xi,
                                   int dyn, double h, int drive, double th0,
                                   double *q_int, cplx *ph_int) {
    double qp0, qdp0, qp1, qdp1;
    vib_part(in, w, xi, dyn, 0.0, &qp0, &qdp0);
    double e0 = dyn ? p->q - qp0 : 0.0, ed0 = dyn ? p->qd - qdp0 : 0.0;
    Dyn2 d = {e0, ed0};
    if (dyn) dyn2_step(&d, w, xi, h);
    vib_part(in, w, xi, dyn, h, &qp1, &qdp1);
    p->q = qp1 + d.e;
    p->qd = qdp1 + d.ed;
    /* integral of q: particular terms in closed form, transient from the equation itself */
    double s = 0.0;
    for (int k = 0; k < in->n; k++) {
        cplx Hs = dyn ? vib_H(in->s[k], w, xi) : 1.0;
        s += creal(Hs * in->c[k] * vib_F(in->s[k], h));
    }
    if (dyn) s += -(d.ed - ed0 + 2.0 * xi * w * (d.e - e0)) / (w * w);
    *q_int += s;
    if (drive >= 0) {
        double wr = cimag(in->s[drive]);
        cplx Hs = dyn ? vib_H(in->s[drive], w, xi) : 1.0;
        /* the fundamental, referred to the drive phase th0 + wr tau */
        cplx ph = Hs * in->c[drive] * cexp(-I * th0) * h;
        if (dyn) ph += 2.0 * cexp(-I * th0) * vib_trans_int(e0, ed0, w, xi, wr, h);
        *ph_int += ph;
    }
}

/* ------------------------------------------------------------ random lines */
typedef struct {
    int n;
    double f[VIB_LINES], amp[VIB_LINES], ph[VIB_LINES];
} Lines;

/* log-log interpolation of a one-sided PSD given by n breakpoints (0 outside) */
static inline double vib_psd_at(int n, const double *bf, const double *bs, double f) {
    if (n <= 0) return 0.0;
    if (n == 1) return bs[0];
    if (f < bf[0] || f > bf[n - 1]) return 0.0;
    for (int i = 0; i + 1 < n; i++) {
        if (f <= bf[i + 1]) {
            if (bs[i] <= 0.0 || bs[i + 1] <= 0.0 || bf[i] <= 0.0) return 0.0;
            double t = log(f / bf[i]) / log(bf[i + 1] / bf[i]);
            return bs[i] * exp(t * log(bs[i + 1] / bs[i]));
        }
    }
    return 0.0;
}

/* lines over [f_lo, f_hi] from the PSD (n breakpoints) or a power law f^slope (n = 0);
 * rescaled to `rms` when rms > 0 */
static inline void lines_init(Lines *L, Rng *r, double f_lo, double f_hi, int n,
                              const double *bf, const double *bs, double slope, double rms) {
    L->n = 0;
    if (!(f_lo > 0.0) || !(f_hi > f_lo)) return;
    double lr = log(f_hi / f_lo), tot = 0.0;
    for (int i = 0; i < VIB_LINES; i++) {
        double u = (i + rng_uniform(r)) / VIB_LINES;
        double f = f_lo * exp(u * lr);
        double df = f * lr / VIB_LINES;
        double S = n > 0 ? vib_psd_at(n, bf, bs, f) : pow(f / f_lo, slope);
        L->f[i] = f;
        L->amp[i] = sqrt(2.0 * S * df);
        L->ph[i] = 2.0 * FMU_PI * rng_uniform(r);
        tot += 0.5 * L->amp[i] * L->amp[i];
    }
    if (rms > 0.0 && tot > 0.0) {
        double g = rms / sqrt(tot);
        for (int i = 0; i < VIB_LINES; i++) L->amp[i] *= g;
    }
    L->n = VIB_LINES;
}

/* lines of a band spectrum: n bands centred at fc[b] with edges fc/sqrt(ratio), fc*sqrt(ratio)
 * (octave / third-octave) and a PSD S[b] constant across each band. Every band gets
 * VIB_LINES / n lines, linearly stratified across it (a constant density), each carrying an
 * equal share of the band's power S (hi - lo): the lines hold every band's power exactly.
 * Rescaled to `rms` when rms > 0. */
static inline void lines_init_bands(Lines *L, Rng *r, int n, const double *fc, const double *S,
                                    double ratio, double rms) {
    L->n = 0;
    if (n <= 0 || !(ratio > 1.0)) return;
    int m = VIB_LINES / n;
    if (m < 1) return;
    double q = sqrt(ratio), tot = 0.0;
    for (int b = 0; b < n; b++) {
        double lo = fc[b] / q, hi = fc[b] * q;
        double P = S[b] > 0.0 && fc[b] > 0.0 ? S[b] * (hi - lo) : 0.0;
        for (int j = 0; j < m; j++) {
            int i = b * m + j;
            L->f[i] = lo + (j + rng_uniform(r)) / m * (hi - lo);
            L->amp[i] = sqrt(2.0 * P / m);
            L->ph[i] = 2.0 * FMU_PI * rng_uniform(r);
            tot += P / m;
        }
    }
    if (rms > 0.0 && tot > 0.0) {
        double g = rms / sqrt(tot);
        for (int i = 0; i < n * m; i++) L->amp[i] *= g;
    }
    L->n = n * m;
}

#endif
