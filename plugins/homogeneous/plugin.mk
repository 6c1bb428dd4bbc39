# plugins/homogeneous/plugin.mk - build/plugins/homogeneous.so.
# homogeneous_shader.c is the same source libdecoupled compiles as its
# built-in; here it is compiled again with the plugin flags and linked with
# the entry point. Linked without libdecoupled; --no-undefined proves it.

HOMOGENEOUS_SO   := $(BUILD)/plugins/homogeneous.so
HOMOGENEOUS_OBJS := $(patsubst plugins/homogeneous/%.c,$(BUILD)/obj/plugins/homogeneous/%.o,\
                      plugins/homogeneous/homogeneous_shader.c plugins/homogeneous/homogeneous_plugin.c)
PLUGINS += $(HOMOGENEOUS_SO)

$(BUILD)/obj/plugins/homogeneous/%.o: plugins/homogeneous/%.c
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(HOMOGENEOUS_SO): $(HOMOGENEOUS_OBJS)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -shared -Wl,--no-undefined -o $@ $^ -lm
