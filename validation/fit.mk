# validation/fit.mk - build/bin/dcfit, extinction fits by nonlinear least
# squares (Ceres Solver), and the check that fits the library's own
# transmittance curves.
#
#   check-fit-library   sigma_t and ramp coefficients recovered from T(d) of
#                       every estimator at step rates x0.5 .. x8

DCFIT      := $(BUILD)/bin/dcfit
DCFIT_OBJ  := $(BUILD)/obj/validation/fit
DCFIT_C    := $(wildcard validation/fit/*.c)
DCFIT_CXX  := $(wildcard validation/fit/*.cpp)
DCFIT_OBJS := $(patsubst validation/fit/%.c,$(DCFIT_OBJ)/%.o,$(DCFIT_C)) \
              $(patsubst validation/fit/%.cpp,$(DCFIT_OBJ)/%.o,$(DCFIT_CXX))
DCFIT_CERES_CFLAGS := -I/usr/include/eigen3
DCFIT_CERES_LIBS   := -lceres -lglog
TOOLS += $(DCFIT)
DEPS_PACKAGES += libceres-dev libeigen3-dev libgoogle-glog-dev libjansson-dev

# Ceres has no pkg-config file: probe it once, and fail loudly without it.
DCFIT_CERES_STAMP := $(DCFIT_OBJ)/ceres.ok
$(DCFIT_CERES_STAMP):
	@mkdir -p $(dir $@)
	@if ! printf '#include <ceres/ceres.h>\nint main(){ceres::Problem p; return 0;}\n' \
	    | $(CXX) -std=c++17 $(DCFIT_CERES_CFLAGS) -x c++ - -o /dev/null $(DCFIT_CERES_LIBS) 2>/dev/null; then \
	  echo "dcfit: Ceres Solver (Debian package libceres-dev) is missing: run 'make deps'" >&2; exit 1; fi
	@pkg-config --exists jansson || { echo "dcfit: jansson (libjansson-dev) is missing: run 'make deps'" >&2; exit 1; }
	@touch $@

$(DCFIT_OBJ)/%.o: validation/fit/%.c | $(DCFIT_CERES_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(TOOL_CFLAGS) $$(pkg-config --cflags jansson) $(DEPFLAGS) -c $< -o $@

$(DCFIT_OBJ)/%.o: validation/fit/%.cpp | $(DCFIT_CERES_STAMP)
	@mkdir -p $(dir $@)
	$(CXX) $(TOOL_CXXFLAGS) $(DCFIT_CERES_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(DCFIT): $(DCFIT_OBJS) $(LIB_A)
	@mkdir -p $(dir $@)
	$(CXX) $(USER_LDFLAGS) -o $@ $(DCFIT_OBJS) $(LIB_A) $(DCFIT_CERES_LIBS) $$(pkg-config --libs jansson) $(LIB_LIBS)

.PHONY: check-fit-library
check-fit-library: $(DCFIT) $(RAMP_SO)
	@mkdir -p $(RESULTS) $(BUILD)/validation
	@$(DCFIT) library --plugins $(BUILD)/plugins --rays 64 --json $(BUILD)/validation/fit-library.json \
	    --result $(RESULTS)/fit-library.result > $(BUILD)/validation/fit-library.log 2>&1; rc=$$?; \
	grep -E 'FAIL|passed' $(BUILD)/validation/fit-library.log; \
	[ $$rc -eq 0 ] || { echo "fit-library: failed (full log: $(BUILD)/validation/fit-library.log)" >&2; \
	  [ -f $(RESULTS)/fit-library.result ] || echo "fit-library 0 1 0" > $(RESULTS)/fit-library.result; exit 1; }
CHECK_TARGETS += check-fit-library
