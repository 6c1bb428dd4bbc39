/*
 * transform.c - object-to-world matrices from translate / rotate / scale or
 * an explicit 4x4 matrix.
 */
#include <math.h>   /* cos, sin */
#include <stdio.h>  /* snprintf */
#include <string.h> /* memcpy */

#include "transform.h"

/* c = a * b for row-major 4x4 matrices. */
static void mat4_mul(const double a[16], const double b[16], double c[16])
{
    double t[16];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double s = 0.0;
            for (int k = 0; k < 4; ++k) s += a[4 * i + k] * b[4 * k + j];
            t[4 * i + j] = s;
        }
    memcpy(c, t, sizeof t);
}

static void mat4_identity(double m[16])
{
    for (int i = 0; i < 16; ++i) m[i] = (i % 5 == 0) ? 1.0 : 0.0;
}

/* Rotation by degrees about axis 0 (x), 1 (y) or 2 (z), right-handed. */
static void mat4_rotation(int axis, double degrees, double m[16])
{
    double a = degrees * 3.14159265358979323846 / 180.0, c = cos(a), s = sin(a);
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    mat4_identity(m);
    m[4 * i + i] = c;
    m[4 * i + j] = -s;
    m[4 * j + i] = s;
    m[4 * j + j] = c;
}

int transform_from_json(const json_reader *r, const json_t *v, const char *where, float m[16])
{
    static const char *const keys[] = {"matrix", "translate", "rotate", "scale", NULL};
    if (jr_object(r, v, where, keys)) return -1;
    const json_t *matrix = json_object_get(v, "matrix");
    if (matrix) {
        if (json_object_size(v) != 1)
            return jr_fail(r, where, "'matrix' cannot be combined with translate/rotate/scale");
        if (!json_is_array(matrix) || json_array_size(matrix) != 16)
            return jr_fail(r, where, "'matrix' must be an array of 16 numbers (row-major 4x4)");
        for (size_t i = 0; i < 16; ++i) {
            char what[300];
            snprintf(what, sizeof what, "%s.matrix[%zu]", where, i);
            if (jr_number_value(r, json_array_get(matrix, i), what, JR_ANY, &m[i])) return -1;
        }
        return 0; /* dc_volume_set_transform() checks it is affine and invertible */
    }
    vec3 t = v3(0, 0, 0), rot = v3(0, 0, 0), s = v3(1, 1, 1);
    if (jr_vec3(r, v, "translate", where, JR_OPTIONAL, JR_ANY, &t) ||
        jr_vec3(r, v, "rotate", where, JR_OPTIONAL, JR_ANY, &rot) ||
        jr_color(r, v, "scale", where, JR_OPTIONAL, JR_ANY, &s))
        return -1;
    if (s.x == 0.0f || s.y == 0.0f || s.z == 0.0f)
        return jr_fail(r, where, "'scale' must not be zero on any axis");
    double acc[16], part[16];
    mat4_identity(acc);
    acc[0] = s.x;
    acc[5] = s.y;
    acc[10] = s.z;
    for (int axis = 0; axis < 3; ++axis) {
        mat4_rotation(axis, v3_get(rot, axis), part);
        mat4_mul(part, acc, acc);
    }
    acc[3] += t.x;
    acc[7] += t.y;
    acc[11] += t.z;
    for (int i = 0; i < 16; ++i) m[i] = (float)acc[i];
    return 0;
}
