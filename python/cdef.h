/* cdef.h - what the Python package sees of include/decoupled.h and
 * include/decoupled_shader.h, in the C subset cffi parses (no macros with
 * arguments, no attributes, no inline functions). Every struct of both
 * headers is declared field by field, so that cffi's API mode checks each
 * layout against the C compiler's when the extension is built, and
 * tests/test_layout.py checks them once more, struct by struct and field by
 * field, against a program the C compiler builds from the headers alone.
 * The deprecated entry points are left out. After the library's
 * declarations come the extension's own helpers (dcpy_*), defined in
 * build_ffi.py. */

/*==== decoupled_shader.h ===================================================*/

#define DC_ABI_VERSION_MAJOR ...
#define DC_ABI_VERSION_MINOR ...
#define DC_BATCH_ALIGN ...
#define DC_PARAM_HAS_MIN ...
#define DC_PARAM_HAS_MAX ...
#define DC_SHADER_MAX_LOBES ...
#define DC_SHADER_THREAD_UNSAFE ...

typedef enum dc_status {
    DC_OK = 0,
    DC_ERROR_UNKNOWN = 1,
    DC_ERROR_INVALID_ARGUMENT = 2,
    DC_ERROR_INVALID_OPERATION = 3,
    DC_ERROR_OUT_OF_MEMORY = 4,
    DC_ERROR_IO = 5,
    DC_ERROR_PLUGIN_ABI = 6,
    DC_ERROR_PLUGIN_FAILED = 7,
    DC_ERROR_CANCELLED = 8,
    DC_ERROR_UNSUPPORTED = 9
} dc_status;

typedef enum dc_log_level {
    DC_LOG_DEBUG = 0,
    DC_LOG_INFO = 1,
    DC_LOG_WARNING = 2,
    DC_LOG_ERROR = 3
} dc_log_level;

typedef void (*dc_task_fn)(void *user, uint32_t first, uint32_t last, uint32_t worker);

typedef struct dc_host {
    uint32_t abi_version;
    uint32_t struct_size;
    void *host_data;
    void (*log)(const struct dc_host *host, dc_log_level level, const char *message);
    dc_status (*resolve_path)(const struct dc_host *host, const char *path, char *out,
                              size_t out_size);
    void (*parallel_for)(const struct dc_host *host, uint32_t count, dc_task_fn task, void *user);
    uint32_t workers;
} dc_host;

typedef enum dc_param_type {
    DC_PARAM_FLOAT = 1,
    DC_PARAM_INT = 2,
    DC_PARAM_COLOR = 3,
    DC_PARAM_VECTOR = 4,
    DC_PARAM_POINT = 5,
    DC_PARAM_STRING = 6
} dc_param_type;

typedef struct dc_param_value {
    float f[3];
    int32_t i;
    const char *s;
} dc_param_value;

typedef struct dc_param_desc {
    uint32_t abi_version;
    uint32_t struct_size;
    const char *name;
    dc_param_type type;
    uint32_t array_length;
    dc_param_value default_value;
    uint32_t flags;
    double min, max;
    const char *help;
    const char *label;
    const char *widget;
    const char *page;
} dc_param_desc;

struct dc_shader_desc;

typedef struct dc_init_args {
    uint32_t abi_version;
    uint32_t struct_size;
    const dc_host *host;
    const struct dc_shader_desc *shader;
    const void *const *values;
    const char *volume_name;
    void **instance;
} dc_init_args;

typedef struct dc_bounds_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    float *lower;
    float *upper;
} dc_bounds_args;

typedef struct dc_interval_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    const float *org;
    const float *dir;
    float t0, t1;
    uint32_t lod;
} dc_interval_args;

typedef enum dc_phase_type {
    DC_PHASE_ISOTROPIC = 0,
    DC_PHASE_HG = 1,
    DC_PHASE_DOUBLE_HG = 2,
    DC_PHASE_RAYLEIGH = 3,
    DC_PHASE_DRAINE = 4,
    DC_PHASE_FOURNIER_FORAND = 5,
    DC_PHASE_MIE = 6,
    DC_PHASE_MIE_HAZY = 7,
    DC_PHASE_MIE_MURKY = 8
} dc_phase_type;

typedef struct dc_phase_lobe {
    uint32_t type;
    float weight[3];
    float param[3];
} dc_phase_lobe;

