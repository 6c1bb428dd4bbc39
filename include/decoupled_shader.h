/*
 * decoupled_shader.h - the volume shader plugin ABI of the decoupled library.
 *
 * A plugin author includes only this header. A plugin is a shared object that
 * exports exactly one symbol, dc_plugin_entry(), which hands the host a table
 * of shader descriptors. Plugins never link libdecoupled: every service they
 * need (logging, path resolution) comes through the dc_host table.
 *
 * Versioning: every struct that crosses the boundary starts with
 *   uint32_t abi_version;   (major << 16) | minor of the side that filled it
 *   uint32_t struct_size;   sizeof the struct as that side compiled it
 * The host refuses a plugin whose major differs from its own and accepts any
 * minor, older or newer. Structs are append-only; a field added later is
 * marked "since ABI 1.x" and is read only when offsetof(field) < struct_size
 * (a missing field means its documented default). The host refuses a struct
 * smaller than its ABI 1.0 layout, walks the parameter table by the stride
 * the plugin declares (params[0].struct_size), and ignores trailing fields it
 * does not know. Structs without a version header (dc_param_value,
 * dc_closure_soa, dc_phase_lobe) are frozen: they never change, so they may be
 * embedded. docs/PLUGINS.md, section 8, states the rules in full.
 *
 * Threading tags used below:
 *   [load-time, serialized]  called by the host from one thread at a time
 *   [thread-safe]            called concurrently from many threads; must be
 *                            reentrant and touch no mutable global state
 *
 * Units: distances are in world units; coefficients (sigma_s, sigma_a) are per
 * world unit of path length; emission is radiance added per world unit.
 */
#ifndef DECOUPLED_SHADER_H
#define DECOUPLED_SHADER_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* uint32_t, int32_t */

