/*
 * quadrature.c - adaptive Simpson and composite Gauss-Legendre rules.
 */
#include <math.h>

#include "quadrature.h"

/* One Simpson panel [a, b] with its midpoint m and the three samples. */
typedef struct simpson_panel {
    double a, m, b;
    double fa, fm, fb;
    double whole; /* Simpson estimate over the panel */
} simpson_panel;

static double simpson(double a, double b, double fa, double fm, double fb)
{
    return (b - a) / 6.0 * (fa + 4.0 * fm + fb);
}

static double simpson_refine(dct_integrand f, void *user, const simpson_panel *p, double tol,
                             int depth)
{
    double lm = 0.5 * (p->a + p->m), rm = 0.5 * (p->m + p->b);
    double flm = f(lm, user), frm = f(rm, user);
    double left = simpson(p->a, p->m, p->fa, flm, p->fm);
    double right = simpson(p->m, p->b, p->fm, frm, p->fb);
    double delta = left + right - p->whole;
    /* The classic criterion: |S2 - S1| <= 15 tol, then add the Richardson term. */
    if (depth <= 0 || fabs(delta) <= 15.0 * tol) return left + right + delta / 15.0;
    simpson_panel lp = {p->a, lm, p->m, p->fa, flm, p->fm, left};
    simpson_panel rp = {p->m, rm, p->b, p->fm, frm, p->fb, right};
    return simpson_refine(f, user, &lp, 0.5 * tol, depth - 1) +
           simpson_refine(f, user, &rp, 0.5 * tol, depth - 1);
}

double dct_adaptive_simpson(dct_integrand f, void *user, double a, double b, double tol,
                            int max_depth)
{
    if (!(b > a)) return 0.0;
    /* Start from a few panels so that a narrow feature is not missed by the
     * very first five samples. */
    enum { START = 8 };
    double sum = 0.0, h = (b - a) / START;
    for (int i = 0; i < START; ++i) {
        double pa = a + i * h, pb = (i == START - 1) ? b : a + (i + 1) * h, pm = 0.5 * (pa + pb);
        double fa = f(pa, user), fm = f(pm, user), fb = f(pb, user);
        simpson_panel p = {pa, pm, pb, fa, fm, fb, simpson(pa, pb, fa, fm, fb)};
        sum += simpson_refine(f, user, &p, tol / START, max_depth);
    }
    return sum;
}

/* Nodes and weights of the n-point rule on [-1, 1]: Newton's method on the
 * Legendre polynomial P_n from the Chebyshev-like first guesses. */
static void gauss_legendre_rule(int n, double *x, double *w)
{
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < (n + 1) / 2; ++i) {
        double z = cos(pi * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int iter = 0; iter < 100; ++iter) {
            double p0 = 1.0, p1 = 0.0;
            for (int k = 1; k <= n; ++k) { /* recurrence k P_k = (2k-1) z P_{k-1} - (k-1) P_{k-2} */
                double p2 = p1;
                p1 = p0;
                p0 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p2) / k;
            }
            dp = n * (z * p0 - p1) / (z * z - 1.0);
            double dz = p0 / dp;
            z -= dz;
            if (fabs(dz) < 1e-15) break;
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = w[n - 1 - i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

double dct_gauss_legendre(dct_integrand f, void *user, double a, double b, int order, int panels)
{
    double x[64], w[64];
    if (order < 1) order = 1;
    if (order > 64) order = 64;
    if (panels < 1) panels = 1;
    gauss_legendre_rule(order, x, w);
    double h = (b - a) / panels, sum = 0.0;
    for (int p = 0; p < panels; ++p) {
        double c = a + (p + 0.5) * h, r = 0.5 * h, s = 0.0;
        for (int i = 0; i < order; ++i) s += w[i] * f(c + r * x[i], user);
        sum += r * s;
    }
    return sum;
}
