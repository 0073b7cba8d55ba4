/* eyebench.paper._small: the paper's kernels for small calls (one robot image, one DLT).
 *
 * The public functions of eyebench.paper call these for inputs of up to a few thousand points,
 * where numpy's fixed cost per operation (0.5-1 us) outweighs the arithmetic. Each kernel
 * computes what the readable numpy form computes, with the same equations and the same failure
 * tests (the tolerances are arguments, passed by the Python side from its named constants):
 *
 *   triangulate      eq. (3-2): fixed.triangulation_equations + the cheirality test of
 *                    fixed.triangulate
 *   backproject      eye_in_hand.pixel_to_base_matrix (mu T1 T2 T3 D, or eq. 2-1) +
 *                    eye_in_hand.corrected_ray_cut
 *   dlt              eq. (3-1): fixed.dlt_equations, for each of T calibrations
 *
 * Arrays are read and written through the buffer protocol: C-contiguous float64 ("d"), the
 * per-item failure codes uint8 ("B"); the outputs are allocated by the caller. Every kernel
 * returns an int status:
 *
 *   -1  an input is not a C-contiguous float64 array of the expected shape, or holds a NaN or an
 *       infinity (or, for the DLT, a magnitude outside [SAFE_MIN, SAFE_MAX]): nothing was
 *       written; the caller takes the checked numpy path, which raises the usual ValueError
 *    0  every item succeeded (and its output is finite)
 *    1  some item failed: its code says why (the caller builds its masks and messages)
 *
 * Build flags: -O2 -ffp-contract=off (no FMA contraction, no -march, no fast-math), so that the
 * results do not depend on the CPU.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define UNSUITABLE -1
#define ALL_OK 0
#define SOME_FAILED 1

/* Per-point codes of triangulate and backproject (exclusive, in the order of the messages). */
#define CODE_PARALLEL 1
#define CODE_BEHIND 2
#define CODE_OVERFLOW 3

/* Per-calibration bits of the DLT (the four masks of fixed.dlt_equations). */
#define DLT_COPLANAR 1
#define DLT_RANK_DEFICIENT 2
#define DLT_ORIGIN_ON_PLANE 4
#define DLT_OVERFLOW 8

/* The DLT's QR is unscaled arithmetic (LAPACK's scales its norms): calibrations with a nonzero
 * |coordinate| outside this range go to the numpy path, so that no product of two inputs, or
 * square of a product, over- or underflows here. */
#define SAFE_MAX 1e60
#define SAFE_MIN 1e-60

/* ------------------------------------------------------------------------------------------- */
/* buffers                                                                                      */
/* ------------------------------------------------------------------------------------------- */

/* Get a C-contiguous buffer of `format` ("d" or "B") with `ndim` dimensions (ndim < 0: at least
 * -ndim) whose trailing sizes are `shape` (-1: any). Returns 1 with the view held, or 0 with
 * no view held and no error set. */
static int
get_buffer(PyObject *obj, Py_buffer *view, const char *format, int ndim, const Py_ssize_t *shape,
           int nshape, int writable)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) != 0) {
        PyErr_Clear();
        return 0;
    }
    int ok = view->format != NULL && strcmp(view->format, format) == 0 &&
             view->itemsize == (format[0] == 'd' ? 8 : 1);
    if (ok) {
        ok = ndim >= 0 ? view->ndim == ndim : view->ndim >= -ndim;
    }
    for (int i = 0; ok && i < nshape; i++) {
        Py_ssize_t want = shape[nshape - 1 - i];
        if (want >= 0 && view->shape[view->ndim - 1 - i] != want) {
            ok = 0;
        }
    }
    if (!ok) {
        PyBuffer_Release(view);
    }
    return ok;
}

static void
release(Py_buffer *views, int n)
{
    for (int i = 0; i < n; i++) {
        PyBuffer_Release(&views[i]);
    }
}

static int
all_finite(const double *a, Py_ssize_t n)
{
    for (Py_ssize_t i = 0; i < n; i++) {
        if (!isfinite(a[i])) {
            return 0;
        }
    }
    return 1;
}

/* every entry finite, and zero or of a magnitude in [SAFE_MIN, SAFE_MAX] */
static int
all_safe(const double *a, Py_ssize_t n)
{
    for (Py_ssize_t i = 0; i < n; i++) {
        double m = fabs(a[i]);
        if (!(m <= SAFE_MAX) || (m != 0.0 && m < SAFE_MIN)) {
            return 0;
        }
    }
    return 1;
}

static int
as_double(PyObject *obj, double *out)
{
    if (!PyFloat_Check(obj)) {
        return 0;
    }
    *out = PyFloat_AS_DOUBLE(obj);
    return 1;
}

