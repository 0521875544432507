/* Exact LTI step: scalar formula, Putzer's form, decayed particular solution or the augmented matrix
 * exponential (the branches and why in lti.h). */
#include "lti.h"

#include <math.h>
#include <string.h>

/* augmented order: the state, then a ramp and a constant per forcing component (each forcing
 * component its own pair of columns, scaled by its own size: a large b0[0] does not round away a
 * small b0[1], e.g. DriveMotor U/L = 8e16 against tauFlange/J = 2e-14) */
#define NA (3 * LTI_MAX_ORDER)

static void mat_mul(int n, double a[NA][NA], double b[NA][NA], double c[NA][NA]) {
    double t[NA][NA];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++) s += a[i][k] * b[k][j];
            t[i][j] = s;
        }
    memcpy(c, t, sizeof t);
}

/* Solves P X = Q in place (Q becomes X) by Gaussian elimination with partial pivoting.
 * P = V - U of the Pade approximant is well conditioned for a scaled norm <= 0.95. */
static void mat_solve(int n, double p[NA][NA], double q[NA][NA]) {
    for (int col = 0; col < n; col++) {
        int piv = col;
        for (int r = col + 1; r < n; r++)
            if (fabs(p[r][col]) > fabs(p[piv][col])) piv = r;
        if (piv != col)
            for (int j = 0; j < n; j++) {
                double t = p[col][j];
                p[col][j] = p[piv][j], p[piv][j] = t;
                t = q[col][j];
                q[col][j] = q[piv][j], q[piv][j] = t;
            }
        for (int r = col + 1; r < n; r++) {
            const double f = p[r][col] / p[col][col];
            for (int j = col; j < n; j++) p[r][j] -= f * p[col][j];
            for (int j = 0; j < n; j++) q[r][j] -= f * q[col][j];
        }
    }
    for (int col = n - 1; col >= 0; col--)
        for (int j = 0; j < n; j++) {
            double s = q[col][j];
            for (int k = col + 1; k < n; k++) s -= p[col][k] * q[k][j];
            q[col][j] = s / p[col][col];
        }
}

/* e = exp(m) for an n x n matrix, n <= NA. */
static void mat_exp(int n, double m[NA][NA], double e[NA][NA]) {
    enum { DEGREE = 7 };
    double norm = 0.0;
    for (int j = 0; j < n; j++) {
        double s = 0.0;
        for (int i = 0; i < n; i++) s += fabs(m[i][j]);
        norm = fmax(norm, s);
    }
    int squarings = 0;
    if (norm > 0.95) squarings = (int)ceil(log2(norm / 0.95));
    double a[NA][NA] = {{0}}, a2[NA][NA], pw[NA][NA], u[NA][NA] = {{0}}, v[NA][NA] = {{0}};
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) a[i][j] = ldexp(m[i][j], -squarings);
    /* Pade coefficients c_k = (2p-k)! p! / ((2p)! k! (p-k)!) */
    double c[DEGREE + 1];
    c[0] = 1.0;
    for (int k = 1; k <= DEGREE; k++) c[k] = c[k - 1] * (DEGREE - k + 1) / (k * (2.0 * DEGREE - k + 1));
    mat_mul(n, a, a, a2);
    /* v = c0 I + c2 a^2 + c4 a^4 + c6 a^6, u = a (c1 I + c3 a^2 + c5 a^4 + c7 a^6) */
    double odd[NA][NA] = {{0}};
    for (int i = 0; i < n; i++) v[i][i] = c[0], odd[i][i] = c[1];
    memcpy(pw, a2, sizeof pw);
    for (int k = 2; k <= DEGREE; k += 2) {
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                v[i][j] += c[k] * pw[i][j];
                if (k + 1 <= DEGREE) odd[i][j] += c[k + 1] * pw[i][j];
            }
        mat_mul(n, pw, a2, pw);
    }
    mat_mul(n, a, odd, u);
    double p[NA][NA], q[NA][NA];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) p[i][j] = v[i][j] - u[i][j], q[i][j] = v[i][j] + u[i][j];
    mat_solve(n, p, q);
    for (int s = 0; s < squarings; s++) mat_mul(n, q, q, q);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) e[i][j] = q[i][j];
}

/* phi1(z) = (e^z - 1)/z, phi2(z) = (e^z - 1 - z)/z^2 without cancellation (Taylor near 0). */
static double phi1(double z) { return z == 0.0 ? 1.0 : expm1(z) / z; }
static double phi2(double z) {
    if (fabs(z) < 0.5) { /* sum z^k/(k+2)!: 20 terms reach the unit roundoff for |z| < 0.5 */
        double term = 0.5, sum = 0.5;
        for (int k = 1; k < 20; k++) term *= z / (k + 2), sum += term;
        return sum;
    }
    return (phi1(z) - 1.0) / z;
}

