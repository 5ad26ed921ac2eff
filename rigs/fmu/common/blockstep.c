/* Step one FMU instance through a whole acquisition block in one native call.
 *
 * The caller passes the instance's own fmi2SetReal / fmi2DoStep / fmi2GetReal (as loaded from
 * its shared library), so this is the Python loop of rigs/fmu/window.py without the interpreter:
 * per step j: set inputs (row j, or row 0 once), doStep(t0 + j*h, h), get outputs into row j.
 * Built by rigs/fmu/build.py next to the FMUs (not part of any FMU).
 */
#include <stddef.h>

typedef int (*set_real_fn)(void *, const unsigned int *, size_t, const double *);
typedef int (*do_step_fn)(void *, double, double, int);
typedef int (*get_real_fn)(void *, const unsigned int *, size_t, double *);

/* in_rows: 0 = no inputs, 1 = set once before the first step, m = one row per step.
 * Returns 0, or 1/2/3 when fmi2SetReal/fmi2DoStep/fmi2GetReal returned an error status
 * (> fmi2Warning) at step *at, with that status in *status. */
int inertest_step_block(void *comp, void *set_p, void *step_p, void *get_p,
                        const unsigned int *in_vr, size_t n_in, const double *in, size_t in_rows,
                        const unsigned int *out_vr, size_t n_out, double *out,
                        double t0, double h, size_t m, size_t *at, int *status)
{
    set_real_fn set_real = (set_real_fn)set_p;
    do_step_fn do_step = (do_step_fn)step_p;
    get_real_fn get_real = (get_real_fn)get_p;
    int st;
    for (size_t j = 0; j < m; ++j) {
        *at = j;
        if (in_rows == m || (in_rows == 1 && j == 0)) {
            st = set_real(comp, in_vr, n_in, in + (in_rows == m ? j * n_in : 0));
            if (st > 1) { *status = st; return 1; }
        }
        st = do_step(comp, t0 + (double)j * h, h, 1);
        if (st > 1) { *status = st; return 2; }
        st = get_real(comp, out_vr, n_out, out + j * n_out);
        if (st > 1) { *status = st; return 3; }
    }
    return 0;
}