/* ------------------------------------------------------------------------------------------- */
/* triangulation, eq. (3-2)                                                                     */
/* ------------------------------------------------------------------------------------------- */

/* fixed._orientation: the sign of det P[:, :3] from the 3x3 expansion, rescaled when the
 * products over- or underflow (|det| < rescale_below) */
static double
orientation(const double *P, double rescale_below)
{
    double a = P[0], b = P[1], c = P[2], d = P[4], e = P[5], f = P[6], g = P[8], h = P[9],
           i = P[10];
    double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    if (!isfinite(det) || fabs(det) < rescale_below) {
        double m = 0.0;
        const double v[9] = {a, b, c, d, e, f, g, h, i};
        for (int k = 0; k < 9; k++) {
            if (fabs(v[k]) > m) {
                m = fabs(v[k]);
            }
        }
        if (m == 0.0) {
            m = 1.0;
        }
        a /= m, b /= m, c /= m, d /= m, e /= m, f /= m, g /= m, h /= m, i /= m;
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    }
    return (double)(det > 0) - (double)(det < 0);
}

/* triangulate(P1, P2, uv1, uv2, out, code, parallel_det_tol, rescale_below) -> status
 *
 * P1, P2 (3, 4); uv1, uv2 (N, 2); out (N, 3) written; code (N,) uint8 written: 0 ok,
 * CODE_PARALLEL (det <= parallel_det_tol, or NaN), CODE_BEHIND (not in front of both cameras),
 * CODE_OVERFLOW (a coordinate not finite). */
static PyObject *
small_triangulate(PyObject *Py_UNUSED(self), PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 8) {
        PyErr_SetString(PyExc_TypeError, "triangulate: expected 8 arguments");
        return NULL;
    }
    double tol, rescale_below;
    if (!as_double(args[6], &tol) || !as_double(args[7], &rescale_below)) {
        PyErr_SetString(PyExc_TypeError, "triangulate: the tolerances must be floats");
        return NULL;
    }
    Py_buffer v[6];
    const Py_ssize_t s34[2] = {3, 4}, sN2[2] = {-1, 2};
    if (!get_buffer(args[0], &v[0], "d", 2, s34, 2, 0)) {
        return PyLong_FromLong(UNSUITABLE);
    }
    if (!get_buffer(args[1], &v[1], "d", 2, s34, 2, 0)) {
        release(v, 1);
        return PyLong_FromLong(UNSUITABLE);
    }
    if (!get_buffer(args[2], &v[2], "d", 2, sN2, 2, 0)) {
        release(v, 2);
        return PyLong_FromLong(UNSUITABLE);
    }
    Py_ssize_t n = v[2].shape[0];
    const Py_ssize_t uv_shape[2] = {n, 2}, out_shape[2] = {n, 3}, code_shape[1] = {n};
    if (!get_buffer(args[3], &v[3], "d", 2, uv_shape, 2, 0)) {
        release(v, 3);
        return PyLong_FromLong(UNSUITABLE);
    }
    if (!get_buffer(args[4], &v[4], "d", 2, out_shape, 2, 1)) {
        release(v, 4);
        return PyLong_FromLong(UNSUITABLE);
    }
    if (!get_buffer(args[5], &v[5], "B", 1, code_shape, 1, 1)) {
        release(v, 5);
        return PyLong_FromLong(UNSUITABLE);
    }
    const double *A = v[0].buf, *B = v[1].buf, *uv1 = v[2].buf, *uv2 = v[3].buf;
    double *out = v[4].buf;
    unsigned char *code = v[5].buf;
    if (!all_finite(A, 12) || !all_finite(B, 12) || !all_finite(uv1, 2 * n) ||
        !all_finite(uv2, 2 * n)) {
        release(v, 6);
        return PyLong_FromLong(UNSUITABLE);
    }
    /* the rows of (3-2), (p_r1, p_r2, p_r3, -f_r) = first_r - third_r * image_r:
     *   (a_1j) - (a_3j) x',  (a_2j) - (a_3j) y',  (b_1j) - (b_3j) x'',  (b_2j) - (b_3j) y'' */
    const double *first[4] = {A, A + 4, B, B + 4};
    const double *third[4] = {A + 8, A + 8, B + 8, B + 8};
    /* cheirality: in front iff orientation(P) * (P[2] . X) > 0 */
    double o1 = orientation(A, rescale_below), o2 = orientation(B, rescale_below);
    const double depth1[4] = {o1 * A[8], o1 * A[9], o1 * A[10], o1 * A[11]};
    const double depth2[4] = {o2 * B[8], o2 * B[9], o2 * B[10], o2 * B[11]};
    static const int next[3] = {1, 2, 0}, after[3] = {2, 0, 1};
    int failed = 0;
    for (Py_ssize_t p = 0; p < n; p++) {
        const double image[4] = {uv1[2 * p], uv1[2 * p + 1], uv2[2 * p], uv2[2 * p + 1]};
        double r[4][4];
        for (int e = 0; e < 4; e++) {
            for (int j = 0; j < 4; j++) {
                r[e][j] = first[e][j] - third[e][j] * image[e];
            }
        }
        /* column equilibration: unit columns of P */
        double s[3];
        for (int j = 0; j < 3; j++) {
            double ss = r[0][j] * r[0][j];
            ss += r[1][j] * r[1][j];
            ss += r[2][j] * r[2][j];
            ss += r[3][j] * r[3][j];
            s[j] = 1.0 / sqrt(ss);
        }
        for (int e = 0; e < 4; e++) {
            for (int j = 0; j < 3; j++) {
                r[e][j] *= s[j];
            }
        }
        /* G = [P | -F]^T [P | -F]: the normal matrix P^T P and -P^T F */
        double G[3][4];
        for (int a = 0; a < 3; a++) {
            for (int b = 0; b < 4; b++) {
                double g = r[0][a] * r[0][b];
                g += r[1][a] * r[1][b];
                g += r[2][a] * r[2][b];
                g += r[3][a] * r[3][b];
                G[a][b] = g;
            }
        }
        /* the adjugate: the cofactors C of P^T P, det, and V = C P^T F * s / det */
        double C[3][3];
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) {
                C[i][j] = G[next[i]][next[j]] * G[after[i]][after[j]] -
                          G[next[i]][after[j]] * G[after[i]][next[j]];
            }
        }
        double det = G[0][0] * C[0][0];
        det += G[0][1] * C[0][1];
        det += G[0][2] * C[0][2];
        const double PtF[3] = {-G[0][3], -G[1][3], -G[2][3]};
        double X[3];
        for (int i = 0; i < 3; i++) {
            double x = C[i][0] * PtF[0];
            x += C[i][1] * PtF[1];
            x += C[i][2] * PtF[2];
            X[i] = x * (s[i] / det);
            out[3 * p + i] = X[i];
        }
        unsigned char c = 0;
        if (!(det > tol)) {
            c = CODE_PARALLEL;
        }
        else {
            double w1 = X[0] * depth1[0] + X[1] * depth1[1] + X[2] * depth1[2] + depth1[3];
            double w2 = X[0] * depth2[0] + X[1] * depth2[1] + X[2] * depth2[2] + depth2[3];
            if (!(w1 > 0 && w2 > 0)) {
                c = CODE_BEHIND;
            }
            else if (!(isfinite(X[0]) && isfinite(X[1]) && isfinite(X[2]))) {
                c = CODE_OVERFLOW;
            }
        }
        code[p] = c;
        failed |= c != 0;
    }
    release(v, 6);
    return PyLong_FromLong(failed ? SOME_FAILED : ALL_OK);
}

