# hosts/mitsuba/host.mk - the Mitsuba 3 integrator (decoupled.mitsuba,
# docs/HOSTS.md "Mitsuba 3").
#
#   make check-mitsuba  (make check) its tests: our integrator against
#                       Mitsuba's volpath on the same media, z-tests per
#                       region, the homogeneous box against its closed form,
#                       spectral variants refused (-s: the z-scores are printed)
#
# Mitsuba's JIT variant (llvm_ad_rgb) needs LLVM 19 (drjit's code
# generation crashes with the system's LLVM 15): Debian's libllvm19, found
# by drjit through DRJIT_LIBLLVM_PATH.

DEPS_PACKAGES += libllvm19
DRJIT_LIBLLVM_PATH ?= $(firstword $(wildcard /usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 \
    /usr/lib/x86_64-linux-gnu/libLLVM-19.so /usr/lib/llvm-19/lib/libLLVM-19.so.1 \
    /usr/lib/llvm-19/lib/libLLVM.so.1))
LLVM_CHECK = @[ -n "$(DRJIT_LIBLLVM_PATH)" ] && [ -f "$(DRJIT_LIBLLVM_PATH)" ] || { \
    echo "$@: LLVM 19 is missing (Mitsuba's llvm_ad_rgb variant needs it): run 'make deps' (Debian's libllvm19), or set DRJIT_LIBLLVM_PATH to a libLLVM 19" >&2; \
    exit 1; }

MITSUBA_DIR     := hosts/mitsuba
MITSUBA_SCRATCH := $(BUILD)/mitsuba
# What every Mitsuba run needs: LLVM 19 for drjit, the package and the
# scenes module on the path, the shared data, the plugins.
MITSUBA_ENV = DRJIT_LIBLLVM_PATH=$(DRJIT_LIBLLVM_PATH) PYTHONPATH=$(abspath python):$(abspath $(MITSUBA_DIR)) \
    DC_DATA=$(abspath $(DC_DATA)) DC_PLUGIN_PATH=$(abspath $(BUILD)/plugins) MPLBACKEND=Agg

CHECK_TARGETS += check-mitsuba
CLEAN_DIRS    += $(MITSUBA_SCRATCH)

.PHONY: check-mitsuba
check-mitsuba: $(PY_EXT) $(PLUGINS)
	$(VENV_CHECK)
	$(LLVM_CHECK)
	@rm -rf $(MITSUBA_SCRATCH)/test && mkdir -p $(MITSUBA_SCRATCH)/test
	@$(MITSUBA_ENV) tests/run-pytest.sh $(RESULTS) mitsuba $(VENV_PYTHON) $(MITSUBA_DIR)/tests -s \
	    --basetemp=$(abspath $(MITSUBA_SCRATCH))/test/tmp
