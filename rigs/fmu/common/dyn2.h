/* Exact zero-order-hold propagation of  q'' + 2 xi w q' + w^2 q = w^2 x  over a step h with x
 * held constant. The state is stored as the error e = q - x and its rate, so a constant input
 * reproduces q = x exactly. Stable for any h (all damping cases). */
#ifndef INERTEST_DYN2_H
#define INERTEST_DYN2_H

#include <math.h>

typedef struct { double e, ed; } Dyn2;

static inline void dyn2_step(Dyn2 *d, double w, double xi, double h) {
    if (h <= 0.0) return;
    double a = xi * w, ce, se;  /* ce = exp(-a h) c(h), se = exp(-a h) s(h) */
    if (fabs(xi - 1.0) < 1e-9) {
        double E = exp(-a * h);
        ce = E;
        se = E * h;
    } else if (xi < 1.0) {
        double wd = w * sqrt(1.0 - xi * xi), E = exp(-a * h);
        ce = E * cos(wd * h);
        se = E * sin(wd * h) / wd;
    } else {
        double wd = w * sqrt(xi * xi - 1.0);
        double e1 = exp((-a + wd) * h), e2 = exp((-a - wd) * h);
        ce = 0.5 * (e1 + e2);
        se = 0.5 * (e1 - e2) / wd;
    }
    double e = d->e, ed = d->ed;
    d->e = ce * e + se * (a * e + ed);
    d->ed = ce * ed + se * (-w * w * e - a * ed);
}

/* new input x_new applied from now on: keep q continuous */
static inline void dyn2_retarget(Dyn2 *d, double x_old, double x_new) { d->e += x_old - x_new; }

#endif