/* ------------------------------------------------------------------------------------------- */
/* corrected back-projection: the camera chain and the ray cut                                  */
/* ------------------------------------------------------------------------------------------- */

static void
matmul(int n, int m, int l, const double *a, const double *b, double *c)
{
    /* c (n, l) = a (n, m) b (m, l), row-major */
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < l; j++) {
            double x = a[i * m] * b[j];
            for (int k = 1; k < m; k++) {
                x += a[i * m + k] * b[k * l + j];
            }
            c[i * l + j] = x;
        }
    }
}

static PyObject *str_theta, *str_phi, *str_psi, *str_lens, *str_f, *str_Ku, *str_Kv, *str_u0,
    *str_v0;

/* The float attribute `name` of `cam`; 0 (no error set) when missing or not a float. */
static int
camera_field(PyObject *cam, PyObject *name, double *out)
{
    PyObject *x = PyObject_GetAttr(cam, name);
    if (x == NULL) {
        PyErr_Clear();
        return 0;
    }
    int ok = as_double(x, out);
    Py_DECREF(x);
    return ok;
}

/* eye_in_hand.pixel_to_base_matrix of a PaperCamera's fields, M (4, 4) row-major. */
static int
camera_chain(PyObject *cam, int psi_zero, double *M, double *lens, double *f)
{
    double theta, phi, psi, Ku, Kv, u0, v0;
    if (!camera_field(cam, str_theta, &theta) || !camera_field(cam, str_phi, &phi) ||
        !camera_field(cam, str_psi, &psi) || !camera_field(cam, str_f, f) ||
        !camera_field(cam, str_Ku, &Ku) || !camera_field(cam, str_Kv, &Kv) ||
        !camera_field(cam, str_u0, &u0) || !camera_field(cam, str_v0, &v0)) {
        return 0;
    }
    PyObject *t = PyObject_GetAttr(cam, str_lens);
    if (t == NULL) {
        PyErr_Clear();
        return 0;
    }
    int ok = PyTuple_Check(t) && PyTuple_GET_SIZE(t) == 3;
    for (int i = 0; ok && i < 3; i++) {
        ok = as_double(PyTuple_GET_ITEM(t, i), &lens[i]);
    }
    Py_DECREF(t);
    if (!ok) {
        return 0;
    }
    double ct = cos(theta), st = sin(theta), cp = cos(phi), sp = sin(phi);
    double xl = lens[0], yl = lens[1], zl = lens[2];
    if (psi_zero) {
        /* eq. (2-1) entry by entry, as eye_in_hand.eq_2_1 */
        const double E[16] = {
            ct / Ku, -st * cp, st * sp / Kv, -u0 / Ku * ct - v0 / Kv * st * sp + xl,
            st / Ku, ct * cp, -ct * sp / Kv, -u0 / Ku * st - v0 / Kv * (-ct * sp) + yl,
            0.0, sp, cp / Kv, -v0 / Kv * cp + zl,
            0.0, 0.0, 0.0, 1.0};
        memcpy(M, E, sizeof E);
        return 1;
    }
    /* mu T1(theta) T2(phi) T3(psi) D, the matrices as printed (eye_in_hand._T1 .. _T3) */
    double cs = cos(psi), ss = sin(psi);
    const double T1[9] = {ct, -st, 0.0, st, ct, 0.0, 0.0, 0.0, 1.0};
    const double T2[9] = {1.0, 0.0, 0.0, 0.0, cp, -sp, 0.0, sp, cp};
    const double T3[9] = {cs, 0.0, -ss, 0.0, 1.0, 0.0, ss, 0.0, cs};
    double T12[9], T123[9];
    matmul(3, 3, 3, T1, T2, T12);
    matmul(3, 3, 3, T12, T3, T123);
    double H[16] = {0.0}, mu[16] = {0.0}, MH[16];
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            H[4 * i + j] = T123[3 * i + j];
        }
        mu[5 * i] = 1.0;
        mu[4 * i + 3] = lens[i];
    }
    H[15] = mu[15] = 1.0;
    const double D[16] = {1.0 / Ku, 0.0, 0.0, -u0 / Ku, 0.0, 1.0, 0.0, 0.0,
                          0.0, 0.0, 1.0 / Kv, -v0 / Kv, 0.0, 0.0, 0.0, 1.0};
    matmul(4, 4, 4, mu, H, MH);
    matmul(4, 4, 4, MH, D, M);
    return 1;
}

