/*
 * scene.h - the media the benchmark renders, each in a committed context,
 * with a camera and lights chosen by the section that uses it.
 */
#ifndef BENCH_SCENE_H
#define BENCH_SCENE_H

#include "camera.h"
#include "decoupled.h"
#include "dense_copy_shader.h"
#include "lights.h"
#include "shader_params.h"
#include "timed_shader.h"

/* Where the benchmark finds its inputs and puts its outputs. */
typedef struct bench_paths {
    const char *data_dir;   /* holds vdb/wdas_cloud_sixteenth.vdb, vdb/smoke.vdb */
    const char *plugin_dir; /* holds vdb.so and noise.so */
    const char *out_dir;    /* results, plots, cached references */
    const char *dcrender;   /* the host renderer, for the threads and batch sections */
    const char *python;     /* the project's Python (build/venv), for the batch section */
    const char *python_path; /* the folder of the decoupled package (python/) */
    const char *batch_script; /* bench/batch_python.py */
    const char *mitsuba_script; /* bench/mitsuba_bench.py, for the mitsuba section */
    const char *mitsuba_path;   /* hosts/mitsuba (its scenes module), for the mitsuba section */
} bench_paths;

typedef enum medium_kind {
    MEDIUM_DENSE,       /* "bench_dense": fixed step count, every step scatters */
    MEDIUM_CLOUD,       /* the WDAS cloud (1/16 resolution) through vdb.so */
    MEDIUM_SMOKE,       /* smoke.vdb through vdb.so */
    MEDIUM_HOMOGENEOUS, /* the built-in constant medium */
    MEDIUM_FOG_CLOUD,   /* two volumes: a noise cloud (noise.so) inside a box of thin
                           homogeneous fog (scene.c gives their shapes) */
    MEDIUM_CLOUD_DENSE_COPY /* the WDAS cloud copied from vdb.so into a dense array behind a
                               trilinear in-process shader (dense_copy_shader.h) */
} medium_kind;

/* The fog-cloud medium: a noise sphere of this radius at the origin
 * (fractal noise of FOG_CLOUD_OCTAVES octaves), inside the fog box
 * [FOG_LOWER, FOG_UPPER]. */
#define FOG_CLOUD_RADIUS 1.0f
#define FOG_CLOUD_OCTAVES 4
#define FOG_LOWER_XYZ {-3.0f, -1.6f, -2.5f}
#define FOG_UPPER_XYZ {3.0f, 2.4f, 2.5f}

typedef struct scene_options {
    medium_kind medium;
    int dense_samples;          /* MEDIUM_DENSE: steps per interval at rate 1 */
    float density;              /* dense: mean extinction; vdb: density_scale; homogeneous: sigma_t */
    float albedo;
    float g;                    /* vdb and homogeneous */
    int timed;                  /* wrap the shader in the timing shim */
    const dc_allocator *allocator; /* NULL: the library's default */
    int own_instance;           /* also instantiate the shader outside the context
                                   (one-volume media only) */
    float fog;                  /* fog-cloud: the fog's extinction (density is the cloud's) */
    int levels;                 /* vdb: levels of detail built (vdb.so's `levels`), 0 = none */
} scene_options;

typedef struct scene {
    dc_context *ctx;
    const dc_shader_desc *inner; /* the medium's shader (fog-cloud: the cloud's) */
    timed_shader timed;          /* in use when options.timed */
    dense_copy_shader dense_copy; /* in use for MEDIUM_CLOUD_DENSE_COPY */
    shader_instance own;         /* when options.own_instance */
    int has_own;
    float lower[3], upper[3];    /* world bounds of the medium */
    camera cam;
    light_set lights;
    scene_options options;
} scene;

/*! scene_create() : build and commit the context for opt. The scene must
 *  not move afterwards (the context holds pointers into it). The camera and
 *  lights are left for the caller. @return DC_OK or the failure (message on
 *  stderr). */
dc_status scene_create(scene *sc, const bench_paths *paths, const scene_options *opt);

/*! scene_destroy() : release the context and the own instance. */
void scene_destroy(scene *sc);

/*! scene_center() / scene_extent() : centre and size of the world bounds. */
void scene_center(const scene *sc, float out[3]);
void scene_extent(const scene *sc, float out[3]);

#endif
