/*
 * quadrature.h - numerical integration in double precision for the tests'
 * reference values. Written from the textbook formulas, sharing nothing with
 * the library under test.
 */
#ifndef DCT_QUADRATURE_H
#define DCT_QUADRATURE_H

/* An integrand: f(x) for the user's data. */
typedef double (*dct_integrand)(double x, void *user);

/*! dct_adaptive_simpson() : integral of f over [a, b] by adaptive Simpson
 *  with Richardson correction, refined until the local error estimate of
 *  each panel is below its share of tol (absolute), or max_depth halvings. */
double dct_adaptive_simpson(dct_integrand f, void *user, double a, double b, double tol,
                            int max_depth);

/*! dct_gauss_legendre() : integral of f over [a, b] with `panels` equal
 *  panels of `order`-point Gauss-Legendre each (order in [1, 64]). Exact for
 *  polynomials of degree 2 * order - 1 on each panel. */
double dct_gauss_legendre(dct_integrand f, void *user, double a, double b, int order, int panels);

#endif
