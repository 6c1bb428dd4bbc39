/*
 * decoupled.h - host API of the decoupled library: render heterogeneous
 * participating media with decoupled ray marching (Kulla & Fajardo 2012).
 *
 * Life cycle:
 *   dc_context_create -> dc_volume_create / dc_volume_set_* -> dc_context_commit
 *   -> per thread: dc_segments_create, then per ray dc_march / dc_estimate ...
 *   -> dc_segments_destroy -> dc_context_destroy
 *
 * Editing and committing happen on one thread ([build-time]). After
 * dc_context_commit() the context is read-only and may be shared by any
 * number of threads ([thread-safe]); every per-ray call then takes a
 * dc_segments, a per-thread buffer that must not be shared
 * ([per-thread buffer]).
 *
 * Errors: every fallible call returns a dc_status. The message naming the
 * culprit goes to the context's error callback and is kept for
 * dc_context_last_error_message() (build-time calls) or
 * dc_segments_last_error_message() (per-ray calls).
 *
 * Units: world units for distances, coefficients per world unit, radiance
 * in whatever units the host's lights use. Colours are linear RGB.
 * Ray directions need not be unit length: the library normalises them, and
 * t is always a distance in world units along the unit direction, so a ray
 * is the set of points org + t * dir / |dir| for t in [tmin, tmax].
 *
 * Versions and struct sizes - one rule for every struct (since 0.3):
 *   - A struct whose first field is struct_size may grow at its end in a
 *     later minor version; nothing else about it changes. Fields are never
 *     removed, reordered or retyped.
 *   - Inputs (dc_context_desc, dc_march_options, dc_estimate_options,
 *     dc_light, dc_lights_desc, dc_path_options): fill them with their
 *     _init() macro, which sets struct_size to the size your header knows,
 *     then set fields. The library reads at most struct_size bytes; fields
 *     past it take their defaults. A struct_size below the struct's first
 *     release, or above this library's own (a host built against a newer
 *     header), is refused with both sizes in the message.
 *   - Outputs (dc_counters, dc_collision, dc_bounce, dc_aovs,
 *     dc_scatter_sample, dc_path_result, the dc_light_query of
 *     dc_lights_sample): set struct_size to sizeof before the call. The
 *     library writes at most struct_size bytes (it never clears past
 *     them); a struct_size below the struct's first release, or above
 *     this library's own (fields it cannot fill), is refused.
 *   - Callback outputs (dc_light_query): the library sets
 *     struct_size and clears the struct before the call; the host fills the
 *     fields its header knows and leaves the rest.
 *   - Structs without struct_size (dc_ray, dc_segment, dc_distance_sample,
 *     dc_estimate_result, dc_stats, dc_phase, dc_allocator) and the
 *     embedded dc_march_settings are frozen: they never change. A struct
 *     that grows is never embedded in another.
 *   Behaviour added in a minor version is opt-in, or it comes with the
 *   struct size of that version: a host built against an older header gets
 *   what that header promised. Additions are marked "since 0.x"; entry
 *   points kept only for older hosts are marked DC_DEPRECATED with their
 *   replacement (define DC_WARN_DEPRECATED before including this header to
 *   have the compiler warn at each use).
 *
 * Randomness - one rule: every random decision of a call is a hash of the
 * seed of the ray it is made for (dc_ray.seed, or the seed argument of a
 * call without a ray), unless the host gives its own sampler
 * (dc_estimate_options.sampler), which then makes every decision it has a
 * dimension for (DC_SAMPLE_*). Calls that take explicit uniforms u[] use
 * them for the decisions they name and the seed for the rest. The same
 * seed gives the same bits on any thread and any batch split.
 *
 * "Nothing scatters" - one outcome: a call that samples a scattering point
 * returns DC_OK and says so in its result (dc_bounce.scattered = 0,
 * dc_scatter_sample.scattered = 0, dc_collision.event != DC_EVENT_SCATTERED).
 * Only the deprecated dc_segments_sample_distance() keeps its 0.1 answer,
 * DC_ERROR_INVALID_OPERATION.
 */
#ifndef DECOUPLED_H
#define DECOUPLED_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* uint32_t, uint64_t */

#include "decoupled_shader.h" /* dc_status, shader and parameter descriptors */

