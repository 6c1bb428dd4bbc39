/*
 * transform.h - a volume's object-to-world transform from its JSON form.
 */
#ifndef DCRENDER_TRANSFORM_H
#define DCRENDER_TRANSFORM_H

#include <jansson.h>

#include "json_fields.h"

/*! transform_from_json() : parse {"matrix": [16 numbers, row-major]} or any
 *  of {"scale": s | [sx, sy, sz], "rotate": [rx, ry, rz] (degrees),
 *  "translate": [tx, ty, tz]} into a row-major 4x4 matrix m with
 *  p_world = m * p_object. The parts apply in the order scale, rotate about
 *  x, then y, then z, then translate: m = T Rz Ry Rx S.
 *  @return 0, or -1 with a message naming where. */
int transform_from_json(const json_reader *r, const json_t *v, const char *where, float m[16]);

#endif /* DCRENDER_TRANSFORM_H */