typedef struct dc_phase_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    uint32_t capacity;
    uint32_t *count;
    dc_phase_lobe *lobes;
} dc_phase_args;

typedef struct dc_span {
    float t0, t1;
    uint32_t samples;
    float majorant;
} dc_span;

typedef struct dc_spans_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    const float *org;
    const float *dir;
    float t0, t1;
    uint32_t capacity;
    uint32_t *count;
    dc_span *spans;
    uint32_t lod;
} dc_spans_args;

typedef struct dc_closure_soa {
    float *sigma_s[3];
    float *sigma_a[3];
    float *emission[3];
    float *g;
} dc_closure_soa;

typedef struct dc_eval_args {
    uint32_t abi_version;
    uint32_t struct_size;
    void *instance;
    uint32_t count;
    const float *px, *py, *pz;
    const float *t;
    const float *dir;
    float time;
    dc_closure_soa out;
    uint32_t lod;
} dc_eval_args;

typedef struct dc_shader_desc {
    uint32_t abi_version;
    uint32_t struct_size;
    const char *name;
    const char *help;
    uint32_t flags;
    const dc_param_desc *params;
    uint32_t param_count;
    dc_status (*init)(const dc_init_args *args);
    void (*release)(void *instance);
    dc_status (*bounds)(const dc_bounds_args *args);
    uint32_t (*samples)(const dc_interval_args *args);
    void (*eval)(const dc_eval_args *args);
    dc_status (*majorant)(const dc_interval_args *args, float *out);
    dc_status (*phase)(const dc_phase_args *args);
    dc_status (*spans)(const dc_spans_args *args);
} dc_shader_desc;

typedef struct dc_plugin_desc {
    uint32_t abi_version;
    uint32_t struct_size;
    const char *name;
    const char *version;
    const dc_shader_desc *const *shaders;
    uint32_t shader_count;
} dc_plugin_desc;

/*==== decoupled.h: version, handles, context ===============================*/

#define DC_VERSION_MAJOR ...
#define DC_VERSION_MINOR ...
#define DC_VERSION_PATCH ...
#define DC_VERSION_NUMBER ...
#define DC_CONTEXT_NO_BUILTINS ...
#define DC_MAX_MOTION_SAMPLES ...
#define DC_VISIBLE_CAMERA ...
#define DC_VISIBLE_SHADOW ...
#define DC_VISIBLE_INDIRECT ...
#define DC_VISIBLE_ALL ...
#define DC_PHASE_MAX_LOBES ...
#define DC_SOBOL_MAX_DIMS ...
#define DC_LIGHT_DELTA ...
#define DC_LIGHT_TWO_SIDED ...
#define DC_MAX_LIGHT_GROUPS ...

unsigned dc_version_number(void);
const char *dc_version_string(void);
const char *dc_status_string(dc_status status);
const char *dc_param_type_string(dc_param_type type);

typedef struct dc_context dc_context;
typedef struct dc_volume dc_volume;
typedef struct dc_plugin dc_plugin;
typedef struct dc_segments dc_segments;

typedef struct dc_allocator {
    void *(*alloc)(void *user, size_t size, size_t align);
    void (*free)(void *user, void *ptr);
    void *user;
} dc_allocator;

typedef void (*dc_error_fn)(void *user, dc_status status, const char *message);

typedef struct dc_context_desc {
    uint32_t struct_size;
    const dc_allocator *allocator;
    dc_error_fn error_fn;
    void *error_user;
    const char *plugin_path;
    uint32_t flags;
    const dc_host *host;
    const volatile int32_t *cancel;
} dc_context_desc;

void dc_context_desc_init_size(dc_context_desc *desc, size_t size);
dc_status dc_context_create(const dc_context_desc *desc, dc_context **out);
void dc_context_destroy(dc_context *ctx);
void dc_context_set_error_callback(dc_context *ctx, dc_error_fn fn, void *user);
const char *dc_context_last_error_message(const dc_context *ctx);
dc_status dc_context_commit(dc_context *ctx);
int dc_context_is_committed(const dc_context *ctx);
dc_status dc_context_bounds(const dc_context *ctx, float lower[3], float upper[3]);

dc_status dc_context_load_plugin(dc_context *ctx, const char *path_or_name, dc_plugin **out);
const dc_plugin_desc *dc_plugin_desc_get(const dc_plugin *plugin);
const char *dc_plugin_path(const dc_plugin *plugin);
const dc_shader_desc *dc_context_find_shader(const dc_context *ctx, const char *name);

