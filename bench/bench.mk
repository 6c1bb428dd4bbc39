# bench/bench.mk - `make bench`: the performance harness (docs/PERFORMANCE.md).
#
#   make bench                     everything: scaling in N, equal error (with and
#                                  without unbiased ray-marching shadow rays), integrator
#                                  overhead, batched evaluation, threads, grid lookups
#                                  against a dense copy, the Python package's batches
#                                  against dcrender (batch), shadow rays at equal error,
#                                  the Mitsuba integrator against Mitsuba's volpath
#                                  (mitsuba); a table on stdout, $(OUT)/bench/results.csv
#                                  and PNG plots
#   make bench BENCH_ARGS=--quick  a fast pass over the same code (smaller sweeps)
#   make bench BENCH_LIB_DIR=DIR   measure a patched copy of lib/ kept in DIR
#   make bench BENCH_BASE=no       without the multiple-scattering comparison against
#                                  dcrender at the base commit (built from git)
#   make check-bench               the harness's own parts against closed forms
#                                  (light sampling, film strata, paths of all orders,
#                                  step counts, RMSE correction, timing shim, dense
#                                  copy, the shadow section's parts); part of `make check`
#
# The benchmark itself is not part of `make check`. The harness links its own copy of the library,
# compiled from $(BENCH_LIB_DIR) with $(BENCH_OPT) into $(BUILD)/bench/; the
# library proper keeps the top-level flags. References for the equal-error
# section are cached under $(OUT)/bench/ (the first run builds them).

BENCH_OPT      ?= -O3 -march=native -g
BENCH_LIB_DIR  ?= lib
# A patched library gets a build folder of its own: build/bench-NAME/.
BENCH_DIR      := $(BUILD)/bench$(if $(filter lib,$(BENCH_LIB_DIR)),,-$(notdir $(BENCH_LIB_DIR)))
BENCH_ARGS     ?=
BENCH_BIN      := $(BENCH_DIR)/dcbench
BENCH_PYTHON   := /usr/bin/python3
# The batch section runs bench/batch_python.py with the project's environment
# and the package built in place (python/python.mk).
BENCH_PY_ARGS  := --python $(abspath $(VENV_PYTHON)) --python-path $(abspath python) \
                  --batch-script $(abspath bench/batch_python.py) \
                  --mitsuba-script $(abspath bench/mitsuba_bench.py) --mitsuba-path $(abspath hosts/mitsuba)