#ifdef __cplusplus
extern "C" {
#endif

/*==== Version =============================================================*/

#define DC_VERSION_MAJOR 0
#define DC_VERSION_MINOR 3
#define DC_VERSION_PATCH 0
#define DC_VERSION_NUMBER (DC_VERSION_MAJOR * 10000 + DC_VERSION_MINOR * 100 + DC_VERSION_PATCH)
#define DC_VERSION_STRING "0.3.0"

#if defined(_WIN32)
#if defined(DC_BUILDING_LIB)
#define DC_API __declspec(dllexport)
#else
#define DC_API __declspec(dllimport)
#endif
#elif defined(__GNUC__)
#define DC_API __attribute__((visibility("default")))
#else
#define DC_API
#endif

/* Marks an entry point or field kept for older hosts; the argument names
 * its replacement. Silent unless the host defines DC_WARN_DEPRECATED. */
#if defined(DC_WARN_DEPRECATED) && (defined(__GNUC__) || defined(__clang__))
#define DC_DEPRECATED(replacement) __attribute__((deprecated("use " replacement)))
#elif defined(DC_WARN_DEPRECATED) && defined(_MSC_VER)
#define DC_DEPRECATED(replacement) __declspec(deprecated("use " replacement))
#else
#define DC_DEPRECATED(replacement)
#endif

/*! dc_version_number() : DC_VERSION_NUMBER of the library actually linked;
 *  compare with the header's to catch a mismatch. Cannot fail. [thread-safe] */
DC_API unsigned dc_version_number(void);

/*! dc_version_string() : "MAJOR.MINOR.PATCH" of the linked library, static
 *  storage. Cannot fail. [thread-safe] */
DC_API const char *dc_version_string(void);

/*! dc_status_string() : the enum name of a status ("DC_ERROR_IO"), static
 *  storage; "DC_ERROR_UNKNOWN" for values this version does not know.
 *  Cannot fail. [thread-safe] */
DC_API const char *dc_status_string(dc_status status);

/*! dc_param_type_string() : the OSL-style name of a parameter type ("float",
 *  "int", "color", "vector", "point", "string"), static storage; "unknown"
 *  for values this version does not know. Cannot fail. [thread-safe] */
DC_API const char *dc_param_type_string(dc_param_type type);

/*==== Handles =============================================================*/

typedef struct dc_context dc_context;   /* plugins, volumes, settings */
typedef struct dc_volume dc_volume;     /* one shader instance, owned by its context */
typedef struct dc_plugin dc_plugin;     /* one loaded shared object, owned by its context */
typedef struct dc_segments dc_segments; /* per-thread march record + scratch + stats */

/*==== Context =============================================================*/

/* Optional allocator. alloc returns memory aligned to at least align bytes
 * (a power of two) or NULL; free accepts NULL. Both must be thread-safe:
 * dc_segments buffers may be created and grown from several threads. */
typedef struct dc_allocator {
    void *(*alloc)(void *user, size_t size, size_t align);
    void (*free)(void *user, void *ptr);
    void *user;
} dc_allocator;

/* Receives every error message. Called from the thread that failed, so it
 * must be thread-safe if per-ray calls are made from several threads. */
typedef void (*dc_error_fn)(void *user, dc_status status, const char *message);

/* Creation options. Call dc_context_desc_init(), or zero-initialise: a
 * struct_size of 0 reads as the 0.1 layout, whose zero fields are all
 * defaults. */
typedef struct dc_context_desc {
    uint32_t struct_size;           /* sizeof(dc_context_desc), or 0 (the 0.1 layout) */
    const dc_allocator *allocator;  /* NULL: aligned malloc; copied */
    dc_error_fn error_fn;           /* NULL: messages are only kept */
    void *error_user;
    const char *plugin_path;        /* colon-separated folders searched before
                                       $DC_PLUGIN_PATH; NULL for none; copied */
    uint32_t flags;                 /* DC_CONTEXT_* bits, default 0 */
    /* Since 0.2: the host's own services for shaders, e.g. its log and its
     * asset resolver. When set, shader messages go to host->log (before
     * commit, DC_LOG_ERROR messages also become part of the library's error
     * message), and host->resolve_path finds the files shaders open (VDB
     * files). Either function may be NULL to keep the library's (messages
     * to stderr; paths opened as given, regular files only). Not copied:
     * the table must outlive the context; its functions must be
     * thread-safe. NULL: the library's services. */
    const dc_host *host;
    /* Since 0.2: a cancel flag the host owns (and must keep alive with the
     * context). Every walk reads it at least once per batch of steps (256
     * points, 64 on shadow rays) and dc_estimate between light samples;
     * once it is nonzero, per-ray calls return DC_ERROR_CANCELLED promptly,
     * leaving an empty record. Set it from any thread or a signal handler;
     * it is read with an atomic load. NULL: never cancelled. */
    const volatile int32_t *cancel;
} dc_context_desc;

/* dc_context_desc.flags: register no built-in shaders, so that a plugin of
 * the same name (e.g. homogeneous.so) can be loaded and inspected. */
#define DC_CONTEXT_NO_BUILTINS 0x1u

/*! dc_context_desc_init() : fill *desc with the defaults (struct_size from
 *  the caller's header: a macro over dc_context_desc_init_size). Cannot
 *  fail; NULL is a no-op. [thread-safe] */
DC_API void dc_context_desc_init_size(dc_context_desc *desc, size_t size);
#define dc_context_desc_init(desc) dc_context_desc_init_size((desc), sizeof *(desc))

/*! dc_context_create() : make a context with the built-in shaders
 *  ("homogeneous") registered, unless desc->flags has
 *  DC_CONTEXT_NO_BUILTINS. desc may be NULL for defaults.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (out NULL, bad struct_size) |
 *  DC_ERROR_OUT_OF_MEMORY. On failure *out is NULL and the message goes to
 *  desc->error_fn (there is no context to keep it; the library has no
 *  global state).
 *  Ownership: the caller owns *out and frees it with dc_context_destroy().
 *  [thread-safe] */
DC_API dc_status dc_context_create(const dc_context_desc *desc, dc_context **out);

/*! dc_context_destroy() : release every volume (shader release() callbacks),
 *  unload plugins, free the context. NULL is a no-op. No dc_segments made
 *  from it may be used afterwards. [build-time] */
DC_API void dc_context_destroy(dc_context *ctx);

/*! dc_context_set_error_callback() : replace the error callback (NULL: none).
 *  Cannot fail. [build-time] */
DC_API void dc_context_set_error_callback(dc_context *ctx, dc_error_fn fn, void *user);

/*! dc_context_last_error_message() : the message of the last failed
 *  build-time call on ctx ("" if none); with ctx NULL, a static note that
 *  create failures are reported through desc->error_fn. Valid until the next
 *  failure on ctx. Ownership: stays with the library. [build-time] */
DC_API const char *dc_context_last_error_message(const dc_context *ctx);

/*! dc_context_commit() : run every volume's shader init(), gather bounds and
 *  freeze the context. Afterwards it is read-only and [thread-safe].
 *  @return DC_OK | DC_ERROR_INVALID_OPERATION (already committed) |
 *  DC_ERROR_PLUGIN_FAILED (a shader's init() failed: the message names the
 *  volume and carries the shader's own reason) | DC_ERROR_OUT_OF_MEMORY.
 *  A failed commit leaves the context uncommitted and editable. [build-time] */
DC_API dc_status dc_context_commit(dc_context *ctx);

/*! dc_context_is_committed() : 1 after a successful commit, else 0. */
DC_API int dc_context_is_committed(const dc_context *ctx);

/*! dc_context_bounds() : world-space box around every volume (lower > upper
 *  when there are none). @return DC_OK | DC_ERROR_INVALID_OPERATION (not
 *  committed; the message goes on the context) | DC_ERROR_INVALID_ARGUMENT
 *  (NULL). On a committed context it keeps no message (the status says it
 *  all), so it is [thread-safe] there. */
DC_API dc_status dc_context_bounds(const dc_context *ctx, float lower[3], float upper[3]);

/*==== Plugins and shaders =================================================*/

/*! dc_context_load_plugin() : dlopen a shader plugin and register its
 *  shaders. path_or_name is a file path (contains '/' or ends in ".so"), or a
 *  plugin name looked up as NAME.so in the context's plugin_path, then in
 *  $DC_PLUGIN_PATH. Loading the same file twice returns the first handle.
 *  @return DC_OK | DC_ERROR_IO (missing, unreadable, not a shared object) |
 *  DC_ERROR_PLUGIN_ABI (no entry symbol, major mismatch, struct too small) |
 *  DC_ERROR_PLUGIN_FAILED (entry failed) | DC_ERROR_INVALID_ARGUMENT (a
 *  shader name already registered, a malformed descriptor) |
 *  DC_ERROR_INVALID_OPERATION (committed). Every message names the file.
 *  On failure nothing is registered and the context stays usable.
 *  Ownership: *out (may be NULL) stays owned by the context. [build-time] */
DC_API dc_status dc_context_load_plugin(dc_context *ctx, const char *path_or_name,
                                        dc_plugin **out);

/*! dc_context_register_plugin() : register an in-process plugin table (as a
 *  plugin's entry would return it). The table must outlive the context.
 *  @return as dc_context_load_plugin(), minus DC_ERROR_IO. [build-time] */
DC_API dc_status dc_context_register_plugin(dc_context *ctx, const dc_plugin_desc *desc,
                                            dc_plugin **out);

/*! dc_plugin_desc_get() : the plugin's descriptor table (its shaders and
 *  their parameters), for tools such as dcinfo. Ownership: the plugin's.
 *  Cannot fail for a valid handle. [thread-safe] */
DC_API const dc_plugin_desc *dc_plugin_desc_get(const dc_plugin *plugin);

/*! dc_plugin_path() : the file the plugin was loaded from ("" for built-in or
 *  registered tables). Ownership: the context's. [thread-safe] */
DC_API const char *dc_plugin_path(const dc_plugin *plugin);

/*! dc_context_find_shader() : the descriptor of a registered shader, or NULL
 *  (also for NULL arguments). [build-time] before commit (loading a plugin
 *  grows the table it reads); [thread-safe] once the context is committed. */
DC_API const dc_shader_desc *dc_context_find_shader(const dc_context *ctx, const char *name);

/*==== Volumes =============================================================*/

/*! dc_volume_create() : a new instance of the shader called shader_name,
 *  with every parameter at its default and an identity transform. When no
 *  shader of that name is registered and the name is a plain identifier
 *  (letters, digits, '_'), a plugin NAME.so is looked up in the folders of
 *  the plugin path (desc.plugin_path, then $DC_PLUGIN_PATH) and loaded.
 *  Nothing else is ever loaded implicitly: not the current folder, not a
 *  name with '/' or '.' in it; the message lists the folders searched.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (unknown shader: the message
 *  names it) | DC_ERROR_INVALID_OPERATION (committed) | DC_ERROR_OUT_OF_MEMORY.
 *  Ownership: the context owns *out. [build-time] */
DC_API dc_status dc_volume_create(dc_context *ctx, const char *shader_name, dc_volume **out);

/*! dc_volume_set_name() : a label used in messages (default "volume N").
 *  Copied. @return DC_OK | DC_ERROR_INVALID_ARGUMENT | _INVALID_OPERATION. */
DC_API dc_status dc_volume_set_name(dc_volume *vol, const char *name);

/*! dc_volume_set_param() : set a parameter by name. data points at count
 *  elements of the parameter's type (float, int32_t, float[3] or
 *  const char *); count is 1 for scalars and array_length for arrays.
 *  Strings are copied.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (unknown name, wrong type or
 *  count, non-finite number, value outside the declared min/max: the message
 *  names shader, parameter and value) | DC_ERROR_INVALID_OPERATION
 *  (committed) | DC_ERROR_OUT_OF_MEMORY. [build-time] */
DC_API dc_status dc_volume_set_param(dc_volume *vol, const char *name, dc_param_type type,
                                     const void *data, uint32_t count);

/* Typed shorthands for dc_volume_set_param(); same codes. [build-time] */
DC_API dc_status dc_volume_set_float(dc_volume *vol, const char *name, float value);
DC_API dc_status dc_volume_set_int(dc_volume *vol, const char *name, int value);
DC_API dc_status dc_volume_set_color(dc_volume *vol, const char *name, const float rgb[3]);
/* Accepts VECTOR and POINT parameters. */
DC_API dc_status dc_volume_set_vector(dc_volume *vol, const char *name, const float xyz[3]);
DC_API dc_status dc_volume_set_string(dc_volume *vol, const char *name, const char *value);

/*! dc_volume_set_transform() : object-to-world affine transform, row-major
 *  4x4 (m[12..15] must be 0 0 0 1), p_world = M * p_object.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (non-finite, not affine,
 *  singular) | DC_ERROR_INVALID_OPERATION (committed). [build-time] */
DC_API dc_status dc_volume_set_transform(dc_volume *vol, const float m[16]);

/*! dc_volume_set_motion() : a transform that moves during the shutter:
 *  count samples (2 to DC_MAX_MOTION_SAMPLES) of object-to-world transforms
 *  (row-major 4x4 each, as dc_volume_set_transform takes) at increasing
 *  times; a ray of dc_ray.time t sees the volume under the transform
 *  interpolated linearly between the samples around t (the first or last
 *  outside them). Linear interpolation of the matrices is exact for
 *  translation and scaling and approximates a rotation well when the
 *  samples are a few degrees apart. Replaces dc_volume_set_transform(); the
 *  world bounds cover every sample. Since 0.2.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (count, times not increasing
 *  or not finite, a matrix as dc_volume_set_transform refuses it, or an
 *  interpolated one that is singular) | DC_ERROR_INVALID_OPERATION
 *  (committed). [build-time] */
#define DC_MAX_MOTION_SAMPLES 8
DC_API dc_status dc_volume_set_motion(dc_volume *vol, uint32_t count, const float *times, const float *matrices);

/* Since 0.2: which rays see a volume, bits of dc_volume_set_visibility(). */
#define DC_VISIBLE_CAMERA 0x1u   /* camera rays: dc_march(), dc_estimate() with DC_RAY_CAMERA */
#define DC_VISIBLE_SHADOW 0x2u   /* casts shadows: dc_transmittance() and the shadow rays of
                                    every estimator */
#define DC_VISIBLE_INDIRECT 0x4u /* indirect rays: dc_march_as() and dc_estimate() with
                                    DC_RAY_INDIRECT */
#define DC_VISIBLE_ALL 0x7u

/*! dc_volume_set_visibility() : the rays that see the volume, DC_VISIBLE_*
 *  bits (default DC_VISIBLE_ALL). A volume no ray sees is allowed (it is
 *  kept, committed and ignored). Since 0.2.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (unknown bits) |
 *  DC_ERROR_INVALID_OPERATION (committed). [build-time] */
DC_API dc_status dc_volume_set_visibility(dc_volume *vol, uint32_t flags);

/*==== Phase functions =====================================================*/
/* The 0.1 Henyey-Greenstein helpers; deprecated: a dc_phase made by
 * dc_phase_init() (DC_PHASE_HG, DC_PHASE_ISOTROPIC) with dc_phase_eval() and
 * dc_phase_sample() does the same for every lobe type. cos_theta is the
 * cosine between the light's propagation direction and the scattered
 * direction: +1 is forward scattering. g is clamped to [-0.999, 0.999], as
 * shader output is (|g| = 1 is a delta, no density); NaN reads as 0. Values
 * are per steradian. Cannot fail. [thread-safe] */

DC_API DC_DEPRECATED("dc_phase_init(DC_PHASE_ISOTROPIC) and dc_phase_eval") float dc_phase_isotropic(void);
DC_API DC_DEPRECATED("dc_phase_init(DC_PHASE_HG) and dc_phase_eval") float dc_phase_hg(float g, float cos_theta);

/*! dc_phase_hg_sample() : draw a propagation direction after scattering a
 *  ray travelling along dir (unit), from two uniforms in [0, 1). Writes the
 *  unit direction to out and returns its pdf (= dc_phase_hg(g, cos)). */
DC_API DC_DEPRECATED("dc_phase_init(DC_PHASE_HG) and dc_phase_sample") float dc_phase_hg_sample(float g, const float dir[3], float u1, float u2, float out[3]);

/* Since 0.2 (ABI 1.1): phase functions as weighted lobes (dc_phase_type and
 * dc_phase_lobe are in decoupled_shader.h). A dc_phase is what a recorded
 * segment scatters with: the lobes of one volume, or where volumes overlap
 * the sigma_s-weighted mixture of theirs. Its weights sum to 1 in every
 * channel, so the phase function of channel c is
 *   f_c(cos) = sum_k lobes[k].weight[c] p_k(cos),
 * and directions are sampled from the channel average f(cos) = mean_c f_c,
 * whose density is the pdf every dc_phase_* call returns (per steradian). */

/* Most lobes of a dc_phase. Overlapping volumes whose lobes add up to more
 * have their smallest lobes folded, two at a time, into one
 * Henyey-Greenstein lobe of the same weight and mean cosine. */
#define DC_PHASE_MAX_LOBES 8

typedef struct dc_phase {
    uint32_t count;                          /* lobes in use, [1, DC_PHASE_MAX_LOBES] */
    dc_phase_lobe lobes[DC_PHASE_MAX_LOBES];
} dc_phase;

/*! dc_phase_init() : *out = one lobe of the given type with weight 1 in
 *  every channel; param as dc_phase_type documents (may be NULL for types
 *  without parameters).
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (unknown type, parameter out of
 *  range, NULL out). Cannot fail otherwise. [thread-safe] */
DC_API dc_status dc_phase_init(dc_phase *out, dc_phase_type type, const float param[3]);

/*! dc_phase_check() : validate a phase (count, types, parameters, weights
 *  that are finite, >= 0 and sum to 1 in every channel within 1e-4); on
 *  failure writes one sentence naming the lobe to why (may be NULL).
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT. [thread-safe] */
DC_API dc_status dc_phase_check(const dc_phase *phase, char *why, size_t why_size);

/*! dc_phase_eval() : the phase function per channel at cos_theta into value
 *  (may be NULL); returns the pdf of dc_phase_sample() for that cosine, the
 *  channel average. For a valid phase. [thread-safe] */
DC_API float dc_phase_eval(const dc_phase *phase, float cos_theta, float value[3]);

/*! dc_phase_sample() : draw the propagation direction after scattering a
 *  ray travelling along dir (unit): a lobe chosen by its channel-average
 *  weight with u[0], then its cosine by the lobe's exact inverse CDF with
 *  u[1] and the azimuth 2 pi u[2]; u in [0, 1). Writes the unit direction to
 *  out, the phase function per channel to value (may be NULL) and returns
 *  the pdf of out (the mixture's, not the chosen lobe's). [thread-safe] */
DC_API float dc_phase_sample(const dc_phase *phase, const float dir[3], const float u[3], float out[3],
                             float value[3]);

/*! dc_phase_mean_cosine() : the channel-average mean cosine of the phase
 *  (its "g"; for one HG lobe exactly g). [thread-safe] */
DC_API float dc_phase_mean_cosine(const dc_phase *phase);

/*! dc_phase_type_string() : the name of a type as scenes spell it ("hg",
 *  "double_hg", "rayleigh", "draine", "fournier_forand", "mie",
 *  "mie_hazy", "mie_murky", "isotropic"), static storage; "unknown"
 *  otherwise. [thread-safe] */
DC_API const char *dc_phase_type_string(dc_phase_type type);

/*! dc_phase_fournier_forand_slope() : the slope mu of the Fournier-Forand
 *  lobe whose backscatter fraction (the share of light scattered by more
 *  than 90 degrees) is b at refractive index n, for hosts that, like
 *  Blender, specify the lobe by b. @return mu in (3, 5), or NaN when no
 *  mu in that range gives b at n. [thread-safe] */
DC_API float dc_phase_fournier_forand_slope(float b, float n);

/*==== Rays and march options ==============================================*/

/* A ray org + t * dir, t in [tmin, tmax]. dir must be finite and non-zero;
 * tmax may be INFINITY. seed drives every random decision made for the ray
 * (counter-based hashing: the same seed gives the same answer). */
typedef struct dc_ray {
    float org[3];
    float dir[3];
    float tmin, tmax;
    float time;
    uint64_t seed;
} dc_ray;

/* Where each step's sample point goes. */
typedef enum dc_jitter {
    DC_JITTER_PER_STEP = 0, /* independent uniform offset per step (default) */
    DC_JITTER_PER_RAY = 1,  /* one offset shared by every step of the ray */
    DC_JITTER_MIDPOINT = 2  /* step midpoint: deterministic */
} dc_jitter;

/* Since 0.2: the kind of a primary ray, which decides the volumes it sees
 * (DC_VISIBLE_*). Shadow rays always see the volumes that cast shadows. */
typedef enum dc_ray_type {
    DC_RAY_CAMERA = 0,  /* seen from the camera (or a mirror): DC_VISIBLE_CAMERA */
    DC_RAY_INDIRECT = 1 /* after a scattering event: DC_VISIBLE_INDIRECT */
} dc_ray_type;

/* Since 0.3: how a shadow ray's transmittance is estimated. */
typedef enum dc_transmittance_method {
    DC_TRANSMITTANCE_MARCH = 0,         /* classic ray marching at step_rate with Russian roulette
                                           below rr_threshold: unbiased for the piecewise-constant
                                           model the record also uses, biased by the step */
    DC_TRANSMITTANCE_RATIO_TRACKING = 1, /* ratio tracking at the shaders' majorants (Novak et al.
                                           2014): unbiased, no step; every shader the ray meets
                                           needs majorant() */
    /* Unbiased ray marching (Kettunen, d'Eon, Pantaleoni & Novak 2021):
     * jittered equidistant combs of M points each, spread along the ray in
     * proportion to the shaders' majorants (the spans' own where a shader
     * describes spans; evenly where a shader has no majorant), and a power
     * series of exp(-tau) about one comb, to an order drawn by roulette
     * (0 with probability 0.9, else 2 and up, Bhanot-Kennedy at c = 2),
     * the expected value of which is exactly the transmittance of the true
     * medium. No bounding majorant is needed (a majorant only says where
     * the points go: one that does not bound costs variance, not bias), no
     * step, no roulette (rr_threshold and jitter are not read); the
     * estimate is exact, with no variance, where the extinction is
     * constant along the ray (or constant per volume, where majorants are
     * exact). M follows a control optical depth by Kettunen et al.'s rule
     * (4 points at depth 1, 15 at 10), times step_rate: the depth the
     * majorants bound where every volume on the ray has one, else the
     * estimate of a two-point pilot comb with random numbers of its own;
     * never the combs themselves. At most max_steps, and at most four
     * times the points of a march at step_rate. Cost: 1.32 M lookups per
     * ray on average (the order roulette's extra combs), plus the pilot.
     * When the roulette adds orders (one ray in ten) the estimate may fall
     * outside [0, 1]: rarely with the majorants' M (0.01% of the bench's
     * cloud and smoke estimates), often where combs are few for the
     * medium's variation (step_rate far below 1, or a pilot that missed
     * the dense part); it is returned as it is (clamping would bias the
     * mean): a light sample can then carry a negative weight. Since 0.3. */
    DC_TRANSMITTANCE_UNBIASED_MARCH = 2
} dc_transmittance_method;

/* The march settings every release has had, frozen: the first fields of
 * dc_march_options, embedded twice in dc_estimate_options (so that struct
 * keeps its layout while dc_march_options grows). dc_march_options_init()
 * fills either. Since 0.3 (the 0.1 and 0.2 headers called it
 * dc_march_options; same layout). */
typedef struct dc_march_settings {
    uint32_t struct_size;
    float step_rate;
    dc_jitter jitter;
    float rr_threshold;
    uint32_t max_steps;
} dc_march_settings;

/* Options of dc_march(), dc_transmittance() and dc_free_flight(). Call
 * dc_march_options_init(). Grows at its end (since 0.3; see the rule at the
 * top of this header); its first fields are a dc_march_settings. */
typedef struct dc_march_options {
    uint32_t struct_size;
    float step_rate;        /* multiplies every shader's samples(); (0, 1e4], default 1 */
    dc_jitter jitter;       /* default DC_JITTER_PER_STEP */
    float rr_threshold;     /* shadow marches, the camera ray of the brute-force
                               estimator and (since 0.2) the record of the
                               decoupled estimator: below this max-channel
                               transmittance, Russian roulette; [0, 1), default
                               1e-3, 0 = never. dc_march() records the whole ray
                               regardless. */
    uint32_t max_steps;     /* cap on steps per ray (the rest of the ray is one step
                               per interval); default 1<<20 */
    /* Since 0.3: the kind of ray dc_march() records, which decides the
     * volumes it sees; default DC_RAY_CAMERA. Calls that take the type as
     * an argument (dc_free_flight, dc_bounce_sample) refuse a different one
     * here. (Estimates: dc_estimate_options.ray_type.) */
    dc_ray_type ray_type;
    /* Since 0.3: how dc_transmittance() estimates transmittance; default
     * DC_TRANSMITTANCE_MARCH. Ignored by recording marches. (Estimates:
     * dc_estimate_options.shadow_transmittance.) */
    dc_transmittance_method transmittance;
    /* Since 0.3: the level of detail the march asks the shaders for
     * (dc_eval_args.lod, ABI 1.2): 0, the default, is their own data; a
     * shader with coarser levels reads level lod and steps it at its own
     * voxel size (a vdb volume with `levels`: twice the voxel per level),
     * the others ignore it. [0, DC_LOD_MAX]. (Estimates:
     * dc_estimate_options.lod; paths: dc_path_options.lod_bounce.) */
    uint32_t lod;
} dc_march_options;

/*! dc_march_options_init() : fill *opt - a dc_march_options or a
 *  dc_march_settings - with the defaults (a macro over
 *  dc_march_options_init_size that passes the caller's sizeof, so that it
 *  writes exactly the caller's struct). Cannot fail; NULL is a no-op.
 *  [thread-safe] */
DC_API void dc_march_options_init_size(dc_march_options *opt, size_t size);
#define dc_march_options_init(opt) dc_march_options_init_size((dc_march_options *)(void *)(opt), sizeof *(opt))

/* The settings of opt, for dc_estimate_options.march and .shadow (what
 * hosts of 0.1 and 0.2 assigned as `eo.march = mo`). Cannot fail. */
static inline dc_march_settings dc_march_settings_of(const dc_march_options *opt)
{
    dc_march_settings s;
    s.struct_size = (uint32_t)sizeof s;
    s.step_rate = opt->step_rate;
    s.jitter = opt->jitter;
    s.rr_threshold = opt->rr_threshold;
    s.max_steps = opt->max_steps;
    return s;
}

/*==== Per-thread segment buffers ==========================================*/

/* One recorded piecewise-homogeneous step of a march. */
typedef struct dc_segment {
    float t0, t1;
    float sigma_s[3];
    float sigma_a[3];
    float emission[3];
    float g;        /* mean cosine of the segment's phase function (its HG g for
                       shaders without phase(); dc_segments_phase() has the lobes) */
    float tau0[3];  /* optical depth from the ray's tmin to t0 */
} dc_segment;

/* Counters accumulated by per-ray calls on one dc_segments. */
typedef struct dc_stats {
    uint64_t rays;          /* dc_march and dc_estimate calls (camera rays) */
    uint64_t steps;         /* steps placed by dc_march */
    uint64_t shader_points; /* points evaluated for camera-ray marches */
    uint64_t shadow_rays;   /* dc_transmittance calls, including internal ones */
    uint64_t shadow_points; /* points evaluated for shadow marches */
    uint64_t sanitized;     /* closure values that were NaN, Inf or negative */
} dc_stats;

/*! dc_segments_create() : a buffer for one thread. It grows as needed while
 *  warming up and is then reused without allocating. May be created before
 *  or after commit. @return DC_OK | DC_ERROR_INVALID_ARGUMENT |
 *  DC_ERROR_OUT_OF_MEMORY. Ownership: the caller frees it with
 *  dc_segments_destroy() before destroying ctx. [thread-safe] */
DC_API dc_status dc_segments_create(const dc_context *ctx, dc_segments **out);

/*! dc_segments_destroy() : free the buffer; NULL is a no-op. */
DC_API void dc_segments_destroy(dc_segments *seg);

/*! dc_segments_last_error_message() : message of the last failed per-ray call
 *  on this buffer, "" if none. Ownership: the buffer's. [per-thread buffer] */
DC_API const char *dc_segments_last_error_message(const dc_segments *seg);

/*! dc_segments_stats() : copy the counters. Deprecated: dc_segments_counters()
 *  has these and the ones added since. [per-thread buffer] */
DC_API DC_DEPRECATED("dc_segments_counters") void dc_segments_stats(const dc_segments *seg, dc_stats *out);

/*! dc_segments_reset_stats() : zero the counters (those of dc_counters
 *  too). [per-thread buffer] */
DC_API void dc_segments_reset_stats(dc_segments *seg);

/* Since 0.2: every counter of a dc_segments. dc_stats is frozen (hosts of
 * 0.1 allocate it), so counters added later live here. */
typedef struct dc_counters {
    uint32_t struct_size; /* set by the caller: sizeof(dc_counters) */
    uint32_t reserved;
    dc_stats stats;       /* what dc_segments_stats() copies */
    uint64_t capped;      /* walks cut short by a work cap: a march or shadow ray
                             past dc_march_options.max_steps steps (the rest of its
                             interval in one step), a tracking walk past max_steps
                             collisions, or an estimate past
                             dc_estimate_options.max_points. Its answer is biased:
                             raise the cap if this is not 0 */
} dc_counters;

/*! dc_segments_counters() : copy the counters into *out, as many as its
 *  struct_size holds (at least that of the 0.2 layout). @return DC_OK |
 *  DC_ERROR_INVALID_ARGUMENT (NULL, struct_size too small). Since 0.2.
 *  [per-thread buffer] */
DC_API dc_status dc_segments_counters(const dc_segments *seg, dc_counters *out);

/*! dc_segments_copy() : make dst hold the record src holds (its segments,
 *  range, phase mixtures and the ray it was marched for), so that it
 *  survives the next per-ray call on src: a host that splits a path, or
 *  keeps a camera ray's record while it traces other rays, keeps it in a
 *  second buffer of its thread (any number of buffers may be used by one
 *  thread). dst grows as needed and is then reused; counters and messages
 *  stay its own. Since 0.3.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (NULL, or buffers of two
 *  contexts, or dst == src) | DC_ERROR_OUT_OF_MEMORY (dst then holds an
 *  empty record). [per-thread buffer] on both. */
DC_API dc_status dc_segments_copy(dc_segments *dst, const dc_segments *src);

/*==== March and segment queries ===========================================*/

/*! dc_march() : march the ray once through the volumes a ray of
 *  opt->ray_type sees and record its segments into seg (replacing what it
 *  held). opt may be NULL for defaults.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (NULL, non-finite or zero
 *  direction, tmax < tmin, bad options) | DC_ERROR_INVALID_OPERATION (not
 *  committed) | DC_ERROR_OUT_OF_MEMORY. On error seg holds an empty record.
 *  [thread-safe] on ctx, [per-thread buffer] on seg. */
DC_API dc_status dc_march(const dc_context *ctx, const dc_ray *ray, const dc_march_options *opt,
                          dc_segments *seg);

/*! dc_march_as() : dc_march() for a ray of the given type: only the volumes
 *  visible to that type are recorded. Since 0.2; deprecated: set
 *  dc_march_options.ray_type. The type argument overrides opt->ray_type.
 *  @return as dc_march(), plus DC_ERROR_INVALID_ARGUMENT for an unknown
 *  type. [thread-safe] on ctx, [per-thread buffer] on seg. */
DC_API DC_DEPRECATED("dc_march with dc_march_options.ray_type") dc_status dc_march_as(const dc_context *ctx, const dc_ray *ray, dc_ray_type type,
                             const dc_march_options *opt, dc_segments *seg);

/*! dc_segments_count() : number of recorded segments. Segments are ordered
 *  by t and do not overlap; gaps between them are empty space. */
DC_API uint32_t dc_segments_count(const dc_segments *seg);

/*! dc_segments_get() : a copy of segment i. @return DC_OK |
 *  DC_ERROR_INVALID_ARGUMENT (i out of range). [per-thread buffer] */
DC_API dc_status dc_segments_get(const dc_segments *seg, uint32_t i, dc_segment *out);

/*! dc_segments_range() : the [tmin, tmax] of the recorded ray (tmax clipped to
 *  the last volume exit when the ray was infinite). */
DC_API void dc_segments_range(const dc_segments *seg, float *tmin, float *tmax);

/*! dc_segments_optical_depth() : optical depth from tmin to t, per channel.
 *  t is clamped to the recorded range. Cannot fail. [per-thread buffer] */
DC_API void dc_segments_optical_depth(const dc_segments *seg, float t, float out[3]);

/*! dc_segments_transmittance() : exp(-optical depth) from tmin to t. */
DC_API void dc_segments_transmittance(const dc_segments *seg, float t, float out[3]);

/*! dc_segments_emission() : radiance the volumes emit toward the ray origin,
 *  integral of Le(t) T(t) dt over the record. */
DC_API void dc_segments_emission(const dc_segments *seg, float out[3]);

/*! dc_segments_scatter_probability() : integral of the channel-average of
 *  sigma_s(t) T(t) over the record: the probability (for a grey medium) that
 *  the ray scatters before tmax, and the normaliser of the distance pdf. */
DC_API float dc_segments_scatter_probability(const dc_segments *seg);

/* A distance drawn by dc_segments_sample_distance(). */
typedef struct dc_distance_sample {
    float t;          /* ray parameter of the sample */
    float pdf;        /* density of t w.r.t. world length, normalised over the record */
    float weight[3];  /* sigma_s(t) T(t) / pdf per channel */
    float transmittance[3];
    float sigma_s[3], sigma_a[3], emission[3];
    float g;          /* mean cosine of the phase there (see dc_segment.g) */
    uint32_t segment; /* index of the segment holding t */
} dc_distance_sample;

/*! dc_segments_sample_distance() : invert the CDF of pdf(t) proportional to
 *  the channel-average of sigma_s(t) T(t) at u in [0, 1): discrete over
 *  segments, exponential inside one. Monotone in u, so stratified u give
 *  stratified distances. Deprecated: dc_segments_sample() answers "nothing
 *  scatters" like every other call and gives the phase function too.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (u outside [0,1), NULL) |
 *  DC_ERROR_INVALID_OPERATION (nothing scatters: probability 0).
 *  [per-thread buffer] */
DC_API DC_DEPRECATED("dc_segments_sample") dc_status dc_segments_sample_distance(const dc_segments *seg, float u,
                                             dc_distance_sample *out);

/* Since 0.3: a scattering point drawn from a record (dc_segments_sample). */
typedef struct dc_scatter_sample {
    uint32_t struct_size;   /* set by the caller: sizeof(dc_scatter_sample) */
    int scattered;          /* 1: a point was drawn; 0: nothing scatters along the
                               record (the fields below are then 0) */
    float t;                /* ray parameter of the point */
    float pdf;              /* density of t per world length, normalised over the record */
    float weight[3];        /* sigma_s(t) T(t) / pdf per channel */
    float transmittance[3]; /* T(t) */
    float sigma_s[3], sigma_a[3], emission[3];
    uint32_t segment;       /* index of the segment holding t */
    dc_phase phase;         /* the phase function the point scatters with */
} dc_scatter_sample;

/*! dc_segments_sample() : draw a scattering point from the pdf proportional
 *  to the channel average of sigma_s(t) T(t) along the record, by inverting
 *  its CDF at u in [0, 1] (1 reads as the largest float below it, so that
 *  stratified (k + xi) / K may round up): discrete over segments,
 *  exponential inside one, monotone in u. Since 0.3.
 *  @return DC_OK (also when nothing scatters: scattered = 0) |
 *  DC_ERROR_INVALID_ARGUMENT (NULL, u outside [0, 1] or NaN, struct_size
 *  below its 0.3 layout). [per-thread buffer] */
DC_API dc_status dc_segments_sample(const dc_segments *seg, float u, dc_scatter_sample *out);

/*! dc_segments_pdf() : the density dc_segments_sample_distance() draws t
 *  with (0 outside segments or when nothing scatters), for MIS. */
DC_API float dc_segments_pdf(const dc_segments *seg, float t);

/*! dc_segments_phase() : the phase function segment i scatters with: the
 *  lobes of its volume, the sigma_s-weighted mixture of the lobes of the
 *  volumes overlapping there, or one HG lobe for shaders without phase().
 *  Sample and evaluate it with dc_phase_sample() / dc_phase_eval().
 *  Since 0.2. @return DC_OK | DC_ERROR_INVALID_ARGUMENT (i out of range,
 *  NULL). [per-thread buffer] */
DC_API dc_status dc_segments_phase(const dc_segments *seg, uint32_t i, dc_phase *out);

/*==== Shadow rays =========================================================*/

/*! dc_transmittance() : transmittance of the volumes that cast shadows,
 *  along the ray from tmin to tmax, by opt->transmittance: classic ray
 *  marching (same step placement as dc_march, nothing recorded, Russian
 *  roulette below opt->rr_threshold: unbiased with respect to the
 *  piecewise-constant model), ratio tracking, or unbiased ray marching
 *  (whose estimate may fall outside [0, 1]: see
 *  DC_TRANSMITTANCE_UNBIASED_MARCH). seg provides scratch and stats only;
 *  its record is left untouched.
 *  @return as dc_march(), plus DC_ERROR_UNSUPPORTED (tracking through a
 *  shader without majorant: named). [thread-safe] on ctx, [per-thread
 *  buffer] on seg. */
DC_API dc_status dc_transmittance(const dc_context *ctx, const dc_ray *ray,
                                  const dc_march_options *opt, dc_segments *seg, float out[3]);

/*==== Free-flight sampling (since 0.2) ===================================*/
/* Unbiased distance sampling for hosts that path-trace: tentative
 * collisions at the rate of the shaders' majorants (majorant(), per volume
 * interval, so the bound is local), classified as real or null by the
 * closure there. No step size anywhere: no bias, but every shader on the
 * ray must provide majorant() (DC_ERROR_UNSUPPORTED otherwise). */

typedef enum dc_event {
    DC_EVENT_ESCAPED = 0,   /* no real collision before tmax */
    DC_EVENT_SCATTERED = 1, /* a scattering collision at t: continue with its phase */
    DC_EVENT_ABSORBED = 2   /* an absorbing collision at t: the path ends */
} dc_event;

/* What dc_free_flight() found. */
typedef struct dc_collision {
    uint32_t struct_size;  /* set by the caller: sizeof(dc_collision) */
    dc_event event;
    float t;               /* the collision; for DC_EVENT_ESCAPED the ray's tmax (or the last
                              volume exit of an infinite ray) */
    float weight[3];       /* throughput weight of the event per channel: 1 for grey
                              media; spectral tracking for chromatic ones (Kutz et al.
                              2017, history-aware averages) */
    float sigma_s[3], sigma_a[3], emission[3]; /* the closure at t (collisions) */
    dc_phase phase;        /* the phase function at t (DC_EVENT_SCATTERED) */
} dc_collision;

/*! dc_free_flight() : sample the first real collision along the ray by
 *  delta (spectral) tracking through the volumes a ray of the given type
 *  sees. The expected weight of each event equals its probability in the
 *  medium (E[weight 1{escaped}] is the transmittance to tmax per channel,
 *  E[weight 1{scattered in dt}] = sigma_s T dt). history: the path's
 *  throughput so far per channel (NULL: 1), which the chromatic event
 *  probabilities weigh by, so that the channel average of history x weight
 *  stays what it was: the path's weights stay bounded over any number of
 *  bounces. opt: max_steps caps the tentative collisions (counted in
 *  dc_counters.capped); step_rate and jitter are not used, and its ray_type
 *  must be DC_RAY_CAMERA (the default) or type. Random numbers come from
 *  ray->seed. Writes at most out->struct_size bytes.
 *  @return DC_OK | DC_ERROR_UNSUPPORTED (a shader without majorant: named) |
 *  DC_ERROR_INVALID_ARGUMENT (out NULL or struct_size too small, an unknown
 *  type) | as dc_march(). [thread-safe] on ctx, [per-thread buffer] on seg. */
DC_API dc_status dc_free_flight(const dc_context *ctx, const dc_ray *ray, dc_ray_type type,
                                const dc_march_options *opt, const float history[3], dc_segments *seg,
                                dc_collision *out);

/*! dc_transmittance_tracked() : unbiased transmittance from tmin to tmax by
 *  ratio tracking (Novak et al. 2014) through the volumes that cast
 *  shadows, with Russian roulette once the estimate is below 1e-3. Per
 *  channel; outside [0, 1] only where a majorant does not bound.
 *  Deprecated: dc_transmittance() with opt->transmittance =
 *  DC_TRANSMITTANCE_RATIO_TRACKING (opt->transmittance is ignored here).
 *  @return as dc_free_flight(). [thread-safe] on ctx, [per-thread buffer]
 *  on seg. */
DC_API DC_DEPRECATED("dc_transmittance with DC_TRANSMITTANCE_RATIO_TRACKING") dc_status dc_transmittance_tracked(const dc_context *ctx, const dc_ray *ray, const dc_march_options *opt,
                                          dc_segments *seg, float out[3]);

/*==== Random numbers ======================================================*/

/*! dc_random_uniform() : a uniform float in [0, 1) hashed from
 *  (seed, stream, index). No state: the same triple always gives the same
 *  number. The library uses streams below 0x10000 itself; hosts deriving
 *  their own numbers from a ray seed should use streams >= 0x10000. */
DC_API float dc_random_uniform(uint64_t seed, uint32_t stream, uint32_t index);

/*! dc_random_hash() : the library's 64-bit mix (the splitmix64 finaliser,
 *  bijective), for hosts that derive seeds of their own (a pixel's, a child
 *  ray's) the way the library derives its. Since 0.3. Cannot fail.
 *  [thread-safe] */
DC_API uint64_t dc_random_hash(uint64_t x);

/*! dc_random_sobol() : coordinate dim (below DC_SOBOL_MAX_DIMS; 0
 *  otherwise) of point index of the Sobol sequence (Joe & Kuo direction
 *  numbers), Owen-scrambled by the hash of (scramble, dim): each point is
 *  uniform in [0, 1)^d (24 bits per coordinate), and the first 2^m points
 *  put exactly one in each interval [k 2^-m, (k + 1) 2^-m) of every
 *  dimension, and form a (0, m, 2)-net in dimensions 0 and 1. The
 *  library's own point sets are made with it; a host sampler can use it
 *  too (dc_sampler_fn). No state. Since 0.2. [thread-safe] */
#define DC_SOBOL_MAX_DIMS 10
DC_API float dc_random_sobol(uint32_t scramble, uint32_t index, uint32_t dim);

/*==== Estimators ==========================================================*/

/* What the 0.1 light callback returns for one light sample at point P.
 * Deprecated with dc_light_fn: the 0.2 callback dc_light_sample_fn fills a
 * dc_light_query instead (radiance and pdf apart, for MIS), and the
 * library's own lights (dc_lights) need no callback at all. */
typedef struct dc_light_sample {
    float dir[3];      /* unit direction from P toward the light sample */
    float distance;    /* to the light sample; INFINITY for a distant light */
    float radiance[3]; /* incident radiance divided by the sample's pdf (light
                          choice and position), surfaces' occlusion included,
                          volumes' transmittance excluded */
} dc_light_sample;

/* The 0.1 host light callback (deprecated: dc_light_sample_fn, or
 * dc_lights): sampling at world point P from three uniforms in [0, 1).
 * Return 1 with *out filled, or 0 when the sample carries no light
 * (occluded by a surface, behind a spot, ...). [thread-safe] */
typedef int (*dc_light_fn)(void *user, const float P[3], const float u[3], dc_light_sample *out);

/* Since 0.2: light samples a host can weight, for multiple importance
 * sampling. Bits of dc_light_query.flags: */
#define DC_LIGHT_DELTA 0x1u /* drawn from a delta distribution (a point, spot or distant
                               light): pdf is the probability of choosing the light, and
                               no other technique can find it */

