# tools/dcinfo/tool.mk - build/bin/dcinfo, which lists a plugin's shaders and
# parameters (text, or JSON through jansson).

DCINFO      := $(BUILD)/bin/dcinfo
DCINFO_SRCS := $(wildcard tools/dcinfo/*.c)
DCINFO_OBJS := $(patsubst tools/dcinfo/%.c,$(BUILD)/obj/tools/dcinfo/%.o,$(DCINFO_SRCS))
TOOLS += $(DCINFO)
DEPS_PACKAGES += libjansson-dev pkg-config

# Resolved when a recipe runs, so `make deps` works before jansson is there.
DCINFO_JANSSON_CHECK = pkg-config --exists jansson || { echo "dcinfo: jansson not found \
(Debian package libjansson-dev); run 'make deps'" >&2; exit 1; }

$(BUILD)/obj/tools/dcinfo/%.o: tools/dcinfo/%.c
	@$(DCINFO_JANSSON_CHECK)
	@mkdir -p $(dir $@)
	$(CC) $(TOOL_CFLAGS) $$(pkg-config --cflags jansson) $(DEPFLAGS) -c $< -o $@

$(DCINFO): $(DCINFO_OBJS) $(LIB_A)
	@$(DCINFO_JANSSON_CHECK)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -o $@ $(DCINFO_OBJS) $(LIB_A) $$(pkg-config --libs jansson) $(LIB_LIBS)