/* backproject(cam, psi_zero, uv, k, value, out, code, parallel_tol) -> status
 *
 * cam a PaperCamera (its float fields are read); uv (N, 2); k 0, 1, 2; value a float or an
 * (N,) float64 array; out (N, 3) and code (N,) uint8 written: 0 ok, CODE_PARALLEL
 * (d_k^2 <= tol^2 |d|^2), CODE_BEHIND (not t > 0), CODE_OVERFLOW. */
static PyObject *
small_backproject(PyObject *Py_UNUSED(self), PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 8) {
        PyErr_SetString(PyExc_TypeError, "backproject: expected 8 arguments");
        return NULL;
    }
    int psi_zero = PyObject_IsTrue(args[1]);
    long k = PyLong_AsLong(args[3]);
    double tol;
    if (psi_zero < 0 || (k == -1 && PyErr_Occurred())) {
        return NULL;
    }
    if (k < 0 || k > 2 || !as_double(args[7], &tol)) {
        PyErr_SetString(PyExc_TypeError, "backproject: bad axis or tolerance");
        return NULL;
    }
    double M[16], lens[3], f;
    if (!camera_chain(args[0], psi_zero, M, lens, &f)) {
        return PyLong_FromLong(UNSUITABLE);
    }
    Py_buffer v[4];
    const Py_ssize_t sN2[2] = {-1, 2};
    if (!get_buffer(args[2], &v[0], "d", 2, sN2, 2, 0)) {
        return PyLong_FromLong(UNSUITABLE);
    }
    Py_ssize_t n = v[0].shape[0];
    const Py_ssize_t out_shape[2] = {n, 3}, n_shape[1] = {n};
    double scalar = 0.0;
    const double *values = NULL;
    int held = 1;
    if (!as_double(args[4], &scalar)) {
        if (!get_buffer(args[4], &v[held], "d", 1, n_shape, 1, 0)) {
            release(v, held);
            return PyLong_FromLong(UNSUITABLE);
        }
        values = v[held].buf;
        held++;
    }
    if (!get_buffer(args[5], &v[held], "d", 2, out_shape, 2, 1)) {
        release(v, held);
        return PyLong_FromLong(UNSUITABLE);
    }
    double *out = v[held++].buf;
    if (!get_buffer(args[6], &v[held], "B", 1, n_shape, 1, 1)) {
        release(v, held);
        return PyLong_FromLong(UNSUITABLE);
    }
    unsigned char *code = v[held++].buf;
    const double *uv = v[0].buf;
    if (!all_finite(uv, 2 * n) || !(values ? all_finite(values, n) : isfinite(scalar))) {
        release(v, held);
        return PyLong_FromLong(UNSUITABLE);
    }
    /* the ray direction d = A (u, v, 1): the columns u, v and (f, 1) of M, less the lens */
    double Am[3][3];
    for (int i = 0; i < 3; i++) {
        Am[i][0] = M[4 * i];
        Am[i][1] = M[4 * i + 2];
        Am[i][2] = f * M[4 * i + 1] + M[4 * i + 3] - lens[i];
    }
    double tol2 = tol * tol;
    int failed = 0;
    for (Py_ssize_t p = 0; p < n; p++) {
        double u = uv[2 * p], w = uv[2 * p + 1];
        double value = values ? values[p] : scalar;
        double d[3];
        for (int i = 0; i < 3; i++) {
            d[i] = u * Am[i][0] + w * Am[i][1] + Am[i][2];
        }
        /* the ray L + t d meets the plane axis_k = value at t */
        double t = (value - lens[k]) / d[k];
        double X[3];
        for (int i = 0; i < 3; i++) {
            X[i] = lens[i] + t * d[i];
        }
        X[k] = value;
        out[3 * p] = X[0];
        out[3 * p + 1] = X[1];
        out[3 * p + 2] = X[2];
        unsigned char c = 0;
        double dd = d[0] * d[0];
        dd += d[1] * d[1];
        dd += d[2] * d[2];
        if (d[k] * d[k] <= tol2 * dd) {
            c = CODE_PARALLEL;
        }
        else if (!(t > 0)) {
            c = CODE_BEHIND;
        }
        else if (!(isfinite(X[0]) && isfinite(X[1]) && isfinite(X[2]))) {
            c = CODE_OVERFLOW;
        }
        code[p] = c;
        failed |= c != 0;
    }
    release(v, held);
    return PyLong_FromLong(failed ? SOME_FAILED : ALL_OK);
}

