/*
 * vdb_blackbody.c - Planck's law seen through the CIE 1931 observer.
 */
#include <math.h> /* exp */

#include "vdb_blackbody.h"

/* A piecewise Gaussian: width s1 left of the peak mu, s2 right of it. */
static double lobe(double lambda, double mu, double s1, double s2)
{
    double d = (lambda - mu) / (lambda < mu ? s1 : s2);
    return exp(-0.5 * d * d);
}

/* CIE 1931 2-degree colour matching functions, multi-lobe fit of Wyman,
 * Sloan and Shirley, "Simple Analytic Approximations to the CIE XYZ Color
 * Matching Functions", JCGT 2(2), 2013. lambda in nanometres. */
static void cie_cmf(double lambda, double *x, double *y, double *z)
{
    *x = 1.056 * lobe(lambda, 599.8, 37.9, 31.0) + 0.362 * lobe(lambda, 442.0, 16.0, 26.7) -
         0.065 * lobe(lambda, 501.1, 20.4, 26.2);
    *y = 0.821 * lobe(lambda, 568.8, 46.9, 40.5) + 0.286 * lobe(lambda, 530.9, 16.3, 31.1);
    *z = 1.217 * lobe(lambda, 437.0, 11.8, 36.0) + 0.681 * lobe(lambda, 459.0, 26.0, 13.8);
}

/* Spectral radiance of a black body, up to a constant factor: the factor
 * 2hc^2 cancels in every use here (colours are normalised). */
static double planck(double lambda_nm, double kelvin)
{
    const double c2 = 1.438776877e-2; /* second radiation constant hc/k, m K */
    double lambda = lambda_nm * 1e-9;
    double l5 = lambda * lambda * lambda * lambda * lambda;
    return 1.0 / (l5 * (exp(c2 / (lambda * kelvin)) - 1.0));
}

void vdb_blackbody_xyz(double kelvin, double xyz[3])
{
    xyz[0] = xyz[1] = xyz[2] = 0.0;
    /* 1 nm steps over the visible range: the integrand is smooth. */
    for (int nm = 360; nm <= 830; ++nm) {
        double x, y, z, b = planck(nm, kelvin);
        cie_cmf(nm, &x, &y, &z);
        xyz[0] += b * x;
        xyz[1] += b * y;
        xyz[2] += b * z;
    }
}

void vdb_blackbody_rgb(double kelvin, float rgb[3])
{
    if (!(kelvin >= VDB_BLACKBODY_MIN_K)) kelvin = VDB_BLACKBODY_MIN_K;
    if (kelvin > VDB_BLACKBODY_MAX_K) kelvin = VDB_BLACKBODY_MAX_K;
    double xyz[3];
    vdb_blackbody_xyz(kelvin, xyz);
    double X = xyz[0] / xyz[1], Y = 1.0, Z = xyz[2] / xyz[1];
    /* XYZ to linear Rec.709, D65 (IEC 61966-2-1). */
    double r = 3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z;
    double g = -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z;
    double b = 0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z;
    rgb[0] = r > 0.0 ? (float)r : 0.0f;
    rgb[1] = g > 0.0 ? (float)g : 0.0f;
    rgb[2] = b > 0.0 ? (float)b : 0.0f;
}

void vdb_blackbody_table_init(vdb_blackbody_table *table)
{
    for (int i = 0; i < VDB_BLACKBODY_TABLE_SIZE; ++i)
        vdb_blackbody_rgb(VDB_BLACKBODY_MIN_K + i * VDB_BLACKBODY_TABLE_STEP, table->rgb[i]);
}

void vdb_blackbody_table_rgb(const vdb_blackbody_table *table, float kelvin, float rgb[3])
{
    double u = ((double)kelvin - VDB_BLACKBODY_MIN_K) / VDB_BLACKBODY_TABLE_STEP;
    if (!(u > 0.0)) u = 0.0;
    if (u > VDB_BLACKBODY_TABLE_SIZE - 1) u = VDB_BLACKBODY_TABLE_SIZE - 1;
    int i = (int)u;
    if (i > VDB_BLACKBODY_TABLE_SIZE - 2) i = VDB_BLACKBODY_TABLE_SIZE - 2;
    float w = (float)(u - i);
    for (int c = 0; c < 3; ++c)
        rgb[c] = (1.0f - w) * table->rgb[i][c] + w * table->rgb[i + 1][c];
}
