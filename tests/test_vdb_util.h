/*
 * test_vdb_util.h - helpers shared by the vdb shader tests: load the plugin
 * through the public API, make instances with chosen parameter values by
 * calling the descriptor's callbacks directly (so points can be evaluated
 * one by one), and catch what the shader logs.
 */
#ifndef DC_TEST_VDB_UTIL_H
#define DC_TEST_VDB_UTIL_H

#include <stdint.h>

#include "decoupled.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One parameter override: name and value as text ("1.5", "0.5,0.5,1", a
 * string), parsed by the parameter's declared type. */
typedef struct vdbt_param {
    const char *name;
    const char *value;
} vdbt_param;

/* A shader instance made directly through the descriptor. */
typedef struct vdbt_instance {
    const dc_shader_desc *shader;
    void *data; /* what init() produced */
} vdbt_instance;

/* A context with the plugin at plugin_path loaded; aborts the test on
 * failure. */
dc_context *vdbt_context(const char *plugin_path);

/* The shader called name in ctx (fails the test when missing). */
const dc_shader_desc *vdbt_shader(const dc_context *ctx, const char *name);

/* Run init() with the defaults overridden by params. Returns its status;
 * on DC_OK inst is filled. Messages logged by the shader are kept (see
 * vdbt_log()). */
dc_status vdbt_open(const dc_shader_desc *shader, const vdbt_param *params, int count,
                    vdbt_instance *inst);
void vdbt_close(vdbt_instance *inst);

/* Everything the shader logged since the last vdbt_open(), one line each. */
const char *vdbt_log(void);

/* Evaluate n points (any n); writes sigma_t (channel 0 of sigma_s +
 * sigma_a), optionally the closure's channels. out arrays hold n floats;
 * any output may be NULL. */
void vdbt_eval(const vdbt_instance *inst, uint32_t n, const float *px, const float *py,
               const float *pz, float *sigma_t, float *sigma_s_rgb /* 3n */,
               float *emission_rgb /* 3n */);

/* The same for rays of shutter time `time` (vdbt_eval() uses 0). */
void vdbt_eval_at(const vdbt_instance *inst, float time, uint32_t n, const float *px, const float *py,
                  const float *pz, float *sigma_t, float *sigma_s_rgb, float *emission_rgb);

/* The level of detail (dc_eval_args.lod, ABI 1.2) the calls below ask for
 * from now on; 0 at the start. */
void vdbt_set_lod(uint32_t lod);

/* The shader's bounds() (asserts DC_OK). */
void vdbt_bounds(const vdbt_instance *inst, float lower[3], float upper[3]);

/* The shader's samples() over [t0, t1] of org + t dir. */
uint32_t vdbt_samples(const vdbt_instance *inst, const float org[3], const float dir[3], float t0,
                      float t1);

/* The shader's majorant() over the same kind of interval. */
float vdbt_majorant(const vdbt_instance *inst, const float org[3], const float dir[3], float t0,
                    float t1);

/* The shader's spans() over the same kind of interval into spans[capacity];
 * returns its status, *count the spans written. */
dc_status vdbt_spans(const vdbt_instance *inst, const float org[3], const float dir[3], float t0,
                     float t1, dc_span *spans, uint32_t capacity, uint32_t *count);

#ifdef __cplusplus
}
#endif

#endif
