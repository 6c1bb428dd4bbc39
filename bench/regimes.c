/*
 * regimes.c - the five equal-error regimes.
 *
 * (a) the WDAS cloud under one point light, one camera ray through each
 *     pixel centre: no pixel anti-aliasing to hide step noise behind;
 * (b) the cloud under eight coloured spherical lights, 16+ rays per pixel;
 * (c) the cloud with all orders of scattering, one spherical light, 64+
 *     rays per pixel, secondary segments marched at half the camera step
 *     rate; paths end by Russian roulette on their throughput from the
 *     eighth bounce on (dcrender's default roulette_depth: in a one-off
 *     measurement of variance x cost per path, depths 2 to 8 were within
 *     noise of each other and depth 1 15% worse), with a hard cap of 64
 *     bounces. 4 bounces, as this regime had before, miss 18% of the light
 *     (albedo 0.95). Its reference is the unbiased estimator (tracking,
 *     paths by free flight: 2.6x less efficient per path than decoupled
 *     marching here, but no step bias to check);
 * (d) smoke.vdb made dense (most camera rays see optical depth > 10), one
 *     spherical light, 16+ rays per pixel;
 * (e) "lamp in fog": a noise cloud in a box of thin homogeneous fog, lit by
 *     a point lamp and a narrow spot light inside the fog (a bright halo
 *     round the lamp, god rays, the spot's beam), camera outside the fog,
 *     16+ rays per pixel over the pixel's area.
 *
 * Reference step rates: the cloud's mean is within 0.1% of the unbiased
 * estimator's at rate 2 (0.02% at 4); the dense smoke's bias falls about
 * 4x per halving of the step (21% at 0.5, 6% at 1, 1% at 2), and its
 * reference takes rate 16 with an unbiased check to 1.5% noise: at rate 8
 * with a check to 3% the bound on the reference's per-pixel error was
 * 2.3%, too loose for the 1% level (rate 8 and 16 differ by 0.65% RMS).
 * Images are small because the time to an error level grows with the
 * pixel count while the relative error does not.
 */
#include <stddef.h>

#include "regimes.h"
#include "stage.h"

static void stage_a(scene *sc, float aspect)
{
    stage_cloud_front(sc, aspect);
    stage_point_sun(sc);
}

static void stage_b(scene *sc, float aspect)
{
    stage_cloud_front(sc, aspect);
    stage_eight_spheres(sc);
}

static void stage_c(scene *sc, float aspect)
{
    stage_cloud_front(sc, aspect);
    stage_one_sphere(sc);
}

static void stage_d(scene *sc, float aspect)
{
    stage_smoke_base(sc, aspect);
    stage_one_sphere(sc);
}

static void stage_e(scene *sc, float aspect) { stage_lamp_in_fog(sc, aspect); }

static const regime regimes[] = {
    {'a', "a_cloud_point", "WDAS cloud, one point light, 1 ray per pixel centre",
     {MEDIUM_CLOUD, 0, 0.05f, 0.9f, 0.3f, 0, NULL, 0, 0.0f, 0}, stage_a, 32, 32, 1, 1, 1, 0, 0, 1.0f, 4.0f, 32, 0.003, 0.01,
     {0.25f, 0.5f, 1, 2, 4}, 5, {1}, 1, {0.125f, 0.25f, 0.5f, 1, 2, 4}, 6, DC_DISTANCE_SCATTER, 0},
    {'b', "b_cloud_eight_lights", "WDAS cloud, 8 coloured sphere lights, 16+ rays per pixel",
     {MEDIUM_CLOUD, 0, 0.05f, 0.9f, 0.3f, 0, NULL, 0, 0.0f, 0}, stage_b, 16, 16, 0, 16, 0, 0, 0, 1.0f, 2.0f, 16, 0.004, 0.015,
     {0.25f, 0.5f, 1, 2}, 4, {1, 4, 16}, 3, {0.125f, 0.25f, 0.5f, 1}, 4, DC_DISTANCE_SCATTER, 0},
    {'c', "c_cloud_multiple", "WDAS cloud, all orders of scattering (roulette), 1 sphere light, 64+ rays per pixel",
     {MEDIUM_CLOUD, 0, 0.05f, 0.95f, 0.3f, 0, NULL, 0, 0.0f, 0}, stage_c, 12, 12, 0, 64, 0, 64, 8, 0.5f, 0.0f, 0, 0.006, 0.0,
     {0.25f, 0.5f, 1}, 3, {1, 4}, 2, {0.125f, 0.25f, 0.5f}, 3, DC_DISTANCE_SCATTER, 1},
    {'d', "d_dense_smoke", "smoke.vdb, optical depth > 10, 1 sphere light, 16+ rays per pixel",
     {MEDIUM_SMOKE, 0, 2.0f, 0.9f, 0.0f, 0, NULL, 0, 0.0f, 0}, stage_d, 12, 16, 0, 16, 0, 0, 0, 1.0f, 16.0f, 16, 0.004, 0.015,
     {1, 2, 4}, 3, {4, 16}, 2, {1, 2, 4}, 3, DC_DISTANCE_SCATTER, 0},
    {'e', "e_lamp_in_fog", "noise cloud in thin fog, a point lamp and a narrow spot in the fog, 16+ rays per pixel",
     {MEDIUM_FOG_CLOUD, 0, 6.0f, 0.9f, 0.3f, 0, NULL, 0, 0.08f, 0}, stage_e, 24, 16, 0, 16, 0, 0, 0, 1.0f, 2.0f, 16, 0.0025,
     0.015, {0.25f, 0.5f, 1, 2}, 4, {1, 4, 16}, 3, {0.25f, 0.5f, 1, 2}, 4, DC_DISTANCE_EQUIANGULAR, 0},
};

const regime *regime_find(char id)
{
    for (size_t i = 0; i < sizeof regimes / sizeof regimes[0]; ++i)
        if (regimes[i].id == id) return &regimes[i];
    return NULL;
}
