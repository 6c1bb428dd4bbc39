# plugins/template/plugin.mk - build/plugins/template.so, the plugin a new
# author copies. For plugins/NAME: replace "template"/"TEMPLATE" with NAME.
# Plugins are linked -shared without libdecoupled; --no-undefined turns any
# accidental use of a library function into a link error.

TEMPLATE_SO   := $(BUILD)/plugins/template.so
TEMPLATE_OBJS := $(BUILD)/obj/plugins/template/template_plugin.o
PLUGINS += $(TEMPLATE_SO)

$(BUILD)/obj/plugins/template/%.o: plugins/template/%.c
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(TEMPLATE_SO): $(TEMPLATE_OBJS)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -shared -Wl,--no-undefined -o $@ $^ -lm
