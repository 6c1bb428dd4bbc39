# plugins/noise/plugin.mk - build/plugins/noise.so, the procedural fBm cloud.
# Linked without libdecoupled; --no-undefined proves it.

NOISE_SO   := $(BUILD)/plugins/noise.so
NOISE_SRCS := plugins/noise/gradient_noise.c plugins/noise/noise_shader.c
NOISE_OBJS := $(patsubst plugins/noise/%.c,$(BUILD)/obj/plugins/noise/%.o,$(NOISE_SRCS))
PLUGINS += $(NOISE_SO)

$(BUILD)/obj/plugins/noise/%.o: plugins/noise/%.c
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(NOISE_SO): $(NOISE_OBJS)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -shared -Wl,--no-undefined -o $@ $^ -lm