/* ------------------------------------------------------------------------------------------- */
/* the DLT, eq. (3-1)                                                                           */
/* ------------------------------------------------------------------------------------------- */

/* ||x||, unscaled unless the sum of squares leaves the safe range */
static double
norm2(const double *x, Py_ssize_t m)
{
    double ss = 0.0;
    for (Py_ssize_t i = 0; i < m; i++) {
        ss += x[i] * x[i];
    }
    if (ss == 0.0 || (ss > 1e-250 && ss < 1e250)) {
        return sqrt(ss);
    }
    double scale = 0.0;
    for (Py_ssize_t i = 0; i < m; i++) {
        scale = fmax(scale, fabs(x[i]));
    }
    if (scale == 0.0 || !isfinite(scale)) {
        return scale;
    }
    ss = 0.0;
    for (Py_ssize_t i = 0; i < m; i++) {
        double y = x[i] / scale;
        ss += y * y;
    }
    return scale * sqrt(ss);
}

/* A Householder reflection H = I - tau v v^T (v[0] = 1) with H x = (beta, 0, ..., 0), as
 * LAPACK's dlarfg: x[0] becomes beta, x[1:] becomes v[1:]; tau = 0 when x[1:] is zero. */
static double
householder(double *x, Py_ssize_t m)
{
    double alpha = x[0];
    double xnorm = m > 1 ? norm2(x + 1, m - 1) : 0.0;
    if (xnorm == 0.0) {
        return 0.0;
    }
    double beta = -copysign(hypot(alpha, xnorm), alpha);
    double tau = (beta - alpha) / beta;
    double scal = 1.0 / (alpha - beta);
    for (Py_ssize_t i = 1; i < m; i++) {
        x[i] *= scal;
    }
    x[0] = beta;
    return tau;
}

/* apply H = I - tau v v^T (v = (1, x[1:]) of length m) to the column y of length m */
static void
reflect(const double *v, double tau, double *y, Py_ssize_t m)
{
    double s = y[0];
    for (Py_ssize_t i = 1; i < m; i++) {
        s += v[i] * y[i];
    }
    s *= tau;
    y[0] -= s;
    for (Py_ssize_t i = 1; i < m; i++) {
        y[i] -= s * v[i];
    }
}

/* Householder QR, in place, of the first `ncols` of the columns of W (column-major, `m` rows,
 * column c at W + c * m), the reflections applied to all `total` columns. */
