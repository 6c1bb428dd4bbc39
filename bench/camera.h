/*
 * camera.h - pinhole and orthographic cameras that turn a film position
 * into a dc_ray.
 */
#ifndef BENCH_CAMERA_H
#define BENCH_CAMERA_H

#include "decoupled.h"

typedef struct camera {
    int orthographic;
    float position[3];
    float forward[3], right[3], up[3]; /* orthonormal */
    float half_width, half_height;     /* tan of the half angles, or half extents (orthographic) */
} camera;

/*! camera_look_at() : a camera at position looking at target; fov is the
 *  full vertical angle in degrees (perspective) or the full view height in
 *  world units (orthographic); aspect = width / height. */
void camera_look_at(camera *cam, int orthographic, const float position[3], const float target[3],
                    const float up[3], float fov, float aspect);

/*! camera_ray() : the ray through film position (x, y) in [0, 1]^2 (x to
 *  the right, y down), unit direction, t in [0, inf), with the given seed. */
void camera_ray(const camera *cam, float x, float y, uint64_t seed, dc_ray *out);

#endif
