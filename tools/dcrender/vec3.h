/*
 * vec3.h - the small amount of 3-vector arithmetic the renderer needs.
 * Plain float[3] arrays would make every formula a loop; a value type keeps
 * the geometry and lighting code readable.
 */
#ifndef DCRENDER_VEC3_H
#define DCRENDER_VEC3_H

#include <math.h> /* sqrtf */

typedef struct vec3 {
    float x, y, z;
} vec3;

static inline vec3 v3(float x, float y, float z)
{
    vec3 v = {x, y, z};
    return v;
}
static inline vec3 v3_load(const float a[3]) { return v3(a[0], a[1], a[2]); }
static inline void v3_store(vec3 v, float a[3])
{
    a[0] = v.x;
    a[1] = v.y;
    a[2] = v.z;
}
static inline vec3 v3_add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline vec3 v3_sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline vec3 v3_mul(vec3 a, vec3 b) { return v3(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline vec3 v3_scale(vec3 a, float s) { return v3(a.x * s, a.y * s, a.z * s); }
/* a + b * s */
static inline vec3 v3_madd(vec3 a, vec3 b, float s)
{
    return v3(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s);
}
static inline float v3_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline vec3 v3_cross(vec3 a, vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline float v3_length(vec3 a) { return sqrtf(v3_dot(a, a)); }
/* a / |a|; the caller guarantees a is not zero. */
static inline vec3 v3_normalize(vec3 a) { return v3_scale(a, 1.0f / v3_length(a)); }
static inline float v3_avg(vec3 a) { return (a.x + a.y + a.z) * (1.0f / 3.0f); }
static inline float v3_max(vec3 a)
{
    float m = a.x > a.y ? a.x : a.y;
    return m > a.z ? m : a.z;
}
static inline float v3_get(vec3 a, int axis) { return axis == 0 ? a.x : axis == 1 ? a.y : a.z; }

/* An orthonormal basis (t, b) completing the unit vector n (Duff et al. 2017). */
static inline void v3_basis(vec3 n, vec3 *t, vec3 *b)
{
    float sign = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (sign + n.z);
    float c = n.x * n.y * a;
    *t = v3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
    *b = v3(c, sign + n.y * n.y * a, -n.y);
}

#endif /* DCRENDER_VEC3_H */
