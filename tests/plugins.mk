# tests/plugins.mk - tests of the shader plugins, their loading and dcinfo.
#
#   check-plugins-load     loading by path and by name, every load error with its
#                          message (deliberately broken plugins), parameter errors,
#                          exported symbols
#   check-plugins-dcinfo   build/bin/dcinfo on real and fixture plugins, text and JSON
#   check-plugins-shaders  ramp against its closed form, noise at r and 2r, the
#                          template sphere, homogeneous plugin = built-in bit for bit
#   check-asan-plugins-*   load and shaders again against the ASan/UBSan library
#
# The broken plugins of tests/broken_plugins/ build to
# $(BUILD)/tests/broken_plugins/NAME.so; not_a_plugin.so is a text file.
# Every program takes the build directory as its argument.

PLUGIN_TESTS := plugins_load plugins_dcinfo plugins_shaders

PLUGIN_TEST_CFLAGS := $(CSTD) $(WARN) $(OPT) $(USER_CFLAGS) -D_XOPEN_SOURCE=700 -Iinclude -Itests/support -Itests
PLUGIN_TEST_LIBS   := -lcmocka $(LIB_LIBS)

PLUGIN_TEST_COMMON := $(BUILD)/obj/tests/plugins/test_plugins_util.o
PLUGIN_TEST_OBJS   := $(patsubst %,$(BUILD)/obj/tests/plugins/test_%.o,$(PLUGIN_TESTS)) $(PLUGIN_TEST_COMMON)
PLUGIN_TEST_BINS   := $(patsubst %,$(BUILD)/tests/test_%,$(PLUGIN_TESTS))
# The shader tests also check the noise primitives directly.
PLUGIN_TEST_NOISE_OBJ := $(BUILD)/obj/tests/plugins/gradient_noise.o

