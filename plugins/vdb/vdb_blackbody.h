/*
 * vdb_blackbody.h - the colour of a black body at a temperature, for
 * temperature-driven emission (fire). Plain C99, no OpenVDB.
 */
#ifndef DC_VDB_BLACKBODY_H
#define DC_VDB_BLACKBODY_H

#ifdef __cplusplus
extern "C" {
#endif

/* Temperatures outside this range are clamped to it (kelvin). */
#define VDB_BLACKBODY_MIN_K 500.0
#define VDB_BLACKBODY_MAX_K 15000.0

/* CIE 1931 XYZ of Planck's law at kelvin, integrated over 360..830 nm
 * against the CIE 1931 2-degree colour matching functions (Wyman, Sloan and
 * Shirley's multi-lobe fit, JCGT 2013), in arbitrary but consistent units.
 * kelvin must be > 0. Cannot fail. */
void vdb_blackbody_xyz(double kelvin, double xyz[3]);

/* Linear Rec.709 (sRGB primaries, D65 white) colour of a black body,
 * normalised to luminance Y = 1: the hue of the glow, not its brightness.
 * Components outside the gamut are clipped at 0. kelvin is clamped to
 * [VDB_BLACKBODY_MIN_K, VDB_BLACKBODY_MAX_K]. Cannot fail. */
void vdb_blackbody_rgb(double kelvin, float rgb[3]);

/* A lookup table of vdb_blackbody_rgb() for fast per-sample use: entries
 * every VDB_BLACKBODY_TABLE_STEP kelvin over the clamped range. */
#define VDB_BLACKBODY_TABLE_STEP 25.0
#define VDB_BLACKBODY_TABLE_SIZE 581 /* (MAX_K - MIN_K) / STEP + 1 */

typedef struct vdb_blackbody_table {
    float rgb[VDB_BLACKBODY_TABLE_SIZE][3];
} vdb_blackbody_table;

/* Fill the table (about half a million exp() calls: do it once, at init). */
void vdb_blackbody_table_init(vdb_blackbody_table *table);

/* vdb_blackbody_rgb() interpolated linearly from the table. NaN reads as the
 * low end. [thread-safe] on a filled table. */
void vdb_blackbody_table_rgb(const vdb_blackbody_table *table, float kelvin, float rgb[3]);

#ifdef __cplusplus
}
#endif

#endif