dc_status dc_volume_create(dc_context *ctx, const char *shader_name, dc_volume **out);
dc_status dc_volume_set_name(dc_volume *vol, const char *name);
dc_status dc_volume_set_param(dc_volume *vol, const char *name, dc_param_type type,
                              const void *data, uint32_t count);
dc_status dc_volume_set_transform(dc_volume *vol, const float m[16]);
dc_status dc_volume_set_motion(dc_volume *vol, uint32_t count, const float *times,
                               const float *matrices);
dc_status dc_volume_set_visibility(dc_volume *vol, uint32_t flags);

/*==== Phase functions ======================================================*/

typedef struct dc_phase {
    uint32_t count;
    dc_phase_lobe lobes[8];
} dc_phase;

dc_status dc_phase_init(dc_phase *out, dc_phase_type type, const float param[3]);
dc_status dc_phase_check(const dc_phase *phase, char *why, size_t why_size);
float dc_phase_eval(const dc_phase *phase, float cos_theta, float value[3]);
float dc_phase_sample(const dc_phase *phase, const float dir[3], const float u[3], float out[3],
                      float value[3]);
float dc_phase_mean_cosine(const dc_phase *phase);
const char *dc_phase_type_string(dc_phase_type type);

/*==== Rays, marches, segments ==============================================*/

typedef struct dc_ray {
    float org[3];
    float dir[3];
    float tmin, tmax;
    float time;
    uint64_t seed;
} dc_ray;

typedef enum dc_jitter {
    DC_JITTER_PER_STEP = 0,
    DC_JITTER_PER_RAY = 1,
    DC_JITTER_MIDPOINT = 2
} dc_jitter;

typedef enum dc_ray_type {
    DC_RAY_CAMERA = 0,
    DC_RAY_INDIRECT = 1
} dc_ray_type;

typedef enum dc_transmittance_method {
    DC_TRANSMITTANCE_MARCH = 0,
    DC_TRANSMITTANCE_RATIO_TRACKING = 1,
    DC_TRANSMITTANCE_UNBIASED_MARCH = 2
} dc_transmittance_method;

typedef struct dc_march_settings {
    uint32_t struct_size;
    float step_rate;
    dc_jitter jitter;
    float rr_threshold;
    uint32_t max_steps;
} dc_march_settings;

typedef struct dc_march_options {
    uint32_t struct_size;
    float step_rate;
    dc_jitter jitter;
    float rr_threshold;
    uint32_t max_steps;
    dc_ray_type ray_type;
    dc_transmittance_method transmittance;
    uint32_t lod;
} dc_march_options;

void dc_march_options_init_size(dc_march_options *opt, size_t size);

typedef struct dc_segment {
    float t0, t1;
    float sigma_s[3];
    float sigma_a[3];
    float emission[3];
    float g;
    float tau0[3];
} dc_segment;

typedef struct dc_stats {
    uint64_t rays;
    uint64_t steps;
    uint64_t shader_points;
    uint64_t shadow_rays;
    uint64_t shadow_points;
    uint64_t sanitized;
} dc_stats;

dc_status dc_segments_create(const dc_context *ctx, dc_segments **out);
void dc_segments_destroy(dc_segments *seg);
const char *dc_segments_last_error_message(const dc_segments *seg);
void dc_segments_reset_stats(dc_segments *seg);

typedef struct dc_counters {
    uint32_t struct_size;
    uint32_t reserved;
    dc_stats stats;
    uint64_t capped;
} dc_counters;

dc_status dc_segments_counters(const dc_segments *seg, dc_counters *out);
dc_status dc_segments_copy(dc_segments *dst, const dc_segments *src);
dc_status dc_march(const dc_context *ctx, const dc_ray *ray, const dc_march_options *opt,
                   dc_segments *seg);
uint32_t dc_segments_count(const dc_segments *seg);
dc_status dc_segments_get(const dc_segments *seg, uint32_t i, dc_segment *out);
void dc_segments_range(const dc_segments *seg, float *tmin, float *tmax);
void dc_segments_optical_depth(const dc_segments *seg, float t, float out[3]);
void dc_segments_transmittance(const dc_segments *seg, float t, float out[3]);
void dc_segments_emission(const dc_segments *seg, float out[3]);
float dc_segments_scatter_probability(const dc_segments *seg);

