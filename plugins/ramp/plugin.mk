# plugins/ramp/plugin.mk - build/plugins/ramp.so, the analytic linear-density
# shader. Linked without libdecoupled; --no-undefined proves it.

RAMP_SO   := $(BUILD)/plugins/ramp.so
RAMP_OBJS := $(BUILD)/obj/plugins/ramp/ramp.o
PLUGINS += $(RAMP_SO)

$(BUILD)/obj/plugins/ramp/%.o: plugins/ramp/%.c
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(RAMP_SO): $(RAMP_OBJS)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -shared -Wl,--no-undefined -o $@ $^ -lm
