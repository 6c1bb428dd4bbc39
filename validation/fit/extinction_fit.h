/*
 * extinction_fit.h - nonlinear least-squares fits of extinction models to
 * transmittance data (Ceres Solver inside, a C interface outside).
 *
 * The model for one colour channel is
 *
 *     y(x) = A * exp(-tau(x)),   tau(x) = sum_{k < degree} theta_k x^(k+1) / (k+1),
 *
 * i.e. the extinction along the path is the polynomial
 * sigma_t(x) = theta_0 + theta_1 x + ..., x being the distance travelled in
 * the medium. degree 1 is a homogeneous medium (theta_0 = sigma_t), degree 2
 * a linear ramp. A is the radiance seen through the medium at x = 0 (1 for
 * plain transmittance); it is either fixed or fitted.
 */
#ifndef EXTINCTION_FIT_H
#define EXTINCTION_FIT_H

#include <stddef.h> /* size_t */

#ifdef __cplusplus
extern "C" {
#endif

#define FIT_MAX_DEGREE 3
#define FIT_MAX_PARAMS (FIT_MAX_DEGREE + 1)

typedef struct fit_problem {
    const double *x;           /* path lengths, n of them */
    const double *y;           /* observed values, n of them */
    size_t n;
    int degree;                /* 1 .. FIT_MAX_DEGREE extinction coefficients */
    int fit_scale;             /* 1: A is a free parameter; 0: A is held at scale */
    double scale;              /* A (fixed), or its starting value */
    const double *initial;     /* starting theta (degree values), or NULL for theta_0 = 1, others 0 */
    /* Optional (may be NULL): a bound on |error| of each observation. The fit
     * then also reports, per parameter, the largest change any errors within
     * these bounds can cause to first order: sum_i |(J^+)_{k,i}| bound_i,
     * where J^+ = (J^T J)^-1 J^T is the least-squares solution operator. */
    const double *error_bound;
} fit_problem;

typedef struct fit_result {
    int params;                         /* degree + fit_scale */
    /* theta_0 .. theta_{degree-1}, then A when it was fitted. */
    double estimate[FIT_MAX_PARAMS];
    /* Standard error from the covariance: sqrt(diag((J^T J)^-1) * s^2) with
     * s^2 = rss / (n - params), the residual variance. */
    double std_error[FIT_MAX_PARAMS];
    double covariance[FIT_MAX_PARAMS * FIT_MAX_PARAMS]; /* (J^T J)^-1 s^2, [a * FIT_MAX_PARAMS + b] */
    /* Heteroscedasticity-consistent (White's HC0 sandwich) standard error:
     * sqrt(diag(B J^T diag(r^2) J B)) with B = (J^T J)^-1. It stays right
     * when the observations' noise differs from one to the next (Monte
     * Carlo estimates whose variance depends on the path length), where
     * std_error assumes one common variance. */
    double robust_std_error[FIT_MAX_PARAMS];
    double error_bound[FIT_MAX_PARAMS]; /* first-order worst case (see fit_problem); 0 if none given */
    double rss;                         /* sum of squared residuals */
    double max_abs_residual;
    int iterations;
    int converged;                      /* 1 if Ceres reported convergence */
    char message[256];                  /* Ceres' one-line report, or the reason for failure */
} fit_result;

/*! fit_extinction() : fit the model to the problem's observations.
 *  residuals (may be NULL) receives y_model - y for each observation.
 *  @return 0 on success; -1 with result->message set when the problem is
 *  malformed (n <= params, degree out of range, non-finite data), the solver
 *  does not converge or the covariance is singular. */
int fit_extinction(const fit_problem *problem, fit_result *result, double *residuals);

#ifdef __cplusplus
}
#endif

#endif /* EXTINCTION_FIT_H */