/* One light sample as dc_light_sample_fn returns it, or what a direction
 * hits as dc_light_pdf_fn returns it. The library sets struct_size before
 * the call; a host fills the fields below it and leaves the rest. */
typedef struct dc_light_query {
    uint32_t struct_size;
    uint32_t flags;    /* DC_LIGHT_* */
    float dir[3];      /* unit direction from P toward the sample */
    float distance;    /* to the sample (the shadow ray's length); INFINITY for a
                          distant light */
    float radiance[3]; /* radiance arriving at P along dir, NOT divided by the pdf;
                          surfaces' occlusion included, volumes' transmittance
                          excluded. For a delta light, the irradiance it gives at P
                          facing it (I / r^2 of a point light, E of a distant one) */
    float pdf;         /* density of dir per steradian at P, the light choice
                          included; for a delta light, the probability of the choice */
    uint32_t group;    /* the host's light group of the sample (0 if it has none) */
} dc_light_query;

/* Host light sampling at P from three uniforms in [0, 1) (the library
 * stratifies them jointly with the distances; keep the host's own strata,
 * e.g. u[0] for the light choice). Return 1 with *out filled, or 0 when the
 * sample carries no light. [thread-safe] */
typedef int (*dc_light_sample_fn)(void *user, const float P[3], const float u[3], dc_light_query *out);

