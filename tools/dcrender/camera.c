/*
 * camera.c - film position -> ray.
 *
 * Perspective: the image plane at distance 1 spans 2 tan(fov/2) vertically
 * and aspect times that horizontally; ray = forward + right * x + up * y.
 * Orthographic: parallel rays along forward from the view rectangle, pixel
 * (i, j) at x = -W/2 + W (i + 0.5) / width, y = H/2 - H (j + 0.5) / height.
 */
#include <math.h> /* tanf */

#include "camera.h"

#define DEG_TO_RAD 0.0174532925199433f

void camera_ray(const camera *c, const film *f, float fx, float fy, vec3 *org, vec3 *dir)
{
    float u = fx / (float)f->width - 0.5f;  /* -1/2 left .. +1/2 right */
    float v = 0.5f - fy / (float)f->height; /* +1/2 top .. -1/2 bottom */
    if (c->kind == CAMERA_PERSPECTIVE) {
        float half_height = tanf(0.5f * c->fov_degrees * DEG_TO_RAD);
        float aspect = (float)f->width / (float)f->height;
        vec3 d = v3_add(c->forward, v3_add(v3_scale(c->right, 2.0f * u * half_height * aspect),
                                           v3_scale(c->true_up, 2.0f * v * half_height)));
        *org = c->position;
        *dir = v3_normalize(d);
    } else {
        *org = v3_add(c->position, v3_add(v3_scale(c->right, u * c->view_width),
                                          v3_scale(c->true_up, v * c->view_height)));
        *dir = c->forward;
    }
}
