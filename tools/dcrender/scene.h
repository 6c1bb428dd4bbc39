/*
 * scene.h - what dcrender renders: camera, film, lights, surfaces, the
 * integrator settings, and a committed dc_context holding the volumes.
 * Loaded from a JSON scene file by scene_load() (see docs/SCENE.md).
 */
#ifndef DCRENDER_SCENE_H
#define DCRENDER_SCENE_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* uint64_t */

#include "decoupled.h" /* dc_context, dc_estimator, dc_jitter */
#include "vec3.h"

/*==== Camera and film =====================================================*/

typedef enum camera_kind { CAMERA_PERSPECTIVE, CAMERA_ORTHOGRAPHIC } camera_kind;

typedef struct camera {
    camera_kind kind;
    vec3 position, look_at, up;
    int left_handed;          /* image right = up x forward (POV-Ray) instead of forward x up */
    float fov_degrees;        /* perspective: full vertical field of view */
    float view_width, view_height; /* orthographic: size of the view in world units */
    float shutter[2];         /* open, close: each camera sample takes one time in it (dc_ray.time) */
    /* Derived by scene_load(): an orthonormal frame. */
    vec3 forward, right, true_up;
} camera;

typedef struct film {
    int width, height;
    int samples;         /* per pixel */
    int pixel_center;    /* 1: every sample goes through the pixel centre */
    uint64_t seed;
    int crop[4];         /* x0, y0, x1, y1: pixels [x0, x1) x [y0, y1) are rendered */
    int aovs;            /* 1: also write the separable terms as layers of the EXR */
} film;

/*==== Lights ==============================================================*/

/* The lights are the library's (dc_light, dc_lights): volume points choose
 * among them per sample, surface points loop over them. */
#define SCENE_MAX_LIGHTS 64

/*==== Surfaces ============================================================*/

typedef enum surface_kind { SURFACE_PLANE, SURFACE_SPHERE, SURFACE_BOX } surface_kind;

typedef struct surface {
    surface_kind kind;
    vec3 point, normal;       /* plane: a point on it and its unit normal */
    vec3 center;              /* sphere */
    float radius;
    vec3 lower, upper;        /* box: axis-aligned corners */
    vec3 diffuse;             /* Lambertian albedo */
    vec3 emission;            /* emitted radiance */
    vec3 mirror;              /* specular reflectance */
} surface;

/*==== Integrator ==========================================================*/

#define INDIRECT_SAMPLES_MAX 16 /* integrator.indirect_samples (a stack array per bounce) */

typedef struct integrator {
    dc_estimator estimator;
    float step_rate;          /* camera rays */
    float shadow_step_rate;   /* shadow rays */
    float indirect_step_rate; /* rays continuing a path after a volume scatter */
    uint32_t light_samples;   /* L: distance samples per camera ray (decoupled) */
    dc_jitter jitter;
    int max_bounces;          /* volume scattering events after the first; 0 = single scattering */
    int roulette_depth;       /* from this many bounces on, paths end by Russian roulette */
    int free_flight_depth;    /* from this bounce on, indirect rays use free flight (0: never) */
    int indirect_samples;     /* paths continued from each camera ray's record (splitting) */
    enum { SAMPLER_LIBRARY = 0, SAMPLER_SOBOL = 1 } sampler; /* of the camera rays' decisions */
    int max_mirror_depth;     /* mirror reflections followed per path */
    dc_distance_sampling distance_sampling; /* decoupled: sigma_s T, or with equiangular MIS */
    int light_mis;            /* light and phase sampling combined by MIS (area lights) */
    /* Levels of detail of the rays continuing a path at bounce b (1 the
     * first) and their shadow rays: lod_bounce[min(b, 8) - 1]
     * (dc_path_options.lod_bounce); all 0 by default. */
    uint32_t lod_bounce[DC_PATH_LOD_BOUNCES];
} integrator;

/*==== Scene ===============================================================*/

typedef struct scene {
    camera camera;
    film film;
    vec3 background;          /* radiance of rays that escape */
    dc_light *lights;         /* as the file gives them */
    int light_count;
    dc_lights *light_set;     /* the same, for the library: choice, MIS, surface occlusion */
    surface *surfaces;
    int surface_count;
    integrator integrator;
    dc_context *ctx;          /* the volumes; committed */
    int volume_count;
    int light_groups;         /* 1 + the highest light group */
    uint64_t source_hash;     /* scene_identity_hash() of the file's bytes (frames.h) */
} scene;

/* Options of scene_load() that do not come from the file. */
typedef struct scene_load_options {
    const char *plugin_path; /* colon-separated plugin folders, or NULL */
    /* 1: a volume's 'plugin' (or 'shader') may not name a file: shaders
     * come only from the built-ins and from plugins found by name on the
     * plugin path (then $DC_PLUGIN_PATH). A scene from an untrusted source
     * cannot make the renderer dlopen() a file of its choosing. */
    int no_scene_plugins;
    /* The render's cancel flag, handed to the library
     * (dc_context_desc.cancel) so that walks inside one ray stop too: calls
     * then return DC_ERROR_CANCELLED. NULL: none. */
    const volatile int32_t *cancel;
    /* The frame of a shot being rendered (has_frame 1): keyframed values
     * take their value at it, and file parameters with a frame pattern
     * name its file (frames.h). has_frame 0: the scene may have neither. */
    int has_frame;
    int frame;
} scene_load_options;

/*! scene_load() : parse the JSON scene file at path, build and commit its
 *  volumes. Relative paths inside the file (plugins, file parameters) are
 *  taken relative to the file's folder.
 *  @return 0, or -1 with a message naming the file, the line and column (for
 *  syntax errors) or the JSON path of the offending value in err. On failure
 *  *out is left empty and needs no scene_free(). */
int scene_load(const char *path, const scene_load_options *opt, scene *out, char *err,
               size_t err_size);

/*! scene_load_text() : scene_load() of the len bytes at text, as if read
 *  from a file at path (which names it in messages and is the folder
 *  relative paths start from). The text need not be NUL-terminated. */
int scene_load_text(const char *path, const char *text, size_t len,
                    const scene_load_options *opt, scene *out, char *err, size_t err_size);

/*! scene_set_crop() : restrict rendering to pixels [x0, x1) x [y0, y1).
 *  @return 0, or -1 with a message if the window is empty or leaves the film. */
int scene_set_crop(scene *sc, const int crop[4], char *err, size_t err_size);

/*! scene_free() : destroy the context and free the arrays. */
void scene_free(scene *sc);

#endif /* DCRENDER_SCENE_H */