static void
qr_columns(double *W, Py_ssize_t m, int ncols, int total)
{
    for (int j = 0; j < ncols; j++) {
        double *x = W + j * m + j;
        double tau = householder(x, m - j);
        if (tau == 0.0) {
            continue;
        }
        for (int c = j + 1; c < total; c++) {
            reflect(x, tau, W + c * m + j, m - j);
        }
    }
}

/* The singular values of a 3x3 matrix (row-major), by one-sided Jacobi rotations of its
 * columns, sorted largest first. */
static void
singular_values_3x3(const double *R, double *sv)
{
    double a[3][3]; /* a[c] is column c */
    for (int i = 0; i < 3; i++) {
        for (int c = 0; c < 3; c++) {
            a[c][i] = R[3 * i + c];
        }
    }
    for (int sweep = 0; sweep < 60; sweep++) {
        int rotated = 0;
        for (int p = 0; p < 2; p++) {
            for (int q = p + 1; q < 3; q++) {
                double alpha = 0.0, beta = 0.0, gamma = 0.0;
                for (int i = 0; i < 3; i++) {
                    alpha += a[p][i] * a[p][i];
                    beta += a[q][i] * a[q][i];
                    gamma += a[p][i] * a[q][i];
                }
                if (gamma == 0.0 || fabs(gamma) <= DBL_EPSILON * sqrt(alpha) * sqrt(beta)) {
                    continue;
                }
                rotated = 1;
                double zeta = (beta - alpha) / (2.0 * gamma);
                double t = fabs(zeta) > 1e150
                               ? 0.5 / zeta
                               : copysign(1.0, zeta) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double c = 1.0 / sqrt(1.0 + t * t), s = c * t;
                for (int i = 0; i < 3; i++) {
                    double x = a[p][i], y = a[q][i];
                    a[p][i] = c * x - s * y;
                    a[q][i] = s * x + c * y;
                }
            }
        }
        if (!rotated) {
            break;
        }
    }
    for (int c = 0; c < 3; c++) {
        sv[c] = norm2(a[c], 3);
    }
    for (int i = 0; i < 2; i++) { /* sort descending */
        for (int j = 0; j < 2 - i; j++) {
            if (sv[j] < sv[j + 1]) {
                double t = sv[j];
                sv[j] = sv[j + 1];
                sv[j + 1] = t;
            }
        }
    }
}

static int
compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One calibration, as fixed.dlt_equations: P (12, row-major 3x4), returns the failure bits.
 * `W` is scratch of 12 n + 8 (n - 4) doubles, `depth` of n. */
