# tests/render.mk - end-to-end tests of dcrender.
#
#   check-render         tests/test_render.c (cmocka): scenes with closed-form
#                        answers rendered by build/bin/dcrender, the EXR read
#                        back with the OpenEXR core library
#   check-render-errors  tests/test_render_errors.sh: bad input gives its
#                        message, a non-zero exit and no output file

RENDER_TEST     := $(BUILD)/tests/test_render
RENDER_TEST_TMP := $(BUILD)/test-render
# openexr.h uses C11 anonymous unions: include it as a system header, so the
# test itself stays C99 -pedantic.
RENDER_TEST_CFLAGS := $(CSTD) $(WARN) $(OPT) $(USER_CFLAGS) -D_POSIX_C_SOURCE=200809L \
                      $(patsubst -I%,-isystem %,$(shell pkg-config --cflags OpenEXR libpng 2>/dev/null))
RENDER_TEST_LIBS    = -lcmocka $(shell pkg-config --libs OpenEXR libpng 2>/dev/null) -lm

$(BUILD)/obj/tests/test_render.o: tests/test_render.c | $(DCRENDER_DIR)/.deps-ok
	@mkdir -p $(dir $@)
	$(CC) $(RENDER_TEST_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(RENDER_TEST): $(BUILD)/obj/tests/test_render.o
	@mkdir -p $(dir $@)
	$(CXX) $(USER_LDFLAGS) -o $@ $< $(RENDER_TEST_LIBS)

.PHONY: check-render check-render-errors
check-render: $(RENDER_TEST) $(DCRENDER)
	@rm -rf $(RENDER_TEST_TMP)/e2e && mkdir -p $(RENDER_TEST_TMP)/e2e
	@tests/run-suite.sh $(RESULTS) render $(RENDER_TEST) $(DCRENDER) $(RENDER_TEST_TMP)/e2e \
	    config/ocio/config.ocio

check-render-errors: $(DCRENDER) $(BUILD)/plugins/noise.so
	@rm -rf $(RENDER_TEST_TMP)/errors
	@tests/test_render_errors.sh $(RESULTS) $(DCRENDER) $(RENDER_TEST_TMP)/errors $(BUILD)/plugins

CHECK_TARGETS += check-render check-render-errors
CLEAN_DIRS    += $(RENDER_TEST_TMP)
