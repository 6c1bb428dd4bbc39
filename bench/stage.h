/*
 * stage.h - cameras and lights for the benchmark media: each function
 * frames the scene's medium and places its lights (all positions are
 * derived from the medium's bounds, so the staging reads as a description).
 */
#ifndef BENCH_STAGE_H
#define BENCH_STAGE_H

#include "scene.h"

/*! stage_dense_block() : orthographic camera looking down -z at the
 *  central 80% of the block's front face (every camera ray crosses the full
 *  depth), one point light above and beside it, outside the block. */
void stage_dense_block(scene *sc, float aspect);

/*! stage_cloud_front() : perspective camera in front of the WDAS cloud
 *  (looking along +z), framed so the cloud fills most of the image. */
void stage_cloud_front(scene *sc, float aspect);

/*! stage_point_sun() : one white point light high above one side of the
 *  medium (irradiance 1 at the bounds' centre). */
void stage_point_sun(scene *sc);

/*! stage_eight_spheres() : eight coloured spherical lights on the corners
 *  of a box around the medium, 1.5 times its size, each of radius 5% of
 *  the medium's diagonal. */
void stage_eight_spheres(scene *sc);

/*! stage_one_sphere() : one white spherical light above one side. */
void stage_one_sphere(scene *sc);

/*! stage_smoke_base() : perspective camera framing the dense lower part of
 *  smoke.vdb (its plume base). */
void stage_smoke_base(scene *sc, float aspect);

/*! stage_lamp_in_fog() : the fog-cloud medium seen from outside the fog,
 *  lit by a warm point lamp in the fog behind and above the cloud, half a
 *  pixel above the top edge of the frame (its halo fills the top of the
 *  image and the cloud shadows the fog in front of it), and a narrow cool
 *  spot light in the fog, out of frame on the right, whose beam crosses
 *  the fog to the cloud's flank. The pixel size enters through LAMP_MARGIN
 *  (stage.c), for a frame 16 pixels high. */
void stage_lamp_in_fog(scene *sc, float aspect);

#endif