#ifdef __cplusplus
extern "C" {
#endif

/*==== ABI version =========================================================*/

#define DC_ABI_VERSION_MAJOR 1
#define DC_ABI_VERSION_MINOR 2
#define DC_ABI_VERSION ((uint32_t)((DC_ABI_VERSION_MAJOR << 16) | DC_ABI_VERSION_MINOR))
#define DC_ABI_MAJOR(v) ((uint32_t)(v) >> 16)
#define DC_ABI_MINOR(v) ((uint32_t)(v)&0xffffu)

/* Fill in the two leading fields of any ABI struct. */
#define DC_ABI_HEADER(type) DC_ABI_VERSION, (uint32_t)sizeof(type)

/*==== Export and alignment ================================================*/

#if defined(_WIN32)
#define DC_PLUGIN_EXPORT __declspec(dllexport)
#elif defined(__GNUC__)
#define DC_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define DC_PLUGIN_EXPORT
#endif

/* Arrays handed to eval() are aligned to DC_BATCH_ALIGN bytes. */
#define DC_BATCH_ALIGN 32

/*==== Status codes ========================================================*/

/* Status returned by every fallible call of the host API and of plugin
 * callbacks. Values are pinned; new codes may be added in future versions,
 * so treat any unknown non-zero value as a failure. */
typedef enum dc_status {
    DC_OK = 0,
    DC_ERROR_UNKNOWN = 1,
    DC_ERROR_INVALID_ARGUMENT = 2,  /* a NULL, NaN, out-of-range or unknown value */
    DC_ERROR_INVALID_OPERATION = 3, /* right arguments, wrong time (e.g. edit after commit) */
    DC_ERROR_OUT_OF_MEMORY = 4,
    DC_ERROR_IO = 5,                /* a file could not be opened or read */
    DC_ERROR_PLUGIN_ABI = 6,        /* a plugin's ABI version or struct sizes do not fit */
    DC_ERROR_PLUGIN_FAILED = 7,     /* a plugin callback reported failure */
    DC_ERROR_CANCELLED = 8,
    DC_ERROR_UNSUPPORTED = 9        /* a feature the shader or build does not provide */
} dc_status;

/*==== Host services =======================================================*/

typedef enum dc_log_level {
    DC_LOG_DEBUG = 0,
    DC_LOG_INFO = 1,
    DC_LOG_WARNING = 2,
    DC_LOG_ERROR = 3
} dc_log_level;

/* Since ABI 1.2: one task of a parallel_for, over the indices
 * [first, last), run by worker `worker`. */
typedef void (*dc_task_fn)(void *user, uint32_t first, uint32_t last, uint32_t worker);

/* The table of services a host offers to plugins. Owned by the host and valid
 * for as long as any shader of the plugin is in use. */
typedef struct dc_host {
    uint32_t abi_version;
    uint32_t struct_size;
    void *host_data; /* opaque to plugins */

    /* Report a message. A shader whose init() fails logs its reason here at
     * DC_LOG_ERROR; the host turns it into its error message. [thread-safe] */
    void (*log)(const struct dc_host *host, dc_log_level level, const char *message);

    /* Resolve a (possibly relative) file name the way the host finds assets,
     * writing a NUL-terminated path of at most out_size bytes.
     * @return DC_OK | DC_ERROR_IO (not found) | DC_ERROR_INVALID_ARGUMENT
     * (out too small). [thread-safe] */
    dc_status (*resolve_path)(const struct dc_host *host, const char *path, char *out,
                              size_t out_size);

    /* Since ABI 1.2: the host's task system (TBB, its own pool), for the
     * library's batches and for shaders' own parallel work (an init that
     * builds tables): run task(user, first, last, worker) over disjoint
     * ranges that cover [0, count), possibly concurrently, and return once
     * all have run. worker is below `workers`, and no two tasks running at
     * once share one (a task may keep per-worker scratch by it). NULL (or a
     * host table of ABI 1.0/1.1): tasks run one after the other on the
     * calling thread. [thread-safe] */
    void (*parallel_for)(const struct dc_host *host, uint32_t count, dc_task_fn task, void *user);
    uint32_t workers; /* the most workers parallel_for runs tasks on, >= 1 */
} dc_host;

/*==== Parameters ==========================================================*/

typedef enum dc_param_type {
    DC_PARAM_FLOAT = 1,  /* float                      */
    DC_PARAM_INT = 2,    /* int32_t                    */
    DC_PARAM_COLOR = 3,  /* float[3], linear RGB       */
    DC_PARAM_VECTOR = 4, /* float[3], a direction      */
    DC_PARAM_POINT = 5,  /* float[3], a position       */
    DC_PARAM_STRING = 6  /* const char *, UTF-8        */
} dc_param_type;

/* Bits of dc_param_desc.flags. */
#define DC_PARAM_HAS_MIN 0x1u /* min is meaningful: values below are refused */
#define DC_PARAM_HAS_MAX 0x2u /* max is meaningful: values above are refused */

/* A default value. Only the member that matches the parameter's type is read:
 * f[0] for FLOAT, f[0..2] for COLOR/VECTOR/POINT, i for INT, s for STRING.
 * An array parameter's elements all start at this value. */
typedef struct dc_param_value {
    float f[3];
    int32_t i;
    const char *s;
} dc_param_value;

/* One shader parameter, OSL-style: a typed name, a default and metadata.
 * Lives in a static table of the plugin; valid while the plugin is loaded. */
typedef struct dc_param_desc {
    uint32_t abi_version;
    uint32_t struct_size;
    const char *name;       /* unique within the shader, [A-Za-z_][A-Za-z0-9_]* */
    dc_param_type type;
    uint32_t array_length;  /* 0 = scalar; N = a fixed array of N elements */
    dc_param_value default_value;
    uint32_t flags;         /* DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX */
    double min, max;        /* bounds on every component, when flagged */
    const char *help;       /* one sentence; may be NULL */
    const char *label;      /* UI label; may be NULL */
    const char *widget;     /* OSL widget hint ("number", "checkBox", "filename", ...); may be NULL */
    const char *page;       /* UI grouping; may be NULL */
} dc_param_desc;

/*==== Shader callbacks ====================================================*/

/* Arguments of init(). The host owns every pointer; values[i] points at the
 * current value of params[i]: float[], int32_t[], float[3*n] or
 * const char *[], with max(1, array_length) elements. The pointers are valid
 * only during the call: copy what the instance keeps. */
typedef struct dc_init_args {
    uint32_t abi_version;
    uint32_t struct_size;
    const dc_host *host;
    const struct dc_shader_desc *shader;
    const void *const *values;
    const char *volume_name; /* for messages; never NULL */
    void **instance;         /* OUTPUT: the shader's per-instance data (may be NULL) */
} dc_init_args;

/* Arguments of bounds(): the object-space box the shader is non-zero in. */
typedef struct dc_bounds_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    float *lower; /* OUTPUT: float[3] */
    float *upper; /* OUTPUT: float[3] */
} dc_bounds_args;

