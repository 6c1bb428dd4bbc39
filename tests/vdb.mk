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

CHECK_TARGETS += check-vdb-synthetic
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
	$(CXX) -o $@ $(filter %.o,$^) $(VDB_TEST_LIBS) $(VDB_CV_LIBS)

$(VDB_TEST_DATA): $(VDB_TEST_OBJ)/test_vdb_data.o $(VDB_TEST_OBJ)/test_vdb_util.o $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) -o $@ $(filter %.o,$^) $(VDB_TEST_LIBS)

.PHONY: check-vdb-synthetic check-vdb-data check-vdb-bake check-vdb-tools
check-vdb-synthetic: $(VDB_TEST_SYNTH) $(VDB_SO)
	@rm -rf $(VDB_SCRATCH)/synthetic
	@tests/run-suite.sh $(RESULTS) vdb_synthetic $(VDB_TEST_SYNTH) $(VDB_SO) $(VDB_SCRATCH)/synthetic

check-vdb-data: $(VDB_TEST_DATA) $(VDB_SO)
	@tests/run-suite.sh $(RESULTS) vdb_data $(VDB_TEST_DATA) $(VDB_SO) $(DC_DATA)/vdb