/* Optional, for MIS against phase sampling: the light that the unit
 * direction dir from P reaches first, as dc_light_sample_fn would have
 * drawn it: distance to it, its radiance, and the pdf with which
 * dc_light_sample_fn draws dir at P. Return 0 when dir reaches no light
 * that light sampling could draw (delta lights never are reached).
 * [thread-safe] */
typedef int (*dc_light_pdf_fn)(void *user, const float P[3], const float dir[3], dc_light_query *out);


/*==== Standard lights (since 0.3) =========================================*/
/* Lights as data: the library samples them, gives the pdf of a direction
 * for MIS, chooses among them and asks the host only whether a surface is
 * in the way. A host with ordinary lights writes no light code; one with
 * its own keeps the callbacks above. Units are the host's radiance units;
 * colours linear RGB, >= 0. Directions need not be unit length. */

typedef enum dc_light_type {
    DC_LIGHT_POINT = 0,      /* at position; color = intensity I: irradiance I / r^2 facing it */
    DC_LIGHT_SPOT = 1,       /* a point light within a cone around direction (the way light
                                travels): full intensity inside inner_angle, none outside
                                angle, a smoothstep of the cosine between */
    DC_LIGHT_DISTANT = 2,    /* light travelling along direction; color = irradiance E on a
                                surface facing it; angle = angular radius (0: a delta light;
                                the sun is 0.00465): a disc of radiance E / (pi sin^2 angle) */
    DC_LIGHT_SPHERE = 3,     /* centre position, radius; color = radiance L of its Lambertian
                                surface; sampled uniformly in the cone it subtends; points
                                inside it receive nothing */
    DC_LIGHT_QUAD = 4,       /* the parallelogram position + a edge0 + b edge1, a, b in [0, 1];
                                color = radiance L, emitted to the side edge0 x edge1 points
                                to (both sides with DC_LIGHT_TWO_SIDED); sampled by area */
    DC_LIGHT_ENVIRONMENT = 5 /* color = radiance L arriving from every direction, at infinity;
                                sampled uniformly over the sphere */
} dc_light_type;