static unsigned char
dlt_one(const double *X, const double *uv, Py_ssize_t n, double coplanar_tol,
        double origin_depth_tol, double rank_tol, double *W, double *depth, double *P)
{
    /* (3-1) with t eliminated and a34 = 1; the unknowns a14 a11 a12 a13 | a24 a21 a22 a23 |
     * a31 a32 a33 | b. The rows of u (the first equation) have the columns 1, x, y, z in the
     * first group and zeros in the second; the rows of v the reverse, with the same entries:
     * the four reflections of these columns are the same for both, so they are computed once,
     * on the N x 12 matrix [1 X | -u X, u | -v X, v] (column-major). Then the two remaining
     * (N - 4) x 4 blocks of a31 a32 a33 | b, stacked, take the last three reflections. R is the
     * R of the 2N x 12 system (up to the signs of its rows, which R a = c does not see). */
    for (Py_ssize_t i = 0; i < n; i++) {
        double x = X[3 * i], y = X[3 * i + 1], z = X[3 * i + 2];
        double u = uv[2 * i], v = uv[2 * i + 1];
        W[i] = 1.0;
        W[n + i] = x;
        W[2 * n + i] = y;
        W[3 * n + i] = z;
        W[4 * n + i] = -u * x;
        W[5 * n + i] = -u * y;
        W[6 * n + i] = -u * z;
        W[7 * n + i] = u;
        W[8 * n + i] = -v * x;
        W[9 * n + i] = -v * y;
        W[10 * n + i] = -v * z;
        W[11 * n + i] = v;
    }
    qr_columns(W, n, 4, 12);
    Py_ssize_t m = n - 4, m2 = 2 * m;
    double *Z = W + 12 * n; /* (2 (N - 4)) x 4, column-major */
    for (int c = 0; c < 4; c++) {
        memcpy(Z + c * m2, W + (4 + c) * n + 4, m * sizeof(double));
        memcpy(Z + c * m2 + m, W + (8 + c) * n + 4, m * sizeof(double));
    }
    qr_columns(Z, m2, 3, 4);
    /* R (11 x 11) and c (11) of [A | b] = Q [R | c] */
    double R[11][11] = {{0.0}}, c[11];
    for (int i = 0; i < 4; i++) {
        for (int j = i; j < 4; j++) {
            R[i][j] = R[4 + i][4 + j] = W[j * n + i];
        }
        for (int j = 0; j < 3; j++) {
            R[i][8 + j] = W[(4 + j) * n + i];
            R[4 + i][8 + j] = W[(8 + j) * n + i];
        }
        c[i] = W[7 * n + i];
        c[4 + i] = W[11 * n + i];
    }
    for (int i = 0; i < 3; i++) {
        for (int j = i; j < 3; j++) {
            R[8 + i][8 + j] = Z[j * m2 + i];
        }
        c[8 + i] = Z[3 * m2 + i];
    }
    double dmin = INFINITY, dmax = 0.0;
    for (int i = 0; i < 11; i++) {
        double d = fabs(R[i][i]);
        dmin = fmin(dmin, d);
        dmax = fmax(dmax, d);
    }
    int rank_deficient = dmin <= rank_tol * dmax;
    /* R[1:4, 1:4] is the R of the points less their mean, with the same singular values */
    const double R3[9] = {R[1][1], R[1][2], R[1][3], 0.0, R[2][2], R[2][3], 0.0, 0.0, R[3][3]};
    double sv[3];
    singular_values_3x3(R3, sv);
    int coplanar = sv[2] <= coplanar_tol * sv[0];
    int bad = coplanar || rank_deficient;
    double a[11] = {0.0};
    if (!bad) { /* R a = c by back substitution */
        for (int i = 10; i >= 0; i--) {
            double s = c[i];
            for (int j = i + 1; j < 11; j++) {
                s -= R[i][j] * a[j];
            }
            a[i] = s / R[i][i];
        }
    }
    /* P = [[a11 .. a14], [a21 .. a24], [a31, a32, a33, 1]] */
    static const int unknowns[11] = {1, 2, 3, 0, 5, 6, 7, 4, 8, 9, 10};
    for (int i = 0; i < 11; i++) {
        P[i] = a[unknowns[i]];
    }
    P[11] = 1.0;
    unsigned char bits = (coplanar ? DLT_COPLANAR : 0) | (rank_deficient ? DLT_RANK_DEFICIENT : 0);
    if (bad) {
        return bits;
    }
    /* t = a31 x + a32 y + a33 z + 1, each point's depth in units of the origin's: the origin
     * lies on the principal plane when the median |t| is at least 1 / origin_depth_tol (the
     * largest |t| bounds the median, so the median is only needed when it is large) */
    double tmax = 0.0;
    for (Py_ssize_t i = 0; i < n; i++) {
        depth[i] = fabs(X[3 * i] * P[8] + X[3 * i + 1] * P[9] + X[3 * i + 2] * P[10] + 1.0);
        tmax = fmax(tmax, depth[i]);
    }
    if (tmax * origin_depth_tol >= 1.0) {
        qsort(depth, (size_t)n, sizeof(double), compare_doubles);
        double median = n % 2 ? depth[n / 2] : (depth[n / 2 - 1] + depth[n / 2]) / 2.0;
        if (median * origin_depth_tol >= 1.0) {
            return bits | DLT_ORIGIN_ON_PLANE;
        }
    }
    if (!all_finite(P, 12)) {
        bits |= DLT_OVERFLOW;
    }
    return bits;
}

/* dlt(points, uv, P, code, coplanar_tol, origin_depth_tol, rank_tol) -> status
 *
 * points (..., N, 3) and uv (..., N, 2), N >= 6, the same leading axes (T calibrations in
 * all); P (T * 12 doubles, C order) and code (T,) uint8 written, the bits DLT_*. */
