# validation/validation.mk - the validation suite: POV-Ray media references,
# extinction fits of POV-Ray and dcrender renders, bias of decoupled
# marching against the unbiased reference estimator.
#
#   make validate           everything at full size into out/validation/, then
#                           out/validation/report.md with tables and plots
#   check-validation-povray the POV-Ray comparison cases at 32 x 32
#   check-validation-povfit sigma_t fitted to POV-Ray and dcrender staircase renders
#   check-validation-bias   decoupled vs reference on the noise and WDAS clouds
#
# The scripts run with Debian's interpreter and modules (numpy, scipy,
# matplotlib, png); another python first in PATH is not used.

VALIDATION_PY   := /usr/bin/python3
VALIDATION_ENV  := PYTHONPATH=validation
VALIDATION_OUT  := $(OUT)/validation
VALIDATION_TMP  := $(BUILD)/validation
EXR_TO_NPY      := $(VALIDATION_TMP)/exr_to_npy
VALIDATION_TOOLS = --dcrender $(DCRENDER) --exr-to-npy $(EXR_TO_NPY) --plugins $(BUILD)/plugins

DEPS_PACKAGES += povray python3 python3-numpy python3-scipy python3-matplotlib python3-png libopenexr-dev

# Fail loudly, naming the fix, when a dependency is missing.
VALIDATION_DEPS_OK = \
	command -v povray > /dev/null || { echo "validation: POV-Ray is missing (Debian package povray): run 'make deps'" >&2; exit 1; }; \
	$(VALIDATION_PY) -c 'import numpy, scipy, matplotlib, png' 2> /dev/null || { \
	  echo "validation: $(VALIDATION_PY) lacks numpy, scipy, matplotlib or png (python3-numpy python3-scipy python3-matplotlib python3-png): run 'make deps'" >&2; exit 1; }

$(EXR_TO_NPY): validation/images/exr_to_npy.cpp
	@pkg-config --exists OpenEXR || { echo "exr_to_npy: OpenEXR (libopenexr-dev) is missing: run 'make deps'" >&2; exit 1; }
	@mkdir -p $(dir $@)
	$(CXX) $(TOOL_CXXFLAGS) $$(pkg-config --cflags OpenEXR) $(USER_LDFLAGS) -o $@ $< $$(pkg-config --libs OpenEXR)

VALIDATION_BINS := $(EXR_TO_NPY) $(DCRENDER) $(DCFIT) $(PLUGINS)

# A suite that crashed before writing its result line still counts as failed.
define validation_run
	@mkdir -p $(RESULTS) $(VALIDATION_TMP)
	@rm -f $(RESULTS)/$(1).result
	@if ! ( $(VALIDATION_DEPS_OK) ); then echo "$(1) 0 1 0" > $(RESULTS)/$(1).result; exit 1; fi; \
	$(VALIDATION_ENV) $(VALIDATION_PY) -m $(2) --result $(RESULTS)/$(1).result $(3); rc=$$?; \
	[ -f $(RESULTS)/$(1).result ] || echo "$(1) 0 1 0" > $(RESULTS)/$(1).result; exit $$rc
endef

.PHONY: check-validation-povray
check-validation-povray: $(VALIDATION_BINS)
	$(call validation_run,validation-povray,dcval.povray_compare,--size 32 --out $(VALIDATION_TMP)/povray $(VALIDATION_TOOLS))
CHECK_TARGETS += check-validation-povray


.PHONY: check-validation-povfit
check-validation-povfit: $(VALIDATION_BINS)
	$(call validation_run,validation-povfit,dcval.povray_fit,--size 32 --out $(VALIDATION_TMP)/povfit --dcfit $(DCFIT) $(VALIDATION_TOOLS))
CHECK_TARGETS += check-validation-povfit


.PHONY: check-validation-bias
check-validation-bias: $(VALIDATION_BINS)
	$(call validation_run,validation-bias,dcval.bias,--size 16 --spp 8 --spp-reference 1024 --out $(VALIDATION_TMP)/bias --data $(DC_DATA) $(VALIDATION_TOOLS))
CHECK_TARGETS += check-validation-bias

#==== make validate ========================================================
# The same suites at full size, then the report. Expensive reference renders
# are cached by content under $(VALIDATION_OUT)/cache; every result line
# still goes to $(VALIDATION_OUT)/results so a failure is visible.

VALIDATION_RESULTS := $(VALIDATION_OUT)/results

.PHONY: validate
validate: $(VALIDATION_BINS)
	@rm -rf $(VALIDATION_RESULTS); mkdir -p $(VALIDATION_RESULTS) $(VALIDATION_OUT)
	@$(VALIDATION_DEPS_OK)
	@rc=0; \
	$(DCFIT) library --plugins $(BUILD)/plugins --rays 256 --json $(VALIDATION_OUT)/fit-library.json \
	    --result $(VALIDATION_RESULTS)/fit-library.result > $(VALIDATION_OUT)/fit-library.log 2>&1 || rc=1; \
	grep -E 'FAIL|passed' $(VALIDATION_OUT)/fit-library.log; \
	$(VALIDATION_ENV) $(VALIDATION_PY) -m dcval.povray_fit --size 64 --out $(VALIDATION_OUT)/povfit --dcfit $(DCFIT) \
	    $(VALIDATION_TOOLS) --result $(VALIDATION_RESULTS)/validation-povfit.result || rc=1; \
	$(VALIDATION_ENV) $(VALIDATION_PY) -m dcval.povray_compare --size 64 --quality 4 --out $(VALIDATION_OUT)/povray \
	    $(VALIDATION_TOOLS) --result $(VALIDATION_RESULTS)/validation-povray.result || rc=1; \
	$(VALIDATION_ENV) $(VALIDATION_PY) -m dcval.bias --size 32 --spp 16 --spp-reference 8192 --out $(VALIDATION_OUT)/bias \
	    --cache $(VALIDATION_OUT)/cache --data $(DC_DATA) $(VALIDATION_TOOLS) \
	    --result $(VALIDATION_RESULTS)/validation-bias.result || rc=1; \
	$(VALIDATION_ENV) $(VALIDATION_PY) -m dcval.report --out $(VALIDATION_OUT) || rc=1; \
	tests/summarize.sh $(VALIDATION_RESULTS) && [ $$rc -eq 0 ]; rc=$$?; \
	echo "validate: report in $(VALIDATION_OUT)/report.md"; exit $$rc

CLEAN_DIRS += $(VALIDATION_OUT)
