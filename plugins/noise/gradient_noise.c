/*
 * gradient_noise.c - Perlin-style gradient noise (Perlin 1985, with the C2
 * quintic fade and the twelve cube-edge gradients of Perlin 2002) and the
 * fractal sum the hypertexture of Perlin & Hoffert (1989) is built from.
 *
 * Each lattice point gets a pseudo-random gradient g from a hash of its
 * integer coordinates and the seed. Inside a cell the noise is the
 * fade-weighted trilinear blend of the eight corner ramps g . (p - corner).
 *
 * Why |noise| <= 1.5 (GRADIENT_NOISE_BOUND): the blend weights are
 * non-negative and sum to 1, and each edge gradient has two components of
 * +-1 and one 0, so |g . d| <= |d_x| + |d_y| + |d_z|. The x terms of the
 * blend sum to (1 - u(f)) f + u(f) (1 - f), where f is the fractional
 * coordinate and u the fade; that equals 1/2 + (f - 1/2)(1 - 2 u(f)), which
 * is at most 1/2 because u is increasing with u(1/2) = 1/2. The same holds
 * for y and z, so the whole blend is at most 3/2 in magnitude.
 */
#include <math.h> /* floorf, powf, fabsf, fmod, isfinite */

#include "gradient_noise.h"

/* A 32-bit integer finaliser (xor-shift-multiply); every input bit affects
 * every output bit. */
static uint32_t hash_mix(uint32_t h)
{
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return h;
}

/* Hash of a lattice point; the odd multipliers spread neighbours apart
 * before the finaliser. */
static uint32_t lattice_hash(int32_t ix, int32_t iy, int32_t iz, uint32_t seed)
{
    return hash_mix((uint32_t)ix * 0x9e3779b1u + (uint32_t)iy * 0x85ebca77u +
                    (uint32_t)iz * 0xc2b2ae3du + seed * 0x27d4eb2fu);
}

/* The twelve directions to the edge midpoints of a cube: no axis is
 * favoured, and a dot product with one costs two additions. */
static const signed char edge_gradients[12][3] = {
    {1, 1, 0}, {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0},
    {1, 0, 1}, {-1, 0, 1}, {1, 0, -1}, {-1, 0, -1},
    {0, 1, 1}, {0, -1, 1}, {0, 1, -1}, {0, -1, -1},
};

/* The corner's ramp g . d at offset d from the corner. */
static float corner_ramp(uint32_t hash, float dx, float dy, float dz)
{
    const signed char *g = edge_gradients[(hash >> 8) % 12u];
    return (float)g[0] * dx + (float)g[1] * dy + (float)g[2] * dz;
}

/* 6t^5 - 15t^4 + 10t^3: zero first and second derivatives at 0 and 1. */
static float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

static float lerp(float a, float b, float t) { return a + t * (b - a); }

/* The lattice coordinate of an integer-valued float, wrapped modulo 2^32
 * (the lattice hash sees 32 bits): the plain conversion is undefined past
 * the int32 range, which far points at high frequencies reach. */
static int32_t lattice_coordinate(float f)
{
    if (fabsf(f) < 2147483648.0f) return (int32_t)f;
    if (!isfinite(f)) return 0;
    double w = fmod((double)f, 4294967296.0);
    if (w < 0.0) w += 4294967296.0;
    return (int32_t)(uint32_t)w;
}

float gradient_noise(float x, float y, float z, uint32_t seed)
{
    const float fx = floorf(x), fy = floorf(y), fz = floorf(z);
    const int32_t ix = lattice_coordinate(fx), iy = lattice_coordinate(fy), iz = lattice_coordinate(fz);
    const float dx = x - fx, dy = y - fy, dz = z - fz;

    const float n000 = corner_ramp(lattice_hash(ix, iy, iz, seed), dx, dy, dz);
    const float n100 = corner_ramp(lattice_hash(ix + 1, iy, iz, seed), dx - 1.0f, dy, dz);
    const float n010 = corner_ramp(lattice_hash(ix, iy + 1, iz, seed), dx, dy - 1.0f, dz);
    const float n110 = corner_ramp(lattice_hash(ix + 1, iy + 1, iz, seed), dx - 1.0f, dy - 1.0f, dz);
    const float n001 = corner_ramp(lattice_hash(ix, iy, iz + 1, seed), dx, dy, dz - 1.0f);
    const float n101 = corner_ramp(lattice_hash(ix + 1, iy, iz + 1, seed), dx - 1.0f, dy, dz - 1.0f);
    const float n011 = corner_ramp(lattice_hash(ix, iy + 1, iz + 1, seed), dx, dy - 1.0f, dz - 1.0f);
    const float n111 =
        corner_ramp(lattice_hash(ix + 1, iy + 1, iz + 1, seed), dx - 1.0f, dy - 1.0f, dz - 1.0f);

    const float u = fade(dx), v = fade(dy), w = fade(dz);
    const float nx00 = lerp(n000, n100, u), nx10 = lerp(n010, n110, u);
    const float nx01 = lerp(n001, n101, u), nx11 = lerp(n011, n111, u);
    return lerp(lerp(nx00, nx10, v), lerp(nx01, nx11, v), w);
}

/* A fraction in [0, 1) from a hash. */
static float hash_fraction(uint32_t h) { return (float)(h >> 8) * (1.0f / 16777216.0f); }

float fbm(const fbm_settings *s, float x, float y, float z)
{
    float sum = 0.0f, norm = 0.0f, amplitude = 1.0f, frequency = s->frequency;
    for (int k = 0; k < s->octaves; ++k) {
        /* A seed and a sub-cell offset per octave: with an integer lacunarity
         * the lattices would otherwise coincide and every octave would vanish
         * at the same points. */
        const uint32_t seed = hash_mix(s->seed + 0x9e3779b9u * (uint32_t)k);
        const float ox = hash_fraction(hash_mix(seed ^ 0x1u));
        const float oy = hash_fraction(hash_mix(seed ^ 0x2u));
        const float oz = hash_fraction(hash_mix(seed ^ 0x3u));
        sum += amplitude * gradient_noise(x * frequency + ox, y * frequency + oy,
                                          z * frequency + oz, seed);
        norm += amplitude;
        amplitude *= s->gain;
        frequency *= s->lacunarity;
    }
    return sum / norm;
}

float fbm_finest_wavelength(const fbm_settings *s)
{
    return 1.0f / (s->frequency * powf(s->lacunarity, (float)(s->octaves - 1)));
}
