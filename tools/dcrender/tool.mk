# tools/dcrender/tool.mk - dcrender, the host renderer that embeds the library
# end to end: JSON scene -> OpenEXR (float RGBA) + PNG preview through
# OpenColorIO. C99, with the OpenEXR and OpenColorIO glue in C++ behind
# tools/dcrender/image_io.h.

DCRENDER      := $(BUILD)/bin/dcrender
DCRENDER_PKGS := OpenEXR OpenColorIO jansson libpng
DCRENDER_DIR  := $(BUILD)/obj/tools/dcrender
DCRENDER_OBJS := $(patsubst tools/dcrender/%.c,$(DCRENDER_DIR)/%.o,$(wildcard tools/dcrender/*.c)) \
                 $(patsubst tools/dcrender/%.cpp,$(DCRENDER_DIR)/%.o,$(wildcard tools/dcrender/*.cpp))
# The preview's default OpenColorIO config (--ocio and $OCIO override it),
# found by dcrender at ../share/decoupled/ocio/ from its own folder.
DCRENDER_OCIO_CONFIG := $(BUILD)/share/decoupled/ocio/config.ocio
SHARE_FILES += $(DCRENDER_OCIO_CONFIG)

$(DCRENDER_OCIO_CONFIG): config/ocio/config.ocio
	@mkdir -p $(dir $@)
	cp $< $@

DCRENDER_CFLAGS   := $(TOOL_CFLAGS) $(shell pkg-config --cflags jansson libpng 2>/dev/null)
DCRENDER_CXXFLAGS := $(TOOL_CXXFLAGS) $(shell pkg-config --cflags OpenEXR OpenColorIO 2>/dev/null)
DCRENDER_LIBS      = $(shell pkg-config --libs $(DCRENDER_PKGS) 2>/dev/null)

TOOLS         += $(DCRENDER)
DEPS_PACKAGES += libopenexr-dev libopencolorio-dev libjansson-dev libpng-dev

# A missing development package stops the build with the fix, not a cryptic
# compiler error.
$(DCRENDER_DIR)/.deps-ok:
	@for p in $(DCRENDER_PKGS); do pkg-config --exists $$p || { \
	  echo "dcrender: the pkg-config module '$$p' is missing; run 'make deps'" >&2; exit 1; }; done
	@mkdir -p $(dir $@) && touch $@

$(DCRENDER_DIR)/%.o: tools/dcrender/%.c | $(DCRENDER_DIR)/.deps-ok
	@mkdir -p $(dir $@)
	$(CC) $(DCRENDER_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(DCRENDER_DIR)/%.o: tools/dcrender/%.cpp | $(DCRENDER_DIR)/.deps-ok
	@mkdir -p $(dir $@)
	$(CXX) $(DCRENDER_CXXFLAGS) $(DEPFLAGS) -c $< -o $@

$(DCRENDER): $(DCRENDER_OBJS) $(LIB_A) | $(DCRENDER_OCIO_CONFIG)
	@mkdir -p $(dir $@)
	$(CXX) $(USER_LDFLAGS) -o $@ $(DCRENDER_OBJS) $(LIB_A) $(DCRENDER_LIBS) $(LIB_LIBS)

# make demo: the procedural noise cloud of scenes/demo.json over a ground
# plane, to out/demo.exr and out/demo.png; then the same kind of cloud baked
# to an OpenVDB grid by dcbake and rendered through vdb.so
# (scenes/vdb_demo.json), to out/vdb_demo.exr and out/vdb_demo.png; and the
# same cloud baked with a swirling velocity grid, rendered with the camera's
# shutter open for one unit of time (scenes/vdb_motion.json: velocity
# motion blur), to out/vdb_motion.exr and out/vdb_motion.png.
# Only what the demo runs, built in parallel (not dcfit, dcinfo, the tests).
DEMO_PROGRAMS = $(DCRENDER) $(DCBAKE) $(NOISE_SO) $(VDB_SO) $(SHARE_FILES)
.PHONY: demo
demo:
	@$(MAKE) --no-print-directory $(PARALLEL) $(DEMO_PROGRAMS)
	@mkdir -p $(OUT)
	$(DCRENDER) scenes/demo.json -o $(OUT)/demo.exr --png $(OUT)/demo.png
	$(BUILD)/bin/dcbake --plugin $(BUILD)/plugins/noise.so --shader noise --param density=70 \
	    --param albedo=0.96 --param g=0.35 --param frequency=1.3 --param octaves=5 \
	    --param coverage=0 --param falloff=0.2 --param seed=7 --resolution 160 \
	    -o $(OUT)/vdb_cloud.vdb
	$(DCRENDER) scenes/vdb_demo.json -o $(OUT)/vdb_demo.exr --png $(OUT)/vdb_demo.png
	$(BUILD)/bin/dcbake --plugin $(BUILD)/plugins/noise.so --shader noise --param density=70 \
	    --param albedo=0.96 --param g=0.35 --param frequency=1.3 --param octaves=5 \
	    --param coverage=0 --param falloff=0.2 --param seed=7 --resolution 160 \
	    --velocity swirl:0.25,0.15 -o $(OUT)/vdb_swirl.vdb
	$(DCRENDER) scenes/vdb_motion.json -o $(OUT)/vdb_motion.exr --png $(OUT)/vdb_motion.png