typedef struct dc_distance_sample {
    float t;
    float pdf;
    float weight[3];
    float transmittance[3];
    float sigma_s[3], sigma_a[3], emission[3];
    float g;
    uint32_t segment;
} dc_distance_sample;

typedef struct dc_scatter_sample {
    uint32_t struct_size;
    int scattered;
    float t;
    float pdf;
    float weight[3];
    float transmittance[3];
    float sigma_s[3], sigma_a[3], emission[3];
    uint32_t segment;
    dc_phase phase;
} dc_scatter_sample;

dc_status dc_segments_sample(const dc_segments *seg, float u, dc_scatter_sample *out);
float dc_segments_pdf(const dc_segments *seg, float t);
dc_status dc_segments_phase(const dc_segments *seg, uint32_t i, dc_phase *out);

dc_status dc_transmittance(const dc_context *ctx, const dc_ray *ray, const dc_march_options *opt,
                           dc_segments *seg, float out[3]);

typedef enum dc_event {
    DC_EVENT_ESCAPED = 0,
    DC_EVENT_SCATTERED = 1,
    DC_EVENT_ABSORBED = 2
} dc_event;

typedef struct dc_collision {
    uint32_t struct_size;
    dc_event event;
    float t;
    float weight[3];
    float sigma_s[3], sigma_a[3], emission[3];
    dc_phase phase;
} dc_collision;

dc_status dc_free_flight(const dc_context *ctx, const dc_ray *ray, dc_ray_type type,
                         const dc_march_options *opt, const float history[3], dc_segments *seg,
                         dc_collision *out);

float dc_random_uniform(uint64_t seed, uint32_t stream, uint32_t index);
float dc_random_sobol(uint32_t scramble, uint32_t index, uint32_t dim);

/*==== Lights ===============================================================*/

typedef struct dc_light_sample {
    float dir[3];
    float distance;
    float radiance[3];
} dc_light_sample;

typedef int (*dc_light_fn)(void *user, const float P[3], const float u[3], dc_light_sample *out);

typedef struct dc_light_query {
    uint32_t struct_size;
    uint32_t flags;
    float dir[3];
    float distance;
    float radiance[3];
    float pdf;
    uint32_t group;
} dc_light_query;

typedef int (*dc_light_sample_fn)(void *user, const float P[3], const float u[3],
                                  dc_light_query *out);
typedef int (*dc_light_pdf_fn)(void *user, const float P[3], const float dir[3],
                               dc_light_query *out);

typedef enum dc_light_type {
    DC_LIGHT_POINT = 0,
    DC_LIGHT_SPOT = 1,
    DC_LIGHT_DISTANT = 2,
    DC_LIGHT_SPHERE = 3,
    DC_LIGHT_QUAD = 4,
    DC_LIGHT_ENVIRONMENT = 5
} dc_light_type;

typedef struct dc_light {
    uint32_t struct_size;
    dc_light_type type;
    float color[3];
    float position[3];
    float direction[3];
    float radius;
    float angle;
    float inner_angle;
    float edge0[3], edge1[3];
    uint32_t group;
    uint32_t flags;
} dc_light;

void dc_light_init_size(dc_light *light, dc_light_type type, size_t size);

typedef enum dc_light_choice {
    DC_LIGHT_CHOICE_RECEIVED = 0,
    DC_LIGHT_CHOICE_POWER = 1,
    DC_LIGHT_CHOICE_UNIFORM = 2
} dc_light_choice;

typedef int (*dc_occluded_fn)(void *user, const float org[3], const float dir[3], float distance,
                              float time);

typedef struct dc_lights_desc {
    uint32_t struct_size;
    const dc_light *lights;
    uint32_t count;
    dc_light_choice choice;
    float scene_radius;
    dc_occluded_fn occluded;
    void *occluded_user;
    int mis;
} dc_lights_desc;

void dc_lights_desc_init_size(dc_lights_desc *desc, size_t size);

typedef struct dc_lights dc_lights;

dc_status dc_lights_create(dc_context *ctx, const dc_lights_desc *desc, dc_lights **out);
void dc_lights_destroy(dc_lights *lights);
uint32_t dc_lights_count(const dc_lights *lights);
int dc_lights_sample(const dc_lights *lights, const float P[3], float time, const float u[3],
                     dc_light_query *out);