static PyObject *
small_dlt(PyObject *Py_UNUSED(self), PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError, "dlt: expected 7 arguments");
        return NULL;
    }
    double coplanar_tol, origin_depth_tol, rank_tol;
    if (!as_double(args[4], &coplanar_tol) || !as_double(args[5], &origin_depth_tol) ||
        !as_double(args[6], &rank_tol)) {
        PyErr_SetString(PyExc_TypeError, "dlt: the tolerances must be floats");
        return NULL;
    }
    Py_buffer v[4];
    const Py_ssize_t s3[1] = {3};
    if (!get_buffer(args[0], &v[0], "d", -2, s3, 1, 0)) {
        return PyLong_FromLong(UNSUITABLE);
    }
    int ndim = v[0].ndim;
    Py_ssize_t n = v[0].shape[ndim - 2], trials = 1;
    Py_ssize_t uv_shape[64];
    if (ndim > 64 || n < 6) {
        release(v, 1);
        return PyLong_FromLong(UNSUITABLE);
    }
    for (int i = 0; i < ndim - 2; i++) {
        trials *= v[0].shape[i];
        uv_shape[i] = v[0].shape[i];
    }
    uv_shape[ndim - 2] = n;
    uv_shape[ndim - 1] = 2;
    if (!get_buffer(args[1], &v[1], "d", ndim, uv_shape, ndim, 0)) {
        release(v, 1);
        return PyLong_FromLong(UNSUITABLE);
    }
    const Py_ssize_t s_trials[1] = {trials};
    if (!get_buffer(args[2], &v[2], "d", -1, NULL, 0, 1)) {
        release(v, 2);
        return PyLong_FromLong(UNSUITABLE);
    }
    if (v[2].len != trials * 12 * (Py_ssize_t)sizeof(double)) {
        release(v, 3);
        return PyLong_FromLong(UNSUITABLE);
    }
    if (!get_buffer(args[3], &v[3], "B", 1, s_trials, 1, 1)) {
        release(v, 3);
        return PyLong_FromLong(UNSUITABLE);
    }
    const double *points = v[0].buf, *uv = v[1].buf;
    double *P = v[2].buf;
    unsigned char *code = v[3].buf;
    if (!all_safe(points, trials * n * 3) || !all_safe(uv, trials * n * 2)) {
        release(v, 4);
        return PyLong_FromLong(UNSUITABLE);
    }
    double stack[12 * 100 + 8 * 96 + 100];
    double *W = stack;
    size_t need = (size_t)(12 * n + 8 * (n - 4) + n);
    if (need > sizeof stack / sizeof stack[0]) {
        W = PyMem_Malloc(need * sizeof(double));
        if (W == NULL) {
            release(v, 4);
            return PyErr_NoMemory();
        }
    }
    double *depth = W + 12 * n + 8 * (n - 4);
    int failed = 0;
    for (Py_ssize_t t = 0; t < trials; t++) {
        code[t] = dlt_one(points + t * n * 3, uv + t * n * 2, n, coplanar_tol, origin_depth_tol,
                          rank_tol, W, depth, P + 12 * t);
        failed |= code[t] != 0;
    }
    if (W != stack) {
        PyMem_Free(W);
    }
    release(v, 4);
    return PyLong_FromLong(failed ? SOME_FAILED : ALL_OK);
}

/* ------------------------------------------------------------------------------------------- */

static PyMethodDef methods[] = {
    {"triangulate", (PyCFunction)(void (*)(void))small_triangulate, METH_FASTCALL,
     "triangulate(P1, P2, uv1, uv2, out, code, parallel_det_tol, rescale_below) -> status"},
    {"backproject", (PyCFunction)(void (*)(void))small_backproject, METH_FASTCALL,
     "backproject(cam, psi_zero, uv, k, value, out, code, parallel_tol) -> status"},
    {"dlt", (PyCFunction)(void (*)(void))small_dlt, METH_FASTCALL,
     "dlt(points, uv, P, code, coplanar_tol, origin_depth_tol, rank_tol) -> status"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    "eyebench.paper._small",
    "The paper's kernels for small calls, in C (see the comment at the top of _small.c).",
    -1,
    methods,
    NULL,
    NULL,
    NULL,
    NULL,
};

PyMODINIT_FUNC
PyInit__small(void)
{
    PyObject *names[9];
    const char *spelled[9] = {"theta", "phi", "psi", "lens", "f", "Ku", "Kv", "u0", "v0"};
    for (int i = 0; i < 9; i++) {
        names[i] = PyUnicode_InternFromString(spelled[i]);
        if (names[i] == NULL) {
            return NULL;
        }
    }
    str_theta = names[0], str_phi = names[1], str_psi = names[2], str_lens = names[3];
    str_f = names[4], str_Ku = names[5], str_Kv = names[6], str_u0 = names[7];
    str_v0 = names[8];
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) {
        return NULL;
    }
    if (PyModule_AddIntConstant(m, "UNSUITABLE", UNSUITABLE) ||
        PyModule_AddIntConstant(m, "ALL_OK", ALL_OK) ||
        PyModule_AddIntConstant(m, "SOME_FAILED", SOME_FAILED) ||
        PyModule_AddIntConstant(m, "CODE_PARALLEL", CODE_PARALLEL) ||
        PyModule_AddIntConstant(m, "CODE_BEHIND", CODE_BEHIND) ||
        PyModule_AddIntConstant(m, "CODE_OVERFLOW", CODE_OVERFLOW) ||
        PyModule_AddIntConstant(m, "DLT_COPLANAR", DLT_COPLANAR) ||
        PyModule_AddIntConstant(m, "DLT_RANK_DEFICIENT", DLT_RANK_DEFICIENT) ||
        PyModule_AddIntConstant(m, "DLT_ORIGIN_ON_PLANE", DLT_ORIGIN_ON_PLANE) ||
        PyModule_AddIntConstant(m, "DLT_OVERFLOW", DLT_OVERFLOW)) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
