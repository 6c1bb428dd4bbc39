# tools/dcbake: sample any shader onto an OpenVDB grid, build/bin/dcbake.
# C99 except the OpenVDB writer (C++ behind a C interface).

DCBAKE      := $(BUILD)/bin/dcbake
DCBAKE_OBJ  := $(BUILD)/obj/tools/dcbake
DCBAKE_OBJS := $(DCBAKE_OBJ)/dcbake.o $(DCBAKE_OBJ)/bake_params.o $(DCBAKE_OBJ)/bake_sample.o \
               $(DCBAKE_OBJ)/bake_velocity.o $(DCBAKE_OBJ)/vdb_write.o

TOOLS         += $(DCBAKE)
DEPS_PACKAGES += libopenvdb-dev libtbb-dev libimath-dev

$(DCBAKE_OBJ)/%.o: tools/dcbake/%.c
	@mkdir -p $(dir $@)
	$(CC) $(TOOL_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(DCBAKE_OBJ)/%.o: tools/dcbake/%.cpp | $(VDB_DEPS_OK)
	@mkdir -p $(dir $@)
	$(CXX) $(TOOL_CXXFLAGS) $(DEPFLAGS) -c $< -o $@

$(DCBAKE): $(DCBAKE_OBJS) $(LIB_A)
	@mkdir -p $(dir $@)
	$(CXX) $(USER_LDFLAGS) -o $@ $(DCBAKE_OBJS) $(LIB_A) $(LIB_LIBS) -lopenvdb \
	    $(shell pkg-config --libs Imath tbb 2>/dev/null) -lpthread