int dc_lights_sample_light(const dc_lights *lights, uint32_t light, const float P[3], float time,
                           const float u[2], dc_light_query *out);
uint32_t dc_lights_hit(const dc_lights *lights, const float P[3], float time, const float dir[3],
                       dc_light_query *out, uint32_t capacity);

/*==== Estimators ===========================================================*/

typedef float (*dc_sampler_fn)(void *user, uint64_t seed, uint32_t index, uint32_t dim);

typedef enum dc_distance_sampling {
    DC_DISTANCE_SCATTER = 0,
    DC_DISTANCE_EQUIANGULAR = 1
} dc_distance_sampling;

typedef enum dc_estimator {
    DC_ESTIMATOR_DECOUPLED = 0,
    DC_ESTIMATOR_BRUTE_FORCE = 1,
    DC_ESTIMATOR_REFERENCE = 2
} dc_estimator;

typedef struct dc_estimate_options {
    uint32_t struct_size;
    dc_estimator estimator;
    dc_march_settings march;
    dc_march_settings shadow;
    uint32_t light_samples;
    dc_light_fn light;
    void *light_user;
    uint32_t guide_points;
    float guide_step_rate;
    dc_ray_type ray_type;
    dc_light_sample_fn light_sample;
    dc_light_pdf_fn light_pdf;
    dc_distance_sampling distance_sampling;
    uint64_t max_points;
    dc_sampler_fn sampler;
    void *sampler_user;
    dc_transmittance_method shadow_transmittance;
    const dc_lights *lights;
    uint32_t lod;
} dc_estimate_options;

void dc_estimate_options_init_size(dc_estimate_options *opt, size_t size);

typedef struct dc_estimate_result {
    float radiance[3];
    float transmittance[3];
} dc_estimate_result;

typedef struct dc_aovs {
    uint32_t struct_size;
    uint32_t light_groups;
    float emission[3];
    float direct[3];
    float group[8][3];
    float depth_mean;
    float depth_first;
    float indirect[3];
} dc_aovs;

dc_status dc_estimate_aovs(const dc_context *ctx, const dc_ray *ray, const dc_estimate_options *opt,
                           dc_segments *seg, dc_estimate_result *out, dc_aovs *aovs);
dc_status dc_estimate(const dc_context *ctx, const dc_ray *ray, const dc_estimate_options *opt,
                      dc_segments *seg, dc_estimate_result *out);

typedef enum dc_continuation {
    DC_CONTINUE_FROM_RECORD = 0,
    DC_CONTINUE_FREE_FLIGHT = 1
} dc_continuation;

typedef struct dc_bounce {
    uint32_t struct_size;
    int scattered;
    float t;
    float org[3], dir[3];
    float weight[3];
    float scatter[3];
    dc_phase phase;
} dc_bounce;

dc_status dc_bounce_sample(const dc_context *ctx, const dc_ray *ray, dc_ray_type type,
                           dc_continuation how, const dc_march_options *opt,
                           const float throughput[3], dc_segments *seg, const float u[4],
                           dc_bounce *out);
dc_status dc_direct_light(const dc_context *ctx, const float P[3], const float dir[3], float time,
                          const dc_phase *phase, const dc_estimate_options *opt, dc_segments *seg,
                          const float u[3], uint64_t seed, float out[3]);

/*==== Volume paths =========================================================*/

typedef float (*dc_intersect_fn)(void *user, const dc_ray *ray, uint32_t bounce);
typedef dc_status (*dc_shade_fn)(void *user, const dc_ray *ray, float t, uint32_t bounce,
                                 dc_segments *seg, float radiance[3]);

typedef struct dc_path_options {
    uint32_t struct_size;
    const dc_estimate_options *primary;
    const dc_estimate_options *indirect;
    uint32_t max_bounces;
    uint32_t split;
    uint32_t roulette_depth;
    uint32_t free_flight_depth;
    dc_intersect_fn intersect;
    dc_shade_fn shade;
    void *surface_user;
    uint32_t lod_bounce[8];
} dc_path_options;

void dc_path_options_init_size(dc_path_options *opt, size_t size);

typedef struct dc_path_result {
    uint32_t struct_size;
    float radiance[3];
    float transmittance[3];
} dc_path_result;