/* Arguments of samples() and majorant(): a ray interval in object space.
 * dir is the world ray direction carried to object space (not normalised):
 * the object-space length of the interval is (t1 - t0) * |dir|. */
typedef struct dc_interval_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    const float *org; /* float[3], object space */
    const float *dir; /* float[3], object space */
    float t0, t1;     /* world ray parameters, t0 < t1 */
    uint32_t lod;     /* since ABI 1.2: the level of detail asked for (DC_LOD_MAX) */
} dc_interval_args;

/* Levels of detail (since ABI 1.2). dc_interval_args, dc_spans_args and
 * dc_eval_args end in `lod`, the level the host asks the shader to read for
 * the ray they belong to: 0 (what a host of ABI 1.0 or 1.1 means, whose
 * structs end before the field: read it only when
 * offsetof(dc_eval_args, lod) < struct_size) is the shader's own data, each
 * level above it a version filtered to twice the feature size of the one
 * below. Hosts ask coarser levels for rays whose contribution is smooth
 * (deep bounces of a path and their shadow rays). A shader with levels reads
 * level lod (its coarsest for a larger lod) and counts samples() and its
 * spans' samples in that level's voxels, with spans and majorants that bound
 * it; a shader without levels ignores the field. Every call about one ray
 * carries the same lod. */
#define DC_LOD_MAX 15 /* the largest lod a host asks for */

/*==== Phase functions (since ABI 1.1) =====================================*/

/* The phase function types a lobe can have. Every type is normalised to 1
 * over the sphere (per steradian) and is a function of the cosine of the
 * scattering angle, cos = +1 being forward scattering. Values are pinned. */
typedef enum dc_phase_type {
    DC_PHASE_ISOTROPIC = 0,       /* 1 / (4 pi); no parameters */
    DC_PHASE_HG = 1,              /* Henyey-Greenstein; param[0] = g in (-1, 1) */
    DC_PHASE_DOUBLE_HG = 2,       /* w HG(g1) + (1 - w) HG(g2); param[0] = g1, param[1] = g2,
                                     both in (-1, 1), param[2] = w in [0, 1] */
    DC_PHASE_RAYLEIGH = 3,        /* 3 / (16 pi) (1 + cos^2); no parameters */
    DC_PHASE_DRAINE = 4,          /* Draine (2003); param[0] = g in (-1, 1), param[1] = alpha >= 0
                                     (alpha = 0 is HG, alpha = 1 Cornette-Shanks) */
    DC_PHASE_FOURNIER_FORAND = 5, /* Fournier & Forand (1994), as Fournier & Jonasz (1999)
                                     normalise it; param[0] = real refractive index
                                     n in (1, 2], param[1] = slope mu of the particle size
                                     distribution in (3, 5). Its forward peak is infinite:
                                     the value at cos = 1 is its mean over the float cell
                                     [1 - 2^-25, 1] */
    DC_PHASE_MIE = 6,             /* approximate Mie for water droplets (Jendersie & d'Eon 2023,
                                     an HG + Draine blend); param[0] = droplet diameter in
                                     micrometres, (0, 50] */
    DC_PHASE_MIE_HAZY = 7,        /* POV-Ray's "Mie hazy" (type 2), normalised:
                                     (1 + 9 ((1 + cos) / 2)^8) / (8 pi); no parameters */
    DC_PHASE_MIE_MURKY = 8        /* POV-Ray's "Mie murky" (type 3), normalised:
                                     (1 + 50 ((1 + cos) / 2)^32) / (2 pi (2 + 100 / 33)) */
} dc_phase_type;