/* dc_light.flags */
#define DC_LIGHT_TWO_SIDED 0x1u /* a quad light emits on both sides */

/* One light. Call dc_light_init(). */
typedef struct dc_light {
    uint32_t struct_size;
    dc_light_type type;
    float color[3];     /* intensity, irradiance or radiance by type (above); default 1 */
    float position[3];  /* point, spot: the light; sphere: centre; quad: a corner; default 0 */
    float direction[3]; /* spot: axis; distant: the way light travels; default (0, 0, -1) */
    float radius;       /* sphere: > 0, default 1 */
    float angle;        /* spot: outer half-angle in (0, pi/2], default pi/4; distant:
                           angular radius in [0, pi/2), default 0; radians */
    float inner_angle;  /* spot: in [0, angle], default angle; radians */
    float edge0[3], edge1[3]; /* quad: its sides, not parallel; default (1, 0, 0), (0, 1, 0) */
    uint32_t group;     /* its light group in dc_aovs, [0, 8), default 0 */
    uint32_t flags;     /* DC_LIGHT_* bits, default 0 */
} dc_light;

/*! dc_light_init() : fill *light with the defaults of a light of the given
 *  type (a macro over dc_light_init_size that passes the caller's sizeof).
 *  Cannot fail; NULL is a no-op. [thread-safe] */
DC_API void dc_light_init_size(dc_light *light, dc_light_type type, size_t size);
#define dc_light_init(light, type) dc_light_init_size((light), (type), sizeof *(light))

/* How a light sample chooses among the lights. */
typedef enum dc_light_choice {
    DC_LIGHT_CHOICE_RECEIVED = 0, /* in proportion to the unshadowed light each would bring to
                                     the point (I / r^2, E, or L times the solid angle it
                                     subtends): a faint fill does not take half the samples of
                                     a bright key. Default */
    DC_LIGHT_CHOICE_POWER = 1,    /* in proportion to the power each emits (distant and
                                     environment lights over the scene's bounding sphere) */
    DC_LIGHT_CHOICE_UNIFORM = 2   /* every light alike */
} dc_light_choice;

/* The host's surface occlusion: nonzero when a surface blocks the segment
 * from org along the unit direction dir, of length distance (INFINITY
 * toward distant and environment lights), at the given time. Surfaces at
 * org itself (a surface point's own) are the host's to skip. [thread-safe] */