/* G(l) for the three functions of the step: e^(l h), h phi1(l h), h^2 phi2(l h). */
static void step_functions(double l, double h, double g[3]) {
    const double z = l * h;
    g[0] = exp(z), g[1] = h * phi1(z), g[2] = h * h * phi2(z);
}

/* Putzer's form for real eigenvalues l[0] (the larger in magnitude), l[1] (det / l[0]), at least a
 * factor 4 apart: f(A) = f(l0) I + f[l0, l1] (A - l0 I) for each f of step_functions, with the divided
 * difference f[l0, l1] = (f(l1) - f(l0)) / (l1 - l0) (e^(l h) by expm1 where the eigenvalues are close
 * on the scale of h). No eigenvector basis is formed: nearly parallel eigenvectors (ShaftLoad c = 1e15,
 * d = 1e5, J = 1e-15: det 1e-10) cost nothing. dl = l1 - l0 without cancellation, m = A - l0 I with its
 * diagonal by the trace identity where that cancels less. */
static void putzer_step(const double l[2], double dl, const double m[4], const double x0[],
                        const double b0[], const double b1[], double h, double x[]) {
    double g0[3], g1[3], c1[3];
    step_functions(l[0], h, g0);
    step_functions(l[1], h, g1);
    const double dz = dl * h;
    c1[0] = fabs(dz) > 1.0 ? (g1[0] - g0[0]) / dl : g0[0] * expm1(dz) / dl;
    c1[1] = (g1[1] - g0[1]) / dl;
    c1[2] = (g1[2] - g0[2]) / dl;
    const double *const v[3] = {x0, b0, b1};
    double y[2]; /* x may alias x0 */
    for (int i = 0; i < 2; i++) {
        double s = 0.0;
        for (int f = 0; f < 3; f++) s += g0[f] * v[f][i] + c1[f] * (m[2 * i] * v[f][0] + m[2 * i + 1] * v[f][1]);
        y[i] = s;
    }
    x[0] = y[0], x[1] = y[1];
}

/* x - y, or u - v (equal in exact arithmetic), whichever loses fewer digits to cancellation. */
static double less_cancelled(double x, double y, double u, double v) {
    const double a = x - y, b = u - v;
    return fabs(a) * (fabs(u) + fabs(v)) >= fabs(b) * (fabs(x) + fabs(y)) ? a : b;
}

/* |l0 h| from which Putzer's form is taken; below it the Pade exponential needs at most one
 * squaring (the balanced ||A h|| of the drivetrain's matrices is at most about 3 |l0 h|) and is
 * backward stable, while the divided differences of phi1, phi2 would cancel (both near 1/k!). */
#define PUTZER_MIN_Z 1.0

/* Real eigenvalues of a 2 x 2 matrix at least a factor 4 apart (the stiff and the overdamped
 * cases) with |l0 h| >= PUTZER_MIN_Z: then 1 with the eigenvalues, each computed without
 * cancellation (l0 from the mean and the root of the same sign, l1 = det / l0), dl = l1 - l0 and
 * m = A - l0 I (row-major), else 0. */
static int separated_eigenvalues(const double A[], double h, double l[2], double *dl, double m[4]) {
    const double half_diff = 0.5 * (A[0] - A[3]), disc = half_diff * half_diff + A[1] * A[2];
    if (!(disc > 0.0) || !isfinite(disc)) return 0;
    const double mean = 0.5 * (A[0] + A[3]), root = sqrt(disc);
    const double sign = mean < 0.0 ? -1.0 : 1.0;
    const double big = mean + sign * root;
    if (big == 0.0 || !isfinite(big)) return 0;
    const double det = A[0] * A[3] - A[1] * A[2];
    l[0] = big, l[1] = det / big;
    if (!(fabs(l[1]) * 4.0 <= fabs(l[0])) || !(fabs(l[0] * h) >= PUTZER_MIN_Z)) return 0;
    *dl = -2.0 * sign * root; /* l1 - l0 = (mean - sign root) - (mean + sign root) */
    /* a11 - l0 = l1 - a22 and a22 - l0 = l1 - a11 (the trace): the form that cancels less (else
     * a22 - l0 loses its digits when a22 is the large eigenvalue, ShaftLoad J = 1e-15) */
    m[0] = less_cancelled(A[0], l[0], l[1], A[3]), m[1] = A[1];
    m[2] = A[2], m[3] = less_cancelled(A[3], l[0], l[1], A[0]);
    return isfinite(*dl) && *dl != 0.0;
}