/* One weighted lobe of a phase function. Frozen layout. A phase function is
 * sum_k weight[k][c] p_k(cos) per channel c; the host normalises the weights
 * of a shader's lobes so that they sum to 1 in every channel. Parameters a
 * type does not use are ignored. */
typedef struct dc_phase_lobe {
    uint32_t type;    /* dc_phase_type */
    float weight[3];  /* per channel, >= 0 */
    float param[3];   /* see dc_phase_type */
} dc_phase_lobe;

/* Most lobes a shader's phase() may declare. */
#define DC_SHADER_MAX_LOBES 4

/* Arguments of phase() (since ABI 1.1). */
typedef struct dc_phase_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    uint32_t capacity;     /* room in lobes[], DC_SHADER_MAX_LOBES */
    uint32_t *count;       /* OUTPUT: lobes written, [1, capacity] */
    dc_phase_lobe *lobes;  /* OUTPUT */
} dc_phase_args;

/*==== Occupancy spans (since ABI 1.1) =====================================*/

/* One occupied stretch of a ray interval, as spans() describes it. */
typedef struct dc_span {
    float t0, t1;      /* world ray parameters inside the interval; t0 < t1 */
    uint32_t samples;  /* steps the span needs at step rate 1, >= 1 */
    float majorant;    /* a bound of max over channels of sigma_s + sigma_a over the
                          span, or a negative value when the shader has none (the
                          interval's majorant() is then used) */
} dc_span;

/* Arguments of spans(): the interval as in dc_interval_args, and room for
 * capacity spans. */
typedef struct dc_spans_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    const float *org; /* float[3], object space */
    const float *dir; /* float[3], object space (not normalised) */
    float t0, t1;     /* world ray parameters, t0 < t1 */
    uint32_t capacity; /* room in spans[], at least 64 */
    uint32_t *count;  /* OUTPUT: spans written, [0, capacity]; 0: the interval is empty */
    dc_span *spans;   /* OUTPUT: sorted by t0, not overlapping */
    uint32_t lod;     /* since ABI 1.2: the level of detail asked for (DC_LOD_MAX, with
                         dc_interval_args) */
} dc_spans_args;

/* Closure outputs of a batch, structure of arrays, one element per point.
 * sigma_s, sigma_a: scattering and absorption coefficients per world unit.
 * emission: radiance emitted per world unit of path (added to the ray).
 * g: Henyey-Greenstein asymmetry in (-1, 1); 0 is isotropic. Read only for
 * shaders without a phase() callback; a shader with one leaves g alone.
 * The host zero-fills every array before the call. Frozen layout: the
 * closure of a later minor grows in dc_eval_args, after `out`. */
typedef struct dc_closure_soa {
    float *sigma_s[3];
    float *sigma_a[3];
    float *emission[3];
    float *g;
} dc_closure_soa;

/* Arguments of eval(): a batch of points along one ray, all inside one
 * interval of one volume. Arrays are aligned to DC_BATCH_ALIGN; count >= 1. */
typedef struct dc_eval_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    uint32_t count;
    const float *px, *py, *pz; /* object-space positions */
    const float *t;            /* world ray parameter of each point */
    const float *dir;          /* float[3], object-space ray direction (not normalised) */
    float time;                /* shutter time of the ray */
    dc_closure_soa out;        /* OUTPUT */
    uint32_t lod;              /* since ABI 1.2: the level of detail asked for (DC_LOD_MAX, with
                                  dc_interval_args) */
} dc_eval_args;