typedef int (*dc_occluded_fn)(void *user, const float org[3], const float dir[3], float distance, float time);

/* Creation options of a light set. Call dc_lights_desc_init(). */
typedef struct dc_lights_desc {
    uint32_t struct_size;
    const dc_light *lights;  /* count lights (copied), all of the struct_size of the first */
    uint32_t count;          /* [0, 65536]; 0: a set that gives no light */
    dc_light_choice choice;  /* default DC_LIGHT_CHOICE_RECEIVED */
    float scene_radius;      /* for the power of distant and environment lights (choice
                                POWER): 0 takes the bounding sphere of the context's
                                volumes, else > 0; default 0 */
    dc_occluded_fn occluded; /* NULL: nothing occludes */
    void *occluded_user;
    int mis;                 /* 1 (default): where a light can be hit, estimates combine
                                light and phase samples by MIS; 0: light samples alone */
} dc_lights_desc;

/*! dc_lights_desc_init() : fill *desc with the defaults (a macro over
 *  dc_lights_desc_init_size). Cannot fail; NULL is a no-op. [thread-safe] */
DC_API void dc_lights_desc_init_size(dc_lights_desc *desc, size_t size);
#define dc_lights_desc_init(desc) dc_lights_desc_init_size((desc), sizeof *(desc))

typedef struct dc_lights dc_lights; /* an immutable light set */

/*! dc_lights_create() : a light set of copies of desc->lights, checked and
 *  with their choice weights prepared. The set is immutable: share it
 *  between threads.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (NULL, a struct_size, an
 *  unknown type, a value out of its range: the message names the light and
 *  the field) | DC_ERROR_OUT_OF_MEMORY. Messages go to the context.
 *  Ownership: the caller frees *out with dc_lights_destroy() before the
 *  context. [build-time] */
DC_API dc_status dc_lights_create(dc_context *ctx, const dc_lights_desc *desc, dc_lights **out);

/*! dc_lights_destroy() : free the set; NULL is a no-op. */
DC_API void dc_lights_destroy(dc_lights *lights);

/*! dc_lights_count() : the lights in the set (0 for NULL). [thread-safe] */
DC_API uint32_t dc_lights_count(const dc_lights *lights);

/*! dc_lights_sample() : one light sample at P at the given time: a light
 *  chosen by the set's choice with u[0] (stratified u[0] give stratified
 *  choices), a point on it with u[1], u[2]; u in [0, 1). Fills *out as a
 *  dc_light_sample_fn would (radiance along dir, pdf per steradian with the
 *  choice included, DC_LIGHT_DELTA for point, spot and zero-radius distant
 *  lights, group), the occlusion callback asked. For a host's surface
 *  points too (its own MIS with its BSDF). @return 1, or 0 when the sample
 *  carries no light (occluded, outside a spot cone, behind a quad, inside
 *  a sphere light, or no light). [thread-safe] */
DC_API int dc_lights_sample(const dc_lights *lights, const float P[3], float time, const float u[3],
                            dc_light_query *out);

/*! dc_lights_sample_light() : one sample of light number `light` of the
 *  set (in the order given) at P, with the uniforms u[0], u[1] in [0, 1):
 *  as dc_lights_sample() but with no choice (pdf of this light alone), for
 *  a host that lights a surface point by every light in turn. @return 1, or
 *  0 when it carries no light (or light is out of range). [thread-safe] */
DC_API int dc_lights_sample_light(const dc_lights *lights, uint32_t light, const float P[3], float time,
                                  const float u[2], dc_light_query *out);

/*! dc_lights_hit() : the lights the unit direction dir from P reaches
 *  (sphere and quad lights, distant lights with a radius, the environment;
 *  delta lights are never reached), nearest first, up to capacity of them
 *  into out: for each its distance, radiance along dir, and the pdf with
 *  which dc_lights_sample() draws dir at P when it chooses that light
 *  (choice included). Lights a surface hides (the occlusion callback) are
 *  left out. Lights do not hide each other: an area light in front of the
 *  environment is two lights along dir, each counted against its own
 *  light sample in MIS. out[0] answers as a dc_light_pdf_fn would.
 *  @return the number of lights written (0 for NULL arguments). [thread-safe] */
DC_API uint32_t dc_lights_hit(const dc_lights *lights, const float P[3], float time, const float dir[3],
                              dc_light_query *out, uint32_t capacity);

/* Since 0.2: the host's sampler (Sobol, blue noise, progressive QMC) for
 * the estimator's decisions. It returns a uniform in [0, 1) for decision
 * `dim` of sample `index` of the ray with this seed; user is
 * dc_estimate_options.sampler_user (a host may point it at the state of the
 * camera sample before each call). Values outside [0, 1) are clamped.
 * [thread-safe] */
typedef float (*dc_sampler_fn)(void *user, uint64_t seed, uint32_t index, uint32_t dim);

/* The decisions, by dim. `index` is the light sample k in [0, L) for the
 * decoupled estimator, and the scattering step or tentative collision for
 * brute force and reference; each estimator asks only for what it uses. */
enum {
    DC_SAMPLE_DISTANCE = 0,  /* the decoupled estimator's distance (inverts the CDF) */
    DC_SAMPLE_LIGHT = 1,     /* 1, 2, 3: the uniforms of the light callback */
    DC_SAMPLE_TECHNIQUE = 4, /* sigma_s T or equiangular (DC_DISTANCE_EQUIANGULAR) */
    DC_SAMPLE_PHASE = 5,     /* 5, 6, 7: the phase-sampled direction of MIS lighting */
    DC_SAMPLE_ROULETTE = 8,  /* the first Russian roulette of the sample's shadow ray */
    DC_SAMPLE_DIMS = 9
};

/* Since 0.2: how the decoupled estimator draws its L distances. */
typedef enum dc_distance_sampling {
    DC_DISTANCE_SCATTER = 0,    /* from the pdf proportional to sigma_s T alone */
    DC_DISTANCE_EQUIANGULAR = 1 /* one-sample MIS of sigma_s T and equiangular sampling
                                   toward the light sample's position (Kulla & Fajardo
                                   2012), for lights at a finite distance; distant
                                   lights keep sigma_s T */
} dc_distance_sampling;

typedef enum dc_estimator {
    DC_ESTIMATOR_DECOUPLED = 0,   /* one march, L distances from the segment pdf */
    DC_ESTIMATOR_BRUTE_FORCE = 1, /* classic marching, a shadow ray at every
                                     scattering step; the camera ray ends by
                                     roulette (march.rr_threshold) */
    DC_ESTIMATOR_REFERENCE = 2    /* unbiased tracking; needs shader majorants */
} dc_estimator;

/* Options of dc_estimate(), dc_direct_light() and the rays of a
 * dc_volume_path(). Call dc_estimate_options_init(). Exactly one light
 * source: lights (the library's), light_sample (the host's MIS-ready
 * callback) or the deprecated light, or none (emission only). Options that
 * exclude each other are refused with a message (for hosts built against
 * 0.3 and later; older hosts keep the 0.2 precedence rules written below). */
typedef struct dc_estimate_options {
    uint32_t struct_size;
    dc_estimator estimator;
    dc_march_settings march;   /* camera-ray march */
    dc_march_settings shadow;  /* shadow rays */
    uint32_t light_samples;    /* L for the decoupled estimator, [1, 4096], default 1;
                                  the others light each scattering point once */
    dc_light_fn light DC_DEPRECATED("light_sample or lights"); /* the 0.1 callback; NULL */
    void *light_user;          /* passed to light, light_sample and light_pdf */
    /* Light-aware distance pdf (decoupled estimator only). After the camera
     * march, guide_points points are placed at quantiles of the scatter
     * mass; at each the light callback is called once and a coarse shadow
     * ray is marched (counted in dc_stats as a shadow ray). The light they
     * see, interpolated along the ray, multiplies the sigma_s T pdf of the
     * L distances (floored, so the pdf stays positive wherever sigma_s T is
     * and the estimate stays unbiased); exact shadow rays are marched only
     * at those L distances. It pays where sharp shadowing along the camera
     * ray dominates the noise and L is small; with area or many lights,
     * where the light sample's own noise dominates, it costs more than it
     * saves (docs/PERFORMANCE.md). 0 = off: the sigma_s T pdf alone,
     * bit-identical to a library without the option. Count, [0, 256],
     * default 0. */
    uint32_t guide_points;
    /* Step rate of the guide's shadow rays relative to shadow.step_rate:
     * a fraction, (0, 1], default 0.25. guide_points > 0 with equiangular
     * distance sampling is refused (0.2 hosts: the guide wins). Both are
     * options of the decoupled estimator, which the others do not read. */
    float guide_step_rate;
    /* Since 0.2: the kind of the ray, which decides the volumes it sees;
     * default DC_RAY_CAMERA. */
    dc_ray_type ray_type;
    /* Since 0.2: MIS-ready light sampling. When light_sample is set it
     * replaces light (which is then ignored). With light_pdf too, every
     * scattering point is lit by a light sample and a phase-function sample,
     * combined with the power heuristic (a phase sample that reaches no
     * light costs no shadow ray). Both may be NULL; light_user is passed to
     * both. light_pdf without light_sample is refused. */
    dc_light_sample_fn light_sample;
    dc_light_pdf_fn light_pdf;
    /* Since 0.2: the decoupled estimator's distance technique, default
     * DC_DISTANCE_SCATTER (docs/DESIGN.md says when equiangular pays). */
    dc_distance_sampling distance_sampling;
    /* Since 0.2: the most shader points one call of the brute-force or the
     * reference estimator evaluates, camera and shadow rays together (each
     * of their scattering points casts a shadow ray, so a bad majorant or a
     * huge step rate would otherwise cost max_steps^2). Past it the walks
     * stop and dc_counters.capped counts it. Default 1 << 24; 0 = no bound.
     * The decoupled estimator's work is bounded by construction (one march
     * and L shadow rays of max_steps each). */
    uint64_t max_points;
    /* Since 0.2: the host's sampler for the decisions above; NULL: the
     * library's own (a scrambled Sobol set per ray for the decoupled
     * estimator's samples, counter-based hashes elsewhere). */
    dc_sampler_fn sampler;
    void *sampler_user;
    /* Since 0.3: how the shadow rays of the estimate (and of
     * dc_direct_light and dc_volume_path) estimate transmittance; default
     * DC_TRANSMITTANCE_MARCH, at shadow's settings. The reference
     * estimator's are always unbiased (MARCH reads as RATIO_TRACKING;
     * UNBIASED_MARCH stays itself). */
    dc_transmittance_method shadow_transmittance;
    /* Since 0.3: the library's standard lights instead of the callbacks
     * (refused together with light or light_sample). Each scattering point
     * is lit by one light sample and, where a light can be hit (area,
     * sphere, distant with a radius, environment), one phase sample, by the
     * power heuristic; equiangular distances aim at the chosen light's
     * position without a second light query; surfaces occlude through the
     * set's occlusion callback. Not owned; NULL: none. */
    const dc_lights *lights;
    /* Since 0.3: the level of detail the estimate's marches ask the
     * shaders for - its ray, its shadow rays and the guide's
     * (dc_march_options.lod); default 0, the shaders' own data. */
    uint32_t lod;
} dc_estimate_options;

