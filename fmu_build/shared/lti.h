/* Exact step of a small linear time-invariant system with ramp forcing,
 *   x' = A x + b0 + b1 s,   0 <= s <= h,
 * shared by the linear companion FMUs (DriveMotor, ShaftLoad). No particular solution A^-1 b
 * is formed where A may be nearly singular (that quotient cancels catastrophically, e.g. R = 1e-15
 * or c = 1e-15, issue 23 items 3-5; only a decayed step, det >= (25/h)^2, uses it); the forcing
 * enters through phi1(z) = (e^z - 1)/z and
 * phi2(z) = (e^z - 1 - z)/z^2, computed with expm1 and a Taylor series near 0. Four branches,
 * each well conditioned where it is taken (tests/test_drivetrain_accuracy.py measures them against
 * mpmath over the drivetrain FMUs' allowed ranges):
 *   - n = 1: the scalar formula x = e^(a h) x0 + h phi1(a h) b0 + h^2 phi2(a h) b1;
 *   - n = 2 with real eigenvalues at least a factor 4 apart (stiff or overdamped, e.g. d = 1e6) and
 *     |l0 h| >= 1 for the larger l0: Putzer's form f(A) = f(l0) I + f[l0, l1] (A - l0 I) for
 *     f = e^(l h), h phi1(l h), h^2 phi2(l h), the eigenvalues without cancellation (l0 from the mean
 *     and the root of the same sign, l1 = det / l0) and A - l0 I's diagonal by the trace identity; no
 *     eigenvector basis, so nearly parallel eigenvectors cost nothing (ShaftLoad c = 1e15, d = 1e5,
 *     J = 1e-15: the modal form it replaces lost 2e-6);
 *   - n = 2, complex or close eigenvalues whose transient has decayed below the roundoff within the
 *     step (e^(mu h) (1 + ||A h||) < e^-50, mu = trace/2): the particular solution
 *     -A^-1 (b0 + b1 h) - A^-2 b1 by the adjugate (DriveMotor R = 1, L = 1e-15, kt = J = 1e15: the Pade
 *     exponential squared a damped oscillation 30 times and lost 2e-2);
 *   - otherwise (complex or close eigenvalues, or |l0 h| < 1): the exponential of the augmented matrix
 *     with a ramp and a constant column per forcing component, [[A, diag(b1), diag(b0)], [0, 0, I],
 *     [0, 0, 0]] applied to (x0, 0, 1), each component's columns scaled by its own size, [7/7] Pade
 *     with scaling and squaring (Higham 2005: backward error below the unit roundoff for a scaled
 *     1-norm <= 0.95), after exact power-of-2 balancing. */
#ifndef FMU_SHARED_LTI_H
#define FMU_SHARED_LTI_H

/* The largest system order lti_step takes. */
#define LTI_MAX_ORDER 2

/* x = x(h) for n <= LTI_MAX_ORDER, A row-major n x n. x may alias x0. */
void lti_step(int n, const double A[], const double x0[], const double b0[], const double b1[], double h, double x[]);

#endif
