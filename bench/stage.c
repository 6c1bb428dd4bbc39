/*
 * stage.c - framing and lighting.
 */
#include <math.h>

#include "stage.h"

static float length3(const float v[3]) { return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

void stage_dense_block(scene *sc, float aspect)
{
    const float pos[3] = {0.0f, 0.0f, 3.0f}, at[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    camera_look_at(&sc->cam, 1, pos, at, up, 1.6f, aspect);
    sc->lights.count = 0;
    const float where[3] = {2.5f, 2.0f, 2.5f}, intensity[3] = {10.0f, 10.0f, 10.0f};
    light_set_add_point(&sc->lights, where, intensity);
}

void stage_cloud_front(scene *sc, float aspect)
{
    float c[3], e[3];
    scene_center(sc, c);
    scene_extent(sc, e);
    const float pos[3] = {c[0], c[1], c[2] - 2.5f * e[2]}, up[3] = {0, 1, 0};
    camera_look_at(&sc->cam, 0, pos, c, up, 14.0f, aspect);
}

/* A point high above and to one side of the medium, in front of it. */
static void sun_position(const scene *sc, float out[3])
{
    float c[3], e[3];
    scene_center(sc, c);
    scene_extent(sc, e);
    out[0] = c[0] + 0.8f * e[0];
    out[1] = c[1] + 1.5f * e[1];
    out[2] = c[2] - 0.5f * e[2];
}

void stage_point_sun(scene *sc)
{
    float p[3], c[3];
    sun_position(sc, p);
    scene_center(sc, c);
    const float d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    const float r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const float intensity[3] = {r2, r2, r2}; /* irradiance 1 at the centre */
    sc->lights.count = 0;
    light_set_add_point(&sc->lights, p, intensity);
}

/* Radiance of a sphere of radius r at distance d giving irradiance E:
 * E = L pi (r / d)^2 for d >> r. */
static float sphere_radiance(float E, float r, float d) { return E * d * d / (3.14159265f * r * r); }

void stage_eight_spheres(scene *sc)
{
    static const float colours[8][3] = {
        {1.0f, 0.2f, 0.2f}, {0.2f, 1.0f, 0.2f}, {0.2f, 0.3f, 1.0f}, {1.0f, 0.9f, 0.2f},
        {0.2f, 1.0f, 1.0f}, {1.0f, 0.2f, 1.0f}, {1.0f, 0.5f, 0.1f}, {1.0f, 1.0f, 1.0f},
    };
    float c[3], e[3];
    scene_center(sc, c);
    scene_extent(sc, e);
    const float radius = 0.05f * length3(e);
    sc->lights.count = 0;
    for (int k = 0; k < 8; ++k) {
        float p[3];
        for (int a = 0; a < 3; ++a) p[a] = c[a] + ((k >> a) & 1 ? 0.75f : -0.75f) * e[a];
        const float d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        const float L = sphere_radiance(0.25f, radius, length3(d));
        const float rgb[3] = {L * colours[k][0], L * colours[k][1], L * colours[k][2]};
        light_set_add_sphere(&sc->lights, p, radius, rgb);
    }
}

void stage_one_sphere(scene *sc)
{
    float p[3], c[3], e[3];
    sun_position(sc, p);
    scene_center(sc, c);
    scene_extent(sc, e);
    const float radius = 0.1f * length3(e);
    const float d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    const float L = sphere_radiance(1.0f, radius, length3(d));
    const float rgb[3] = {L, L, L};
    sc->lights.count = 0;
    light_set_add_sphere(&sc->lights, p, radius, rgb);
}

void stage_smoke_base(scene *sc, float aspect)
{
    float e[3];
    scene_extent(sc, e);
    /* The plume's dense base: about the lowest third of the bounds, seen
     * from the front (-z), 16 degrees high. */
    const float at[3] = {sc->lower[0] + 0.45f * e[0], sc->lower[1] + 0.23f * e[1], 0.5f * (sc->lower[2] + sc->upper[2])};
    const float pos[3] = {at[0], at[1], sc->lower[2] - 2.0f * e[2]}, up[3] = {0, 1, 0};
    camera_look_at(&sc->cam, 0, pos, at, up, 16.0f, aspect);
}

/* Where the lamp sits: above the top edge of the frame by this share of
 * the frame's half height (half a pixel of a frame 16 pixels high). A lamp
 * inside the frame would give its pixel infinite variance with every
 * estimator (the in-scattered radiance of a ray passing a point light at
 * distance D grows as 1/D, and the square of 1/D is not integrable over
 * the pixel's area; sampling distances by sigma_s T or by steps makes it
 * worse, 1/D^3 per ray), so it sits just outside. */
#define LAMP_MARGIN 0.0625f

void stage_lamp_in_fog(scene *sc, float aspect)
{
    const float cam[3] = {0.0f, 0.2f, -6.0f}, at[3] = {0.0f, 0.2f, 0.0f}, up[3] = {0, 1, 0};
    const float lamp[3] = {0.5f, 1.55f, 1.0f};
    /* The vertical field of view that puts the lamp just above the top. */
    const float tan_lamp = (lamp[1] - cam[1]) / (lamp[2] - cam[2]);
    const float fov = 2.0f * atanf(tan_lamp / (1.0f + LAMP_MARGIN)) * 57.29577951f;
    camera_look_at(&sc->cam, 0, cam, at, up, fov, aspect);
    sc->lights.count = 0;
    const float warm[3] = {1.0f, 0.8f, 0.55f};
    light_set_add_point(&sc->lights, lamp, warm);
    /* The spot, up and to the right of the frame (the camera's right is -x),
     * aimed at the cloud's flank: 6 degrees, the inner 4 at full strength. */
    const float spot[3] = {-2.6f, 1.5f, -0.6f}, aim[3] = {-0.55f, 0.15f, 0.0f};
    const float axis[3] = {aim[0] - spot[0], aim[1] - spot[1], aim[2] - spot[2]};
    const float cool[3] = {9.0f, 10.0f, 12.0f};
    light_set_add_spot(&sc->lights, spot, axis, cool, 4.0f, 6.0f);
}
