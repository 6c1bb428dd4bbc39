/*
 * camera.c - camera frames and primary rays.
 */
#include <math.h>
#include <string.h>

#include "camera.h"

static void normalize(float v[3])
{
    const float inv = 1.0f / sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) v[k] *= inv;
}

static void cross(const float a[3], const float b[3], float out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

void camera_look_at(camera *cam, int orthographic, const float position[3], const float target[3],
                    const float up[3], float fov, float aspect)
{
    memset(cam, 0, sizeof *cam);
    cam->orthographic = orthographic;
    memcpy(cam->position, position, sizeof cam->position);
    for (int k = 0; k < 3; ++k) cam->forward[k] = target[k] - position[k];
    normalize(cam->forward);
    cross(cam->forward, up, cam->right);
    normalize(cam->right);
    cross(cam->right, cam->forward, cam->up);
    if (orthographic) {
        cam->half_height = 0.5f * fov;
    } else {
        cam->half_height = tanf(0.5f * fov * 3.14159265358979f / 180.0f);
    }
    cam->half_width = cam->half_height * aspect;
}

void camera_ray(const camera *cam, float x, float y, uint64_t seed, dc_ray *out)
{
    const float sx = (2.0f * x - 1.0f) * cam->half_width, sy = (1.0f - 2.0f * y) * cam->half_height;
    for (int k = 0; k < 3; ++k) {
        if (cam->orthographic) {
            out->org[k] = cam->position[k] + sx * cam->right[k] + sy * cam->up[k];
            out->dir[k] = cam->forward[k];
        } else {
            out->org[k] = cam->position[k];
            out->dir[k] = cam->forward[k] + sx * cam->right[k] + sy * cam->up[k];
        }
    }
    normalize(out->dir);
    out->tmin = 0.0f;
    out->tmax = INFINITY;
    out->time = 0.0f;
    out->seed = seed;
}