/*! dc_estimate_options_init() : fill *opt with the defaults (a macro over
 *  dc_estimate_options_init_size that passes the caller's sizeof). Cannot
 *  fail; NULL is a no-op. [thread-safe] */
DC_API void dc_estimate_options_init_size(dc_estimate_options *opt, size_t size);
#define dc_estimate_options_init(opt) dc_estimate_options_init_size((opt), sizeof *(opt))

typedef struct dc_estimate_result {
    float radiance[3];      /* single-scattered + emitted radiance toward org */
    float transmittance[3]; /* from tmin to tmax: multiply what lies behind */
} dc_estimate_result;

/* Since 0.2: the separable terms of an estimate, for a compositor. The
 * library fills the fields below struct_size (set by the caller). */
#define DC_MAX_LIGHT_GROUPS 8
typedef struct dc_aovs {
    uint32_t struct_size;
    uint32_t light_groups;   /* 1 + the highest group a light sample had (0: no light) */
    float emission[3];       /* the volumes' emission (radiance = emission + direct) */
    float direct[3];         /* single scattering of the lights */
    float group[DC_MAX_LIGHT_GROUPS][3]; /* direct by dc_light_query.group (the 0.1
                                            callback is group 0; groups past the
                                            last add to the last); they sum to direct */
    float depth_mean;        /* the scattering's mean distance along the ray,
                                int t sigma_s T dt / int sigma_s T dt (channel average);
                                INFINITY when nothing scatters */
    float depth_first;       /* where the ray first meets scattering medium (the start of
                                the first segment with sigma_s > 0); INFINITY if none */
    /* Since 0.3, filled by dc_volume_path(): the light of paths continued
     * after the first scattering (two scatters and more, including the
     * host's surfaces they reach): radiance = emission + direct + indirect.
     * dc_estimate() leaves it 0. */
    float indirect[3];
} dc_aovs;

/*! dc_estimate_aovs() : dc_estimate() that also fills *aovs. The depths
 *  come from the ray's record: the
 *  brute-force and reference estimators march the ray once more for them.
 *  Writes at most aovs->struct_size bytes. Since 0.2.
 *  @return as dc_estimate(), plus DC_ERROR_INVALID_ARGUMENT for a NULL aovs
 *  or a struct_size below its 0.2 layout. [thread-safe] on ctx,
 *  [per-thread buffer] on seg. */
DC_API dc_status dc_estimate_aovs(const dc_context *ctx, const dc_ray *ray, const dc_estimate_options *opt,
                                  dc_segments *seg, dc_estimate_result *out, dc_aovs *aovs);

/*! dc_estimate() : radiance scattered once and emitted toward the ray origin
 *  by the volumes along [tmin, tmax], with the chosen estimator (all orders
 *  of scattering and surfaces: dc_volume_path). Leaves the camera ray's
 *  record in seg for the decoupled estimator (e.g. to continue a path with
 *  dc_bounce_sample()). For hosts built against 0.2 and later that record
 *  ends by Russian roulette where its transmittance falls below
 *  march.rr_threshold: T(t) in it is then an unbiased estimate (0 past the
 *  end, the survivors' 1/q before it), as is everything computed from it;
 *  march.rr_threshold = 0 records the whole ray, as dc_march() does. A host
 *  whose options have the 0.1 size gets the whole ray recorded, as 0.1 did.
 *  @return as dc_march(), plus DC_ERROR_UNSUPPORTED (reference estimator on a
 *  shader without majorant: the message names it). [thread-safe] on ctx,
 *  [per-thread buffer] on seg. */
DC_API dc_status dc_estimate(const dc_context *ctx, const dc_ray *ray,
                             const dc_estimate_options *opt, dc_segments *seg,
                             dc_estimate_result *out);

/*==== Paths (since 0.2) ===================================================*/
/* Building blocks of a path tracer on top of the estimators: where a path
 * scatters next and the direction it leaves in (dc_bounce_sample), and the
 * light arriving at a scattering point (dc_direct_light). */

typedef enum dc_continuation {
    DC_CONTINUE_FROM_RECORD = 0, /* a distance from the sigma_s T pdf of the record seg holds
                                    (left by dc_estimate or dc_march for this ray): cheap,
                                    biased only as the record is */
    DC_CONTINUE_FREE_FLIGHT = 1  /* the first real collision by delta/spectral tracking
                                    (dc_free_flight): unbiased, needs majorants */
} dc_continuation;

/* The next vertex of a path. */
typedef struct dc_bounce {
    uint32_t struct_size; /* set by the caller: sizeof(dc_bounce) */
    int scattered;        /* 1: continue along dir from org; 0: the path leaves the
                             volumes here (nothing scatters, escaped, or absorbed) */
    float t;              /* the scattering point's distance along the ray */
    float org[3], dir[3]; /* the next ray (dir unit) */
    float weight[3];      /* multiplies the radiance arriving along the next ray:
                             scatter, times the phase function over the pdf of dir */
    float scatter[3];     /* the weight of the scattering itself: sigma_s T / pdf
                             (record) or the tracking weight; multiplies what
                             dc_direct_light() returns at org */
    dc_phase phase;       /* the phase function at the scattering point */
} dc_bounce;

/*! dc_bounce_sample() : the path's next scattering along ray and the
 *  direction it leaves in, drawn with u[0] (the record's distance; unused
 *  for free flight, which uses ray->seed) and u[1..3] (the phase function:
 *  lobe, cosine, azimuth), all in [0, 1] (1 reads as the largest float
 *  below it). For DC_CONTINUE_FROM_RECORD, seg must hold the record of this
 *  very ray (left by dc_estimate or dc_march, or copied there by
 *  dc_segments_copy): a record of another ray (origin, direction, range or
 *  time differ; the seed may) is refused; opt and throughput are unused.
 *  For DC_CONTINUE_FREE_FLIGHT the ray is tracked through the volumes a ray
 *  of type sees (opt and throughput as dc_free_flight's opt and history).
 *  Writes at most out->struct_size bytes.
 *  @return DC_OK (also when nothing scatters: scattered = 0) |
 *  DC_ERROR_INVALID_ARGUMENT (NULL, struct_size, u outside [0, 1] or NaN,
 *  unknown enum, a record of another ray or none) |
 *  DC_ERROR_INVALID_OPERATION (not committed) | as dc_free_flight().
 *  [thread-safe] on ctx, [per-thread buffer] on seg. */
DC_API dc_status dc_bounce_sample(const dc_context *ctx, const dc_ray *ray, dc_ray_type type,
                                  dc_continuation how, const dc_march_options *opt,
                                  const float throughput[3], dc_segments *seg, const float u[4],
                                  dc_bounce *out);

/*! dc_direct_light() : the light that one light sample (opt's lights or
 *  light callbacks, with the uniforms u in [0, 1]) scatters at point P
 *  toward -dir (dir: the direction the path arrived in, unit), per unit
 *  scattering coefficient: phase * T_shadow * L per channel into out. The
 *  shadow ray goes through the volumes that cast shadows, estimated as
 *  opt->shadow_transmittance says (always unbiased when opt->estimator is
 *  DC_ESTIMATOR_REFERENCE); where a light can be hit (opt->light_pdf, or
 *  the area lights of opt->lights) a phase-sampled direction is added by
 *  MIS, its uniforms from opt->sampler (sample index 0, DC_SAMPLE_PHASE..)
 *  when the host gives one, else from seed. seed drives the shadow ray's
 *  other random decisions; time is the path's time.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (NULL, bad options or phase, u
 *  outside [0, 1], a buffer of another context) |
 *  DC_ERROR_INVALID_OPERATION (not committed) | as dc_transmittance().
 *  [thread-safe] on ctx, [per-thread buffer] on seg. */
DC_API dc_status dc_direct_light(const dc_context *ctx, const float P[3], const float dir[3], float time,
                                 const dc_phase *phase, const dc_estimate_options *opt, dc_segments *seg,
                                 const float u[3], uint64_t seed, float out[3]);


/*==== Volume paths for hosts with surfaces (since 0.3) ===================*/
/* dc_volume_path() is the path loop of a renderer with surfaces, written
 * once: for a ray that ends at the host's surface (or escapes), the volumes'
 * radiance along it - emission, single scattering and, with bounces, every
 * order of multiple scattering, with splitting at the primary ray and
 * Russian roulette - and the transmittance to the surface. Rays that
 * continue a path after a volume scatter ask the host for their surface
 * (dc_intersect_fn, dc_shade_fn); the host shades the primary ray's own
 * surface itself and multiplies it by the transmittance. docs/HOSTS.md
 * shows the whole host. */

/* The host's surfaces for a ray continuing a path after a volume scatter
 * at depth `bounce` (1 for the first): the distance along ray to its first
 * surface from ray->tmin, INFINITY when there is none. Only the distance:
 * the library shades it (dc_shade_fn) once it knows the light reaching it
 * matters. [thread-safe] */
typedef float (*dc_intersect_fn)(void *user, const dc_ray *ray, uint32_t bounce);

/* The radiance that the surface at distance t along ray (as the intersect
 * callback found it; t = INFINITY: the background) sends back toward the
 * ray's origin, as the host shades it: emission, its direct light (shadow
 * rays through the volumes with dc_transmittance on seg), its own bounces;
 * not the lights of the estimate's options that a direction can reach
 * (area, sphere, environment: a phase-sampled direction that reaches one
 * is counted already, by MIS). seg is the calling thread's buffer: the
 * host may use it for shadow rays and nested dc_volume_path() calls (the
 * path holds no record across the call); ray->seed is the ray's own, to
 * derive the surface's random decisions from. Return DC_OK, or a status
 * the path ends with. [thread-safe] */
typedef dc_status (*dc_shade_fn)(void *user, const dc_ray *ray, float t, uint32_t bounce, dc_segments *seg,
                                 float radiance[3]);