dc_status dc_volume_path(const dc_context *ctx, const dc_ray *ray, const dc_path_options *opt,
                         dc_segments *seg, dc_path_result *out, dc_aovs *aovs);

/*==== Batches ==============================================================*/

typedef struct dc_ray_batch {
    uint32_t struct_size;
    uint32_t count;
    const float *org;
    size_t org_stride;
    const float *dir;
    size_t dir_stride;
    const float *tmin;
    size_t tmin_stride;
    const float *tmax;
    size_t tmax_stride;
    const float *time;
    size_t time_stride;
    const uint64_t *seed;
    size_t seed_stride;
    uint64_t seed_base;
} dc_ray_batch;

void dc_ray_batch_of_rays(dc_ray_batch *out, const dc_ray *rays, uint32_t count);

typedef struct dc_batch_out {
    uint32_t struct_size;
    dc_status *status;
    size_t status_stride;
    float *radiance;
    size_t radiance_stride;
    float *transmittance;
    size_t transmittance_stride;
    dc_aovs *aovs;
    size_t aovs_stride;
    int32_t *event;
    size_t event_stride;
    float *t;
    size_t t_stride;
    float *weight;
    size_t weight_stride;
    int32_t *next_scattered;
    size_t next_scattered_stride;
    float *next_org;
    size_t next_org_stride;
    float *next_dir;
    size_t next_dir_stride;
    float *next_weight;
    size_t next_weight_stride;
    uint64_t *next_seed;
    size_t next_seed_stride;
} dc_batch_out;

typedef void (*dc_occluded_batch_fn)(void *user, uint32_t n, const float *org, const float *dir,
                                     const float *distance, const float *time, uint8_t *blocked);

typedef struct dc_workers dc_workers;

dc_status dc_workers_create(const dc_context *ctx, uint32_t threads, dc_workers **out);
void dc_workers_destroy(dc_workers *workers);
dc_status dc_workers_counters(const dc_workers *workers, dc_counters *out);
const char *dc_workers_last_error_message(const dc_workers *workers);
dc_status dc_estimate_batch(dc_workers *workers, const dc_ray_batch *rays,
                            const dc_estimate_options *opt, dc_occluded_batch_fn occluded_batch,
                            void *occluded_user, const dc_batch_out *out);
dc_status dc_transmittance_batch(dc_workers *workers, const dc_ray_batch *rays,
                                 const dc_march_options *opt, const dc_batch_out *out);
dc_status dc_free_flight_batch(dc_workers *workers, const dc_ray_batch *rays, dc_ray_type type,
                               const dc_march_options *opt, const float *history,
                               size_t history_stride, const dc_batch_out *out);
dc_status dc_volume_path_batch(dc_workers *workers, const dc_ray_batch *rays,
                               const dc_path_options *opt, dc_occluded_batch_fn occluded_batch,
                               void *occluded_user, const dc_batch_out *out);

/*==== The extension's own helpers (defined in build_ffi.py) ===================*/

/* The message dc_context_create() reports through its error callback. */
typedef struct dcpy_message {
    dc_status status;
    char text[1024];
} dcpy_message;
void dcpy_keep_message(void *user, dc_status status, const char *message);

/* The folder of the plugins the extension was built with ("" if none). */
const char *dcpy_plugin_dir(void);

/* dc_random_uniform(seed[i], stream, index) into out[i] for i < n; seeds at
 * seed_stride bytes, outputs packed. */
void dcpy_random_uniform_n(const uint64_t *seed, size_t seed_stride, size_t n, uint32_t stream,
                           uint32_t index, float *out);

/* A dc_shade_fn whose surface_user is float[3]: the constant radiance of
 * the background, for every surface and every escaping ray. */
dc_status dcpy_shade_constant(void *user, const dc_ray *ray, float t, uint32_t bounce,
                              dc_segments *seg, float radiance[3]);

/* tanf of the C library, for camera rays that match a C host's bit for bit. */
float tanf(float x);

/* The Python side of a dc_occluded_batch_fn (cffi's extern "Python",
 * defined in decoupled/context.py): user is a handle (ffi.new_handle) of
 * the object whose callable answers the chunk's shadow queries in one
 * Python call, with the GIL taken for that call only. */
extern "Python" void dcpy_occluded_batch(void *user, uint32_t n, const float *org,
                                         const float *dir, const float *distance,
                                         const float *time, uint8_t *blocked);
