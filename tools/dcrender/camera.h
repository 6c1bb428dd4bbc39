/*
 * camera.h - primary rays of the perspective and orthographic cameras.
 */
#ifndef DCRENDER_CAMERA_H
#define DCRENDER_CAMERA_H

#include "scene.h"

/*! camera_ray() : the ray through film position (fx, fy), in pixels from the
 *  top-left corner of the film (pixel (i, j) spans [i, i+1) x [j, j+1), its
 *  centre is (i + 0.5, j + 0.5)). dir is unit length. */
void camera_ray(const camera *c, const film *f, float fx, float fy, vec3 *org, vec3 *dir);

#endif /* DCRENDER_CAMERA_H */