/* Options of dc_volume_path(). Call dc_path_options_init(). */
typedef struct dc_path_options {
    uint32_t struct_size;
    const dc_estimate_options *primary;  /* the ray dc_volume_path() is given: estimator,
                                            marches, L, lights, sampler. Required */
    const dc_estimate_options *indirect; /* rays continuing a path after a volume scatter;
                                            NULL: primary's with light_samples 1, no guide,
                                            no host sampler, ray type indirect */
    uint32_t max_bounces;       /* volume scatters a path may have after the first: 0 is
                                   single scattering; [0, 1024], default 0 */
    uint32_t split;             /* paths continued from the primary ray's record, their
                                   distances stratified over sigma_s T, each weighted
                                   1 / split: the record and its direct light are paid once;
                                   [1, 64], default 1 */
    uint32_t roulette_depth;    /* from this bounce on a path continues with probability
                                   min(1, max channel of its throughput) and carries 1/that;
                                   0: never; default 8 */
    uint32_t free_flight_depth; /* from this bounce on, continuing rays find their next
                                   scattering by free flight (dc_free_flight: unbiased, needs
                                   majorants) and light it with one light sample; 0: never
                                   (the reference estimator always does); default 0 */
    dc_intersect_fn intersect;  /* NULL: no surfaces (every continuing ray escapes) */
    dc_shade_fn shade;          /* NULL: surfaces and background are black */
    void *surface_user;         /* passed to intersect and shade */
    /* Since 0.3: coarser data for deeper vertices. A ray continuing the
     * path at bounce b (1 for the first), its shadow rays and its free
     * flight ask the shaders for level of detail (dc_march_options.lod)
     * lod_bounce[min(b, DC_PATH_LOD_BOUNCES) - 1] above the indirect
     * options' own; [0, DC_LOD_MAX] each. All 0, the default: every bounce
     * at the indirect options' level. The primary ray keeps its own.
     * Coarse levels trade a bias (stated per level in docs/PERFORMANCE.md
     * for the vdb shader's) for cheaper deep bounces. */
    uint32_t lod_bounce[8];
} dc_path_options;
#define DC_PATH_LOD_BOUNCES 8 /* entries of dc_path_options.lod_bounce */

/*! dc_path_options_init() : fill *opt with the defaults (a macro over
 *  dc_path_options_init_size). Cannot fail; NULL is a no-op. [thread-safe] */
DC_API void dc_path_options_init_size(dc_path_options *opt, size_t size);
#define dc_path_options_init(opt) dc_path_options_init_size((opt), sizeof *(opt))

/* What dc_volume_path() returns. */
typedef struct dc_path_result {
    uint32_t struct_size;   /* set by the caller: sizeof(dc_path_result) */
    float radiance[3];      /* toward the ray origin from the volumes: emission, single and
                               multiple scattering (with the surfaces continuing rays
                               reach); not the primary ray's own surface */
    float transmittance[3]; /* from tmin to tmax: multiplies the radiance of the host's
                               surface (or background) behind */
} dc_path_result;

/*! dc_volume_path() : the volumes' part of the radiance along ray, whose
 *  tmax is the distance to the host's first surface (INFINITY: none), with
 *  every order of scattering opt asks for; AOVs into *aovs when not NULL
 *  (emission, direct and its groups, indirect, the primary ray's depths).
 *  Random decisions derive from ray->seed (and the primary options'
 *  sampler for the primary ray's light samples). Writes at most
 *  out->struct_size and aovs->struct_size bytes. On return seg holds no
 *  record of the ray.
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (NULL, struct_size, options
 *  out of range or excluding each other, a ray as dc_march refuses it, a
 *  buffer of another context) | DC_ERROR_INVALID_OPERATION (not committed)
 *  | DC_ERROR_UNSUPPORTED (free flight or the reference estimator through a
 *  shader without majorant) | DC_ERROR_CANCELLED | DC_ERROR_OUT_OF_MEMORY |
 *  the status the shade callback returned. [thread-safe] on ctx,
 *  [per-thread buffer] on seg. */
DC_API dc_status dc_volume_path(const dc_context *ctx, const dc_ray *ray, const dc_path_options *opt,
                                dc_segments *seg, dc_path_result *out, dc_aovs *aovs);

/*==== Batches (since 0.3) =================================================*/
/* Many rays per call, for wavefront renderers, GPU-style hosts and Python:
 * one call marches, estimates or tracks a whole array of rays, on the
 * host's task system (dc_host.parallel_for) or on threads of the
 * library's own, with a dc_segments per worker. Results are those of the
 * per-ray calls, bit for bit, for any thread count and any split of the
 * batch: every ray's random numbers come from its own seed. Arrays are
 * strided views, so an array of dc_ray (array-of-structs) and separate
 * arrays of origins and directions (structure-of-arrays, numpy columns)
 * are read alike: element i of a view is at (char *)ptr + i * stride, a
 * stride of 0 repeats element 0 for every ray. A ray that fails does not
 * fail the batch: its status says why (and its outputs are the per-ray
 * call's on failure); the call returns the first failure's status. */

/* The rays of a batch. */
typedef struct dc_ray_batch {
    uint32_t struct_size; /* sizeof(dc_ray_batch) */
    uint32_t count;       /* rays */
    const float *org;     /* 3 floats per ray */
    size_t org_stride;
    const float *dir;     /* 3 floats per ray, need not be unit */
    size_t dir_stride;
    const float *tmin;    /* NULL: 0 */
    size_t tmin_stride;
    const float *tmax;    /* NULL: INFINITY */
    size_t tmax_stride;
    const float *time;    /* NULL: 0 */
    size_t time_stride;
    const uint64_t *seed; /* NULL: seed_base + i */
    size_t seed_stride;
    uint64_t seed_base;
} dc_ray_batch;

/* A view of a dc_ray array as a batch (array of structs). */
DC_API void dc_ray_batch_of_rays(dc_ray_batch *out, const dc_ray *rays, uint32_t count);

/* What a batch writes per ray; NULL outputs are skipped. */
typedef struct dc_batch_out {
    uint32_t struct_size;   /* sizeof(dc_batch_out) */
    dc_status *status;      /* per ray */
    size_t status_stride;
    float *radiance;        /* 3 floats per ray (estimates, paths) */
    size_t radiance_stride;
    float *transmittance;   /* 3 floats per ray */
    size_t transmittance_stride;
    dc_aovs *aovs;          /* per ray, each with its struct_size set (estimates, paths) */
    size_t aovs_stride;
    /* Free flight: the event (dc_event as int32), its t and weight. */
    int32_t *event;
    size_t event_stride;
    float *t;
    size_t t_stride;
    float *weight;          /* 3 floats per ray */
    size_t weight_stride;
    /* dc_estimate_batch with next_dir set: each ray's continuation, drawn
     * from its record (or by free flight for the reference estimator) as
     * dc_volume_path's first bounce would: next_scattered 1 with the next
     * ray's origin, unit direction and weight (scatter times phase over
     * pdf), or 0 when nothing scatters. For hosts that run the path loop
     * themselves, wavefront by wavefront. */
    int32_t *next_scattered;
    size_t next_scattered_stride;
    float *next_org;        /* 3 floats per ray */
    size_t next_org_stride;
    float *next_dir;        /* 3 floats per ray */
    size_t next_dir_stride;
    float *next_weight;     /* 3 floats per ray */
    size_t next_weight_stride;
    uint64_t *next_seed;    /* the seed dc_volume_path gives the next ray */
    size_t next_seed_stride;
} dc_batch_out;

/* The host's occlusion for a whole batch of shadow rays (wavefront
 * hosts): for i < n, blocked[i] = 1 when a surface lies on org_i + t dir_i,
 * t in (0, distance_i) (INFINITY toward distant lights), at time_i; 0
 * otherwise. The arrays are packed (3 floats per origin and direction).
 * Called once per worker and batch chunk with every light sample of its
 * rays; the estimates are finished afterwards. [thread-safe] */
typedef void (*dc_occluded_batch_fn)(void *user, uint32_t n, const float *org, const float *dir, const float *distance,
                                     const float *time, uint8_t *blocked);

/* Workers for batches: per-worker buffers, kept warm between batches. */
typedef struct dc_workers dc_workers;

/*! dc_workers_create() : workers for batches over ctx (committed). threads
 *  0 runs batches on the host's parallel_for (dc_context_desc.host), or on
 *  the calling thread when the host has none; threads >= 1 on that many
 *  threads of the library's own (pthreads; 1 is the calling thread).
 *  @return DC_OK | DC_ERROR_INVALID_ARGUMENT (NULL, more than 256) |
 *  DC_ERROR_INVALID_OPERATION (not committed) | DC_ERROR_OUT_OF_MEMORY.
 *  Ownership: the caller frees it with dc_workers_destroy() before ctx.
 *  [thread-safe] */
DC_API dc_status dc_workers_create(const dc_context *ctx, uint32_t threads, dc_workers **out);
DC_API void dc_workers_destroy(dc_workers *workers);
/*! dc_workers_counters() : the counters of every worker's buffer, summed
 *  (as dc_segments_counters). */
DC_API dc_status dc_workers_counters(const dc_workers *workers, dc_counters *out);
/*! dc_workers_last_error_message() : the message of the batch's first
 *  failed ray ("" if none). Valid until the next batch. */
DC_API const char *dc_workers_last_error_message(const dc_workers *workers);

/*! dc_estimate_batch() : dc_estimate_aovs() for every ray of the batch:
 *  radiance, transmittance and (when out->aovs) AOVs. With opt->lights and
 *  occluded_batch, the library's lights ask the host about occlusion in
 *  one call per chunk of rays instead of the light set's per-ray callback.
 *  [thread-safe] on ctx; one batch at a time per dc_workers. */
DC_API dc_status dc_estimate_batch(dc_workers *workers, const dc_ray_batch *rays, const dc_estimate_options *opt,
                                   dc_occluded_batch_fn occluded_batch, void *occluded_user, const dc_batch_out *out);

/*! dc_transmittance_batch() : dc_transmittance() of every ray (the
 *  segment tmin..tmax of each): out->transmittance. */
DC_API dc_status dc_transmittance_batch(dc_workers *workers, const dc_ray_batch *rays, const dc_march_options *opt,
                                        const dc_batch_out *out);

/*! dc_free_flight_batch() : dc_free_flight() of every ray through the
 *  volumes a ray of type sees: out->event, t, weight; history may be NULL
 *  (1) or 3 floats per ray at history_stride. */
DC_API dc_status dc_free_flight_batch(dc_workers *workers, const dc_ray_batch *rays, dc_ray_type type,
                                      const dc_march_options *opt, const float *history, size_t history_stride,
                                      const dc_batch_out *out);

/*! dc_volume_path_batch() : dc_volume_path() of every ray: radiance,
 *  transmittance, AOVs. The path's intersect and shade callbacks are
 *  called per continuing ray, from the worker threads. */
DC_API dc_status dc_volume_path_batch(dc_workers *workers, const dc_ray_batch *rays, const dc_path_options *opt,
                                      dc_occluded_batch_fn occluded_batch, void *occluded_user,
                                      const dc_batch_out *out);

/*==== Entry points of older headers ======================================*/
/* What hosts built against 0.1 and 0.2 call by these names (the macros
 * above route new builds to the _size functions): each fills the layout of
 * the release that host was built with. */
DC_API void(dc_context_desc_init)(dc_context_desc *desc);
DC_API void(dc_march_options_init)(dc_march_options *opt);
DC_API void(dc_estimate_options_init)(dc_estimate_options *opt);

#ifdef __cplusplus
}
#endif

#endif /* DECOUPLED_H */