/* Bits of dc_shader_desc.flags. */
#define DC_SHADER_THREAD_UNSAFE 0x1u /* the host serializes every callback */

/* One volume shader. Lives in a static table of the plugin. */
typedef struct dc_shader_desc {
    uint32_t abi_version;
    uint32_t struct_size;
    const char *name; /* unique among all loaded shaders */
    const char *help; /* one paragraph; may be NULL */
    uint32_t flags;
    const dc_param_desc *params;
    uint32_t param_count;

    /* Validate the parameter values and build the instance data (load files,
     * precompute). On failure log the reason through args->host and return a
     * status other than DC_OK. [load-time, serialized] */
    dc_status (*init)(const dc_init_args *args);

    /* Free what init() made. Called once per successful init(); instance may
     * be NULL. [load-time, serialized] */
    void (*release)(void *instance);

    /* Object-space bounding box; nothing outside it is ever evaluated.
     * @return DC_OK, or an error for an instance that is empty. [thread-safe] */
    dc_status (*bounds)(const dc_bounds_args *args);

    /* How many samples the shader needs over [t0, t1] to resolve its detail,
     * at a step rate of 1. A homogeneous medium needs 1; a voxel grid about
     * one per voxel crossed. The host multiplies by its step rate. Must
     * return >= 1. [thread-safe] */
    uint32_t (*samples)(const dc_interval_args *args);

    /* Evaluate the closure at every point of the batch. [thread-safe] */
    void (*eval)(const dc_eval_args *args);

    /* Optional (may be NULL): an upper bound of max over channels of
     * sigma_s + sigma_a over the interval, written to *out. Needed only by
     * the unbiased reference estimator. @return DC_OK. [thread-safe] */
    dc_status (*majorant)(const dc_interval_args *args, float *out);

    /* Since ABI 1.1. Optional (may be NULL, and is for every 1.0 shader):
     * the instance's phase function as 1 to capacity weighted lobes,
     * constant over the volume. Called once after init(). Without it the
     * phase function is Henyey-Greenstein with eval()'s out.g at each point;
     * with it, out.g is ignored. Where volumes overlap, the host mixes their
     * lobes with weights sigma_s (the physical mixture). A lobe with a bad
     * type or parameter fails the commit, naming the volume and the lobe.
     * @return DC_OK, or an error after logging the reason.
     * [load-time, serialized] */
    dc_status (*phase)(const dc_phase_args *args);

    /* Since ABI 1.1. Optional (may be NULL): where along the interval the
     * shader is not empty. Everything outside the spans written is empty:
     * no step is placed and eval() is never called there. Each span has
     * its own sample count (replacing samples() for it) and may have its
     * own majorant (replacing majorant(), so tracking walks take local
     * bounds). A shader with more occupied stretches than capacity merges
     * neighbours (a merged span covers the empty space between them).
     * Must be consistent with eval(): a span must cover every point where
     * the closure is not zero. @return DC_OK, or any other status to fall
     * back to samples() over the whole interval. [thread-safe] */
    dc_status (*spans)(const dc_spans_args *args);
} dc_shader_desc;

/* What dc_plugin_entry() returns: the plugin's shaders. Static data of the
 * plugin, valid until the shared object is unloaded. */
typedef struct dc_plugin_desc {
    uint32_t abi_version;
    uint32_t struct_size;
    const char *name;    /* e.g. "noise" */
    const char *version; /* the plugin's own version, e.g. "1.0.0" */
    const dc_shader_desc *const *shaders;
    uint32_t shader_count;
} dc_plugin_desc;

/* The one symbol a plugin exports. The host calls it once after dlopen with
 * its services table; the plugin stores *out and returns DC_OK, or logs a
 * reason and returns an error. [load-time, serialized] */
typedef dc_status (*dc_plugin_entry_fn)(const dc_host *host, const dc_plugin_desc **out);
#define DC_PLUGIN_ENTRY_SYMBOL "dc_plugin_entry"

#ifdef __cplusplus
}
#endif

#endif /* DECOUPLED_SHADER_H */