PLUGIN_BROKEN_SRCS := $(wildcard tests/broken_plugins/*.c)
PLUGIN_BROKEN_SOS  := $(patsubst tests/broken_plugins/%.c,$(BUILD)/tests/broken_plugins/%.so,$(PLUGIN_BROKEN_SRCS))
PLUGIN_NOT_A_PLUGIN := $(BUILD)/tests/broken_plugins/not_a_plugin.so

$(PLUGIN_TEST_OBJS): $(BUILD)/obj/tests/plugins/%.o: tests/%.c | $(CORE_CMOCKA_STAMP)
	@$(DCINFO_JANSSON_CHECK)
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_TEST_CFLAGS) -Iplugins/noise $(DEPFLAGS) -c $< -o $@

# The dcinfo test reads the tool's JSON back with jansson.
$(BUILD)/obj/tests/plugins/test_plugins_dcinfo.o: PLUGIN_TEST_CFLAGS += $$(pkg-config --cflags jansson)
$(BUILD)/tests/test_plugins_dcinfo: PLUGIN_TEST_LIBS += $$(pkg-config --libs jansson)

$(PLUGIN_TEST_NOISE_OBJ): plugins/noise/gradient_noise.c
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_TEST_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/tests/test_plugins_shaders: $(PLUGIN_TEST_NOISE_OBJ)
$(PLUGIN_TEST_BINS): $(BUILD)/tests/test_%: $(BUILD)/obj/tests/plugins/test_%.o $(PLUGIN_TEST_COMMON) $(CORE_SUPPORT_OBJS) $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(OPT) $(USER_LDFLAGS) -o $@ $< $(PLUGIN_TEST_COMMON) $(if $(findstring shaders,$*),$(PLUGIN_TEST_NOISE_OBJ)) \
	    $(CORE_SUPPORT_OBJS) $(LIB_A) $(PLUGIN_TEST_LIBS)

# Built like real plugins (plugin flags, -shared, no libdecoupled) against
# the released ABI 1.0 headers: what a 1.0 plugin does wrong, a 1.1 host
# must still refuse with the same message.
$(PLUGIN_BROKEN_SOS): $(BUILD)/tests/broken_plugins/%.so: tests/broken_plugins/%.c
	@mkdir -p $(dir $@)
	$(CC) -Itests/abi/v1_0 $(PLUGIN_CFLAGS) $(USER_LDFLAGS) $(DEPFLAGS) -shared -Wl,--no-undefined -o $@ $<

$(PLUGIN_NOT_A_PLUGIN):
	@mkdir -p $(dir $@)
	printf 'This is a text file with a .so name, not a shared object.\n' > $@

.PHONY: plugin-tests
plugin-tests: $(PLUGIN_TEST_BINS) $(PLUGIN_BROKEN_SOS) $(PLUGIN_NOT_A_PLUGIN)

PLUGIN_CHECKS := $(patsubst plugins_%,check-plugins-%,$(PLUGIN_TESTS))
.PHONY: $(PLUGIN_CHECKS)
$(PLUGIN_CHECKS): check-plugins-%: $(BUILD)/tests/test_plugins_% $(PLUGINS) $(TOOLS) \
                                   $(PLUGIN_BROKEN_SOS) $(PLUGIN_NOT_A_PLUGIN)
	@tests/run-suite.sh $(RESULTS) plugins-$* $< $(BUILD)
CHECK_TARGETS += $(PLUGIN_CHECKS)

DEPS_PACKAGES += libcmocka-dev binutils

#==== Sanitizers ===========================================================
# The in-process plugin tests again against the ASan/UBSan build of the
# library (tests/core.mk); the plugins themselves are loaded as built.

PLUGIN_ASAN_TESTS := plugins_load plugins_shaders
PLUGIN_ASAN_OBJS  := $(patsubst %,$(BUILD)/asan/obj/tests/plugins/test_%.o,$(PLUGIN_ASAN_TESTS) plugins_util) \
                     $(BUILD)/asan/obj/tests/plugins/gradient_noise.o
PLUGIN_ASAN_BINS  := $(patsubst %,$(BUILD)/asan/tests/test_%,$(PLUGIN_ASAN_TESTS))

$(BUILD)/asan/obj/tests/plugins/test_%.o: tests/test_%.c | $(CORE_CMOCKA_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_TEST_CFLAGS) -Iplugins/noise $(CORE_ASAN_FLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/asan/obj/tests/plugins/gradient_noise.o: plugins/noise/gradient_noise.c
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_TEST_CFLAGS) $(CORE_ASAN_FLAGS) $(DEPFLAGS) -c $< -o $@

$(PLUGIN_ASAN_BINS): $(BUILD)/asan/tests/test_%: $(PLUGIN_ASAN_OBJS) $(CORE_ASAN_SUPPORT_OBJS) $(CORE_ASAN_LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_ASAN_FLAGS) -o $@ $(BUILD)/asan/obj/tests/plugins/test_$*.o \
	    $(BUILD)/asan/obj/tests/plugins/test_plugins_util.o \
	    $(if $(findstring shaders,$*),$(BUILD)/asan/obj/tests/plugins/gradient_noise.o) \
	    $(CORE_ASAN_SUPPORT_OBJS) $(CORE_ASAN_LIB_A) $(PLUGIN_TEST_LIBS)

PLUGIN_ASAN_CHECKS := $(patsubst plugins_%,check-asan-plugins-%,$(PLUGIN_ASAN_TESTS))
.PHONY: $(PLUGIN_ASAN_CHECKS)
$(PLUGIN_ASAN_CHECKS): check-asan-plugins-%: $(BUILD)/asan/tests/test_plugins_% $(PLUGINS) \
                                             $(PLUGIN_BROKEN_SOS) $(PLUGIN_NOT_A_PLUGIN)
	@$(CORE_ASAN_ENV) tests/run-suite.sh $(RESULTS) asan-plugins-$* $< $(BUILD)
CHECK_TARGETS += $(PLUGIN_ASAN_CHECKS)
