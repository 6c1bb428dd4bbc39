# tests/vdb.mk: tests of the OpenVDB shader (plugins/vdb) and of dcbake.
#
#   check-vdb-synthetic  grids written by the test: exact fields, bounds,
#                        samples, majorant, emission, every error
#   check-vdb-data       the real production files under $(DC_DATA)/vdb
#                        (skipped, and said so, when the folder is missing;
#                        a failure when CI=true)
#   check-vdb-bake       dcbake a shader, render the bake through vdb.so and
#                        compare with the shader itself
#   check-vdb-tools      exported symbols, dcbake command-line errors

VDB_TEST_BIN  := $(BUILD)/tests
VDB_TEST_OBJ  := $(BUILD)/obj/tests/vdb
VDB_SCRATCH   := $(BUILD)/test-vdb
VDB_TEST_LIBS := $(LIB_A) $(LIB_LIBS) -lcmocka
VDB_CV_LIBS   := -lopenvdb $(shell pkg-config --libs Imath tbb 2>/dev/null)

VDB_TEST_SYNTH := $(VDB_TEST_BIN)/test_vdb_synthetic
VDB_TEST_DATA  := $(VDB_TEST_BIN)/test_vdb_data
VDB_TEST_BAKE  := $(VDB_TEST_BIN)/test_vdb_bake

CHECK_TARGETS += check-vdb-synthetic check-vdb-data check-vdb-bake check-vdb-tools
CLEAN_DIRS    += $(VDB_SCRATCH)

$(VDB_TEST_OBJ)/%.o: tests/%.c
	@mkdir -p $(dir $@)
	$(CC) $(TOOL_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(VDB_TEST_OBJ)/%.o: tests/%.cpp | $(VDB_DEPS_OK)
	@mkdir -p $(dir $@)
	$(CXX) $(TOOL_CXXFLAGS) $(DEPFLAGS) -c $< -o $@

$(VDB_TEST_SYNTH): $(VDB_TEST_OBJ)/test_vdb_synthetic.o $(VDB_TEST_OBJ)/test_vdb_util.o \
                   $(VDB_OBJDIR)/vdb_blackbody.o $(LIB_A)
	@mkdir -p $(dir $@)
	$(CXX) $(USER_LDFLAGS) -o $@ $(filter %.o,$^) $(VDB_TEST_LIBS) $(VDB_CV_LIBS)

$(VDB_TEST_DATA): $(VDB_TEST_OBJ)/test_vdb_data.o $(VDB_TEST_OBJ)/test_vdb_util.o $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -o $@ $(filter %.o,$^) $(VDB_TEST_LIBS)

.PHONY: check-vdb-synthetic check-vdb-data check-vdb-bake check-vdb-tools
check-vdb-synthetic: $(VDB_TEST_SYNTH) $(VDB_SO)
	@rm -rf $(VDB_SCRATCH)/synthetic && mkdir -p $(VDB_SCRATCH)/synthetic
	@tests/run-suite.sh $(RESULTS) vdb_synthetic $(VDB_TEST_SYNTH) $(VDB_SO) $(VDB_SCRATCH)/synthetic

# Without the data folder the suite's tests all skip, which run-suite.sh
# would count as "ran no test": record the skips here instead, loudly.
# With CI=true the program itself fails on a missing folder.
check-vdb-data: $(VDB_TEST_DATA) $(VDB_SO)
	@if [ -d "$(DC_DATA)/vdb" ] || [ "$${CI:-}" = true ]; then \
	    tests/run-suite.sh $(RESULTS) vdb_data $(VDB_TEST_DATA) $(VDB_SO) $(DC_DATA)/vdb; \
	else \
	    mkdir -p $(RESULTS); \
	    $(VDB_TEST_DATA) $(VDB_SO) $(DC_DATA)/vdb > $(RESULTS)/vdb_data.log 2>&1; rc=$$?; \
	    cat $(RESULTS)/vdb_data.log; \
	    n=$$(sed -n 's/^\[  SKIPPED \] \([0-9]*\) test.*/\1/p' $(RESULTS)/vdb_data.log); \
	    echo "vdb_data: SKIPPED $${n:-0} real-data tests: $(DC_DATA)/vdb not found (set DC_DATA)"; \
	    echo "vdb_data 0 $$([ $$rc -eq 0 ] && echo 0 || echo 1) $${n:-1}" > $(RESULTS)/vdb_data.result; \
	    exit $$rc; \
	fi

# dcbake inputs of check-vdb-bake; the noise values must match
# noise_params in tests/test_vdb_bake.c.
VDB_BAKE_BOX   := $(VDB_SCRATCH)/bake/box.vdb
VDB_BAKE_NOISE := $(VDB_SCRATCH)/bake/noise.vdb
VDB_NOISE_SO   := $(BUILD)/plugins/noise.so

$(VDB_TEST_BAKE): $(VDB_TEST_OBJ)/test_vdb_bake.o $(VDB_TEST_OBJ)/test_vdb_util.o $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -o $@ $(filter %.o,$^) $(VDB_TEST_LIBS)

$(VDB_BAKE_BOX): $(DCBAKE)
	@mkdir -p $(dir $@)
	$(DCBAKE) --shader homogeneous --param sigma_s=0.6 --param sigma_a=0.2 --resolution 16 \
	    --velocity swirl:0.5,0.25 -o $@

$(VDB_BAKE_NOISE): $(DCBAKE) $(VDB_NOISE_SO)
	@mkdir -p $(dir $@)
	$(DCBAKE) --plugin $(VDB_NOISE_SO) --shader noise --param octaves=4 --param seed=3 \
	    --resolution 128 -o $@

check-vdb-bake: $(VDB_TEST_BAKE) $(VDB_SO) $(VDB_NOISE_SO) $(VDB_BAKE_BOX) $(VDB_BAKE_NOISE)
	@tests/run-suite.sh $(RESULTS) vdb_bake $(VDB_TEST_BAKE) $(VDB_SO) $(VDB_NOISE_SO) \
	    $(VDB_BAKE_BOX) $(VDB_BAKE_NOISE)

check-vdb-tools: $(VDB_SO) $(DCBAKE)
	@tests/test_vdb_tools.sh $(RESULTS) $(VDB_SO) $(DCBAKE) $(VDB_SCRATCH)/tools