/* The transient of a step has decayed far below the unit roundoff when e^(mu h) (1 + ||A|| h) <
 * e^-DECAYED_LOG, mu = trace/2 the real part of complex or close eigenvalues: then x(h) is the
 * particular solution. Taken where the Pade exponential would square a strongly damped oscillation
 * some 30 times and lose its digits (DriveMotor R = 1, L = 1e-15, kt = J = 1e15, h = 1e-6: mu h =
 * -5e8, 2e-2 relative, tests/test_drivetrain_accuracy.py). */
#define DECAYED_LOG 50.0

/* x(h) = -A^-1 (b0 + b1 h) - A^-2 b1 by the adjugate (exact entries of A) over det = a11 a22 - a12 a21,
 * when the transient has decayed (see DECAYED_LOG): 1, else 0. The eigenvalues' product det is then at
 * least (DECAYED_LOG / 2h)^2 (eigenvalues complex, or real within a factor 4: the Putzer
 * branch takes those farther apart), far from singular. */
static int decayed_step(const double A[], const double b0[], const double b1[], double h, double x[]) {
    const double mu = 0.5 * (A[0] + A[3]);
    const double norm_h = fmax(fabs(A[0]) + fabs(A[2]), fabs(A[1]) + fabs(A[3])) * fabs(h);
    if (!(mu * h + log(1.0 + norm_h) < -DECAYED_LOG)) return 0; /* log: portable_math.h's */
    const double det = A[0] * A[3] - A[1] * A[2];
    if (!(det > 0.0) || !isfinite(det)) return 0;
    /* A^-1 v = adj(A) v / det, adj(A) = [[a22, -a12], [-a21, a11]] */
    const double q[2] = {(A[3] * b1[0] - A[1] * b1[1]) / det, (A[0] * b1[1] - A[2] * b1[0]) / det};
    const double p[2] = {b0[0] + b1[0] * h + q[0], b0[1] + b1[1] * h + q[1]};
    x[0] = -(A[3] * p[0] - A[1] * p[1]) / det;
    x[1] = -(A[0] * p[1] - A[2] * p[0]) / det;
    return 1;
}

void lti_step(int n, const double A[], const double x0[], const double b0[], const double b1[], double h, double x[]) {
    if (n == 1) {
        const double z = A[0] * h;
        x[0] = exp(z) * x0[0] + h * phi1(z) * b0[0] + h * h * phi2(z) * b1[0];
        return;
    }
    double l[2], dl, mp[4];
    if (separated_eigenvalues(A, h, l, &dl, mp)) {
        putzer_step(l, dl, mp, x0, b0, b1, h, x);
        return;
    }
    if (n == 2 && decayed_step(A, b0, b1, h, x)) return;
    const int na = 3 * n;
    /* Balancing by a power of 2 (exact): with the coordinates x_i = d_i y_i the off-diagonal
     * couplings of a 2 x 2 A get equal size, so a strongly non-normal A (e.g. kt/J = 5e14 against
     * kt/L = 5e3) does not lose the squaring phase's accuracy. */
    double d[LTI_MAX_ORDER] = {1.0, 1.0};
    if (n == 2 && A[1] != 0.0 && A[2] != 0.0) {
        const double r = sqrt(fabs(A[1]) / fabs(A[2]));
        if (isfinite(r) && r > 0.0) d[1] = ldexp(1.0, -(int)lround(log2(r)));
    }
    /* Over the unit interval sigma = s/h the augmented state is (x, beta_k sigma, beta_k) per
     * forcing component k; beta_k, the size of that component's forcing, keeps its columns at norm
     * <= 1, so a large forcing does not raise the number of squarings (which would round a small
     * A h away against the identity) nor round a small component away against a large one. */
    double beta[LTI_MAX_ORDER];
    double m[NA][NA] = {{0}}, e[NA][NA];
    for (int i = 0; i < n; i++) {
        beta[i] = fabs(b0[i] / d[i] * h) + fabs(b1[i] / d[i] * h * h);
        if (!(beta[i] > 0.0) || !isfinite(beta[i])) beta[i] = 1.0;
        for (int j = 0; j < n; j++) m[i][j] = A[i * n + j] * d[j] / d[i] * h;
        m[i][n + i] = b1[i] / d[i] * h * h / beta[i];
        m[i][2 * n + i] = b0[i] / d[i] * h / beta[i];
        m[n + i][2 * n + i] = 1.0; /* d(beta sigma)/d sigma = beta */
    }
    mat_exp(na, m, e);
    double y[LTI_MAX_ORDER];
    for (int i = 0; i < n; i++) {
        double s = 0.0;
        for (int k = 0; k < n; k++) s += e[i][2 * n + k] * beta[k];
        for (int j = 0; j < n; j++) s += e[i][j] * (x0[j] / d[j]);
        y[i] = s * d[i];
    }
    for (int i = 0; i < n; i++) x[i] = y[i];
}