BENCH_LIB_SRCS := $(wildcard $(BENCH_LIB_DIR)/*.c) plugins/homogeneous/homogeneous_shader.c
BENCH_LIB_OBJS := $(patsubst %.c,$(BENCH_DIR)/obj/lib/%.o,$(notdir $(BENCH_LIB_SRCS)))
BENCH_LIB_A    := $(BENCH_DIR)/libdecoupled-bench.a
BENCH_SRCS     := $(filter-out bench/test_%.c,$(wildcard bench/*.c))
BENCH_OBJS     := $(patsubst bench/%.c,$(BENCH_DIR)/obj/%.o,$(BENCH_SRCS))
# The harness test: the same sources (less main) at the usual flags, against
# the library proper.
BENCH_TEST     := $(BUILD)/tests/test_bench_harness
BENCH_TEST_DIR := $(BUILD)/obj/bench
BENCH_TEST_OBJS := $(patsubst bench/%.c,$(BENCH_TEST_DIR)/%.o,$(filter-out bench/dcbench.c,$(BENCH_SRCS)) \
                   bench/test_harness.c)

BENCH_LIB_CFLAGS := $(CSTD) $(WARN) $(BENCH_OPT) $(LIB_FP) -DDC_BUILDING_LIB -D_XOPEN_SOURCE=700 \
                    -Iinclude -I$(BENCH_LIB_DIR) -Iplugins/homogeneous -Iplugins/common $(USER_CFLAGS)
BENCH_CFLAGS     := $(CSTD) $(WARN) $(BENCH_OPT) -D_XOPEN_SOURCE=700 -Iinclude -pthread $(USER_CFLAGS)

DEPS_PACKAGES += python3-matplotlib
CLEAN_DIRS    += $(BUILD)/bench $(BUILD)/bench-*
CHECK_TARGETS += check-bench

$(BENCH_DIR)/obj/lib/%.o: $(BENCH_LIB_DIR)/%.c
	@mkdir -p $(dir $@)
	$(CC) $(BENCH_LIB_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BENCH_DIR)/obj/lib/homogeneous_shader.o: plugins/homogeneous/homogeneous_shader.c
	@mkdir -p $(dir $@)
	$(CC) $(BENCH_LIB_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BENCH_LIB_A): $(BENCH_LIB_OBJS)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(BENCH_DIR)/obj/%.o: bench/%.c
	@mkdir -p $(dir $@)
	$(CC) $(BENCH_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BENCH_BIN): $(BENCH_OBJS) $(BENCH_LIB_A)
	$(CC) $(USER_LDFLAGS) -pthread -o $@ $(BENCH_OBJS) $(BENCH_LIB_A) $(LIB_LIBS)

# The base of the multiple-scattering comparison (bench/multiple_vs_base.py):
# dcrender and vdb.so at BENCH_BASE_COMMIT, exported from git and built with
# that commit's own Makefile into $(BUILD)/bench-base/. BENCH_BASE=no skips
# the comparison.
BENCH_BASE        ?= yes
BENCH_BASE_COMMIT := e244607
BENCH_BASE_DIR    := $(BUILD)/bench-base
BENCH_BASE_STAMP  := $(BENCH_BASE_DIR)/.built-$(BENCH_BASE_COMMIT)

$(BENCH_BASE_STAMP):
	@git rev-parse -q --verify '$(BENCH_BASE_COMMIT)^{commit}' > /dev/null || { \
	  echo "bench: commit $(BENCH_BASE_COMMIT) is not in this checkout's history (a shallow clone or an" \
	       "export): the multiple-scattering comparison builds it from git; fetch the full history" \
	       "or run 'make bench BENCH_BASE=no'" >&2; exit 1; }
	@rm -rf $(BENCH_BASE_DIR) && mkdir -p $(BENCH_BASE_DIR)/src
	@echo "bench: building dcrender and vdb.so at $(BENCH_BASE_COMMIT) into $(BENCH_BASE_DIR)"
	@git archive $(BENCH_BASE_COMMIT) | tar -x -C $(BENCH_BASE_DIR)/src
	@MAKEFLAGS= $(MAKE) -C $(BENCH_BASE_DIR)/src -j2 build/bin/dcrender build/plugins/vdb.so \
	    > $(BENCH_BASE_DIR)/build.log 2>&1 || { tail -20 $(BENCH_BASE_DIR)/build.log; \
	  echo "bench: building $(BENCH_BASE_COMMIT) failed (log: $(BENCH_BASE_DIR)/build.log)" >&2; exit 1; }
	@touch $@

.PHONY: bench
bench: $(BENCH_BIN) $(PLUGINS) $(TOOLS) $(PY_EXT) $(if $(filter yes,$(BENCH_BASE)),$(BENCH_BASE_STAMP) $(EXR_TO_NPY))
	@$(BENCH_PYTHON) -c 'import matplotlib' 2>/dev/null || { \
	  echo "bench: $(BENCH_PYTHON) cannot import matplotlib (python3-matplotlib); run 'make deps'" >&2; exit 1; }
	@test -f $(DC_DATA)/vdb/wdas_cloud_sixteenth.vdb || { \
	  echo "bench: $(DC_DATA)/vdb/wdas_cloud_sixteenth.vdb not found; set DC_DATA" >&2; exit 1; }
	$(VENV_CHECK)
	$(LLVM_CHECK)
	@mkdir -p $(OUT)/bench
	@DRJIT_LIBLLVM_PATH=$(DRJIT_LIBLLVM_PATH) $(BENCH_BIN) --data $(DC_DATA) --plugins $(BUILD)/plugins --out $(OUT)/bench \
	    --dcrender $(BUILD)/bin/dcrender $(BENCH_PY_ARGS) $(BENCH_ARGS) | tee $(OUT)/bench/stdout.txt; \
	  test $${PIPESTATUS[0]} -eq 0
	@MPLBACKEND=Agg $(BENCH_PYTHON) bench/plot.py $(OUT)/bench
ifeq ($(BENCH_BASE),yes)
	@$(BENCH_PYTHON) bench/multiple_vs_base.py --out $(OUT)/bench --data $(DC_DATA) \
	    --base-dcrender $(BENCH_BASE_DIR)/src/build/bin/dcrender --base-plugins $(BENCH_BASE_DIR)/src/build/plugins \
	    --dcrender $(BUILD)/bin/dcrender --plugins $(BUILD)/plugins --exr-to-npy $(EXR_TO_NPY) \
	  | tee -a $(OUT)/bench/stdout.txt; test $${PIPESTATUS[0]} -eq 0
endif

$(BENCH_TEST_DIR)/%.o: bench/%.c
	@mkdir -p $(dir $@)
	$(CC) $(TOOL_CFLAGS) -pthread $(DEPFLAGS) -c $< -o $@

$(BENCH_TEST): $(BENCH_TEST_OBJS) $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -pthread -o $@ $(BENCH_TEST_OBJS) $(LIB_A) $(LIB_LIBS) -lcmocka

.PHONY: check-bench
check-bench: $(BENCH_TEST)
	@tests/run-suite.sh $(RESULTS) bench-harness $<

-include $(BENCH_OBJS:.o=.d) $(BENCH_LIB_OBJS:.o=.d) $(BENCH_TEST_OBJS:.o=.d)
