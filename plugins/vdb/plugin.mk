# plugins/vdb: the OpenVDB volume shader, build/plugins/vdb.so.
# C++17 inside (OpenVDB is C++), the C plugin ABI outside; only
# dc_plugin_entry is exported (vdb.map).

VDB_SO      := $(BUILD)/plugins/vdb.so
VDB_OBJDIR  := $(BUILD)/obj/plugins/vdb
VDB_OBJS    := $(VDB_OBJDIR)/vdb_plugin.o $(VDB_OBJDIR)/vdb_volume.o $(VDB_OBJDIR)/vdb_file.o \
               $(VDB_OBJDIR)/vdb_blackbody.o
VDB_LIBS    := -lopenvdb $(shell pkg-config --libs Imath tbb 2>/dev/null) -lm
# Stamp: OpenVDB headers are present (checked when building, so that
# `make deps` itself never needs them).
VDB_DEPS_OK := $(BUILD)/obj/openvdb-present.stamp

PLUGINS       += $(VDB_SO)
DEPS_PACKAGES += libopenvdb-dev libtbb-dev libimath-dev

$(VDB_DEPS_OK):
	@mkdir -p $(dir $@)
	@echo '#include <openvdb/openvdb.h>' | $(CXX) -std=c++17 -x c++ -fsyntax-only - 2>/dev/null || \
	  { echo "error: OpenVDB headers not found (libopenvdb-dev): run 'make deps'" >&2; exit 1; }
	@touch $@

$(VDB_OBJDIR)/%.o: plugins/vdb/%.cpp | $(VDB_DEPS_OK)
	@mkdir -p $(dir $@)
	$(CXX) $(PLUGIN_CXXFLAGS) $(DEPFLAGS) -c $< -o $@

$(VDB_OBJDIR)/%.o: plugins/vdb/%.c
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(VDB_SO): $(VDB_OBJS) plugins/vdb/vdb.map
	@mkdir -p $(dir $@)
	$(CXX) $(USER_LDFLAGS) -shared -Wl,--version-script=plugins/vdb/vdb.map -Wl,--no-undefined -o $@ \
	    $(VDB_OBJS) $(VDB_LIBS)
