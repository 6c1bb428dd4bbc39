# tests/core.mk - unit and end-to-end tests of the core library.
#
#   check-core-NAME       tests/test_NAME.c (cmocka), linked with the static library
#   check-asan-NAME       the same program built with the library under ASan/UBSan
#   check-api-coverage    tests/test_api_preconditions.c calls every DC_API function of the header
#                         (its object is not built until it does)
#   check-headers-cxx     both public headers compile (and link) as C++11, -pedantic
#   check-exports         libdecoupled.so exports exactly the DC_API functions of the header
#   check-lib-layering    no cycle in the call graph between the files of lib/ (nm on the objects)
#   check-readme-example  README's embedding example compiles against the static library and runs
#   check-install         `make install` into a staging root, then a program built with pkg-config
#
# Every target writes build/test-results/<suite>.result for tests/summarize.sh.

CORE_TESTS := abi_layout api_preconditions convergence determinism errors estimators free_flight homogeneous host internals light_set lights motion overlap paths phase sampling spans volume_path batch transmittance_urm lod

CORE_TEST_CFLAGS := $(CSTD) $(WARN) $(OPT) $(USER_CFLAGS) -D_POSIX_C_SOURCE=200809L -Iinclude -Itests/support
CORE_TEST_LIBS   := -lcmocka -lpthread $(LIB_LIBS)
CORE_SUPPORT_SRCS := tests/support/quadrature.c tests/support/test_shaders.c \
                     tests/support/test_support.c

CORE_SUPPORT_OBJS := $(patsubst tests/%.c,$(BUILD)/obj/tests/%.o,$(CORE_SUPPORT_SRCS))
CORE_TEST_OBJS    := $(patsubst %,$(BUILD)/obj/tests/test_%.o,$(CORE_TESTS))
CORE_TEST_BINS    := $(patsubst %,$(BUILD)/tests/test_%,$(CORE_TESTS))

# Missing cmocka must fail loudly, never skip.
CORE_CMOCKA_STAMP := $(BUILD)/obj/tests/cmocka.ok
$(CORE_CMOCKA_STAMP):
	@mkdir -p $(dir $@)
	@if ! printf '#include <stdarg.h>\n#include <stddef.h>\n#include <setjmp.h>\n#include <cmocka.h>\nint main(void){return 0;}\n' \
	    | $(CC) -x c - -o /dev/null -lcmocka 2>/dev/null; then \
	  echo "tests: cmocka (libcmocka-dev) is missing: run 'make deps'" >&2; exit 1; fi
	@touch $@

$(CORE_SUPPORT_OBJS) $(CORE_TEST_OBJS): $(BUILD)/obj/tests/%.o: tests/%.c | $(CORE_CMOCKA_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_TEST_CFLAGS) $(DEPFLAGS) -c $< -o $@

# The internals test reaches the library's private header; so does the
# unbiased ray-marching test, for the estimator's inline arithmetic.
$(BUILD)/obj/tests/test_internals.o $(BUILD)/asan/obj/tests/test_internals.o: CORE_TEST_CFLAGS += -Ilib
$(BUILD)/obj/tests/test_transmittance_urm.o $(BUILD)/asan/obj/tests/test_transmittance_urm.o: CORE_TEST_CFLAGS += -Ilib

# The layout test pins offsets with _Static_assert, which C99 lacks: it is
# built as C11 (the headers are meant for both).
$(BUILD)/obj/tests/test_abi_layout.o: CORE_TEST_CFLAGS := $(subst -std=c99,-std=c11,$(CORE_TEST_CFLAGS))

# The precondition walk has a case for every DC_API function of the header:
# a new entry point without one fails the build of that test.
CORE_API_COVERAGE := $(BUILD)/obj/tests/api_coverage.ok
$(CORE_API_COVERAGE): tests/check_api_coverage.sh tests/api_functions.sh include/decoupled.h tests/test_api_preconditions.c
	@mkdir -p $(dir $@)
	@CC="$(CC)" tests/check_api_coverage.sh include/decoupled.h tests/test_api_preconditions.c
	@touch $@
$(BUILD)/obj/tests/test_api_preconditions.o $(BUILD)/asan/obj/tests/test_api_preconditions.o: $(CORE_API_COVERAGE)

.PHONY: check-api-coverage
check-api-coverage:
	@mkdir -p $(RESULTS); \
	if CC="$(CC)" tests/check_api_coverage.sh include/decoupled.h tests/test_api_preconditions.c; then \
	  echo "api-coverage 1 0 0" > $(RESULTS)/api-coverage.result; \
	else echo "api-coverage 0 1 0" > $(RESULTS)/api-coverage.result; exit 1; fi
CHECK_TARGETS += check-api-coverage

$(CORE_TEST_BINS): $(BUILD)/tests/test_%: $(BUILD)/obj/tests/test_%.o $(CORE_SUPPORT_OBJS) $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(OPT) $(USER_LDFLAGS) -o $@ $< $(CORE_SUPPORT_OBJS) $(LIB_A) $(CORE_TEST_LIBS)

.PHONY: core-tests
core-tests: $(CORE_TEST_BINS)

CORE_CHECKS := $(patsubst %,check-core-%,$(CORE_TESTS))
.PHONY: $(CORE_CHECKS)
$(CORE_CHECKS): check-core-%: $(BUILD)/tests/test_%
	@tests/run-suite.sh $(RESULTS) core-$* $<
CHECK_TARGETS += $(CORE_CHECKS)

# The host-contract test loads a plugin whose constructor leaves a mark.
CORE_EVIL_SO := $(BUILD)/tests/support/evil_plugin.so
$(CORE_EVIL_SO): tests/support/evil_plugin.c include/decoupled_shader.h
	@mkdir -p $(dir $@)
	$(CC) $(PLUGIN_CFLAGS) $(USER_LDFLAGS) -shared -Wl,--no-undefined -o $@ $<
CORE_CONTRACT_BIN := $(BUILD)/tests/test_contract
$(CORE_CONTRACT_BIN): $(BUILD)/obj/tests/test_contract.o $(CORE_SUPPORT_OBJS) $(LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(OPT) $(USER_LDFLAGS) -o $@ $< $(CORE_SUPPORT_OBJS) $(LIB_A) $(CORE_TEST_LIBS)
$(BUILD)/obj/tests/test_contract.o: tests/test_contract.c | $(CORE_CMOCKA_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_TEST_CFLAGS) $(DEPFLAGS) -c $< -o $@
.PHONY: check-core-contract
check-core-contract: $(CORE_CONTRACT_BIN) $(CORE_EVIL_SO)
	@tests/run-suite.sh $(RESULTS) core-contract $< $(CORE_EVIL_SO)
CHECK_TARGETS += check-core-contract

#==== Sanitizers ===========================================================
# The library and the same test programs again, with ASan and UBSan, into
# $(BUILD)/asan/. Any report aborts the program and so fails its suite.

CORE_ASAN_FLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -O1 -g
CORE_ASAN_ENV   := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
                   UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
CORE_ASAN_LIB_OBJS := $(patsubst %.c,$(BUILD)/asan/obj/%.o,$(LIB_SRCS))
CORE_ASAN_LIB_A    := $(BUILD)/asan/lib/libdecoupled.a
CORE_ASAN_SUPPORT_OBJS := $(patsubst tests/%.c,$(BUILD)/asan/obj/tests/%.o,$(CORE_SUPPORT_SRCS))
CORE_ASAN_TEST_OBJS := $(patsubst %,$(BUILD)/asan/obj/tests/test_%.o,$(CORE_TESTS))
CORE_ASAN_TEST_BINS := $(patsubst %,$(BUILD)/asan/tests/test_%,$(CORE_TESTS))

$(CORE_ASAN_LIB_OBJS): $(BUILD)/asan/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(LIB_CFLAGS) $(CORE_ASAN_FLAGS) $(DEPFLAGS) -c $< -o $@

$(CORE_ASAN_LIB_A): $(CORE_ASAN_LIB_OBJS)
	@mkdir -p $(dir $@)
	$(call dc_static_lib,$@,$(BUILD)/asan/obj/decoupled.o,$^)

$(CORE_ASAN_SUPPORT_OBJS) $(CORE_ASAN_TEST_OBJS): $(BUILD)/asan/obj/tests/%.o: tests/%.c | $(CORE_CMOCKA_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_TEST_CFLAGS) $(CORE_ASAN_FLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/asan/obj/tests/test_abi_layout.o: CORE_TEST_CFLAGS := $(subst -std=c99,-std=c11,$(CORE_TEST_CFLAGS))

$(CORE_ASAN_TEST_BINS): $(BUILD)/asan/tests/test_%: $(BUILD)/asan/obj/tests/test_%.o $(CORE_ASAN_SUPPORT_OBJS) $(CORE_ASAN_LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_ASAN_FLAGS) -o $@ $< $(CORE_ASAN_SUPPORT_OBJS) $(CORE_ASAN_LIB_A) $(CORE_TEST_LIBS)

CORE_ASAN_CHECKS := $(patsubst %,check-asan-%,$(CORE_TESTS))
.PHONY: $(CORE_ASAN_CHECKS) check-asan
$(CORE_ASAN_CHECKS): check-asan-%: $(BUILD)/asan/tests/test_%
	@$(CORE_ASAN_ENV) tests/run-suite.sh $(RESULTS) asan-$* $<
check-asan: $(CORE_ASAN_CHECKS)
CHECK_TARGETS += $(CORE_ASAN_CHECKS)

#==== Headers as C++ =======================================================

CORE_CXX_CHECK_BIN := $(BUILD)/tests/test_headers_cxx
$(CORE_CXX_CHECK_BIN): tests/test_headers_cxx.cpp include/decoupled.h include/decoupled_shader.h $(LIB_A)
	@mkdir -p $(dir $@)
	$(CXX) -std=c++11 -Wall -Wextra -Werror -pedantic -Iinclude -o $@ $< $(LIB_A) $(LIB_LIBS)

.PHONY: check-headers-cxx
check-headers-cxx:
	@mkdir -p $(RESULTS); rm -f $(CORE_CXX_CHECK_BIN)
	@if $(MAKE) --no-print-directory $(CORE_CXX_CHECK_BIN) && $(CORE_CXX_CHECK_BIN); then \
	  echo "headers-cxx 1 0 0" > $(RESULTS)/headers-cxx.result; \
	else echo "headers-cxx: the public headers do not compile or link as C++11" >&2; \
	  echo "headers-cxx 0 1 0" > $(RESULTS)/headers-cxx.result; exit 1; fi
CHECK_TARGETS += check-headers-cxx

#==== Deprecations =========================================================
# A host using deprecated entry points builds cleanly by default; with
# DC_WARN_DEPRECATED the compiler names each and its replacement.

.PHONY: check-deprecated
check-deprecated:
	@mkdir -p $(RESULTS) $(BUILD)/tests; ok=1; \
	if ! $(CC) $(CSTD) $(WARN) -Iinclude -fsyntax-only tests/support/uses_deprecated.c; then \
	  echo "deprecated: a host of deprecated calls does not build without DC_WARN_DEPRECATED" >&2; ok=0; fi; \
	log=$(BUILD)/tests/deprecated.log; \
	if $(CC) $(CSTD) $(WARN) -DDC_WARN_DEPRECATED -Iinclude -fsyntax-only tests/support/uses_deprecated.c 2> $$log; then \
	  echo "deprecated: DC_WARN_DEPRECATED gave no warning" >&2; ok=0; \
	else for want in dc_phase_hg dc_phase_hg_sample 'light_sample or lights' 'dc_phase_init(DC_PHASE_HG) and dc_phase_sample'; do \
	  grep -q "$$want" $$log || { echo "deprecated: no warning naming '$$want'" >&2; ok=0; }; done; fi; \
	if [ $$ok -eq 1 ]; then echo "deprecated: deprecated calls build, and warn with their replacement under DC_WARN_DEPRECATED"; \
	  echo "deprecated 1 0 0" > $(RESULTS)/deprecated.result; \
	else echo "deprecated 0 1 0" > $(RESULTS)/deprecated.result; exit 1; fi
CHECK_TARGETS += check-deprecated

#==== Exported symbols =====================================================
# Every DC_API function of the header is exported, and nothing else: from
# the shared library (dynamic symbols) and from the static one (global
# symbols a static link can resolve against).

.PHONY: check-exports check-exports-static
check-exports: check-exports-static
check-exports-static: $(LIB_A)
	@$(MAKE) --no-print-directory check-exports-one EXPORTS_NAME=exports-static \
	  EXPORTS_LIST="nm -g --defined-only $(LIB_A)" EXPORTS_FILE=$(LIB_A)

check-exports: $(LIB_SO)
	@$(MAKE) --no-print-directory check-exports-one EXPORTS_NAME=exports \
	  EXPORTS_LIST="nm -D --defined-only $(LIB_SO)" EXPORTS_FILE=$(LIB_SO)

.PHONY: check-exports-one
check-exports-one:
	@mkdir -p $(RESULTS); fail=0; \
	exported=$$($(EXPORTS_LIST) | awk 'NF >= 3 { print $$3 }' | sort -u); \
	if [ -z "$$exported" ]; then echo "$(EXPORTS_NAME): nm found no symbols in $(EXPORTS_FILE)" >&2; fail=1; fi; \
	stray=$$(printf '%s\n' $$exported | grep -v '^dc_'); \
	if [ -n "$$stray" ]; then echo "$(EXPORTS_NAME): $(EXPORTS_FILE) exports non-dc_ symbols:" $$stray >&2; fail=1; fi; \
	declared=$$(tests/api_functions.sh include/decoupled.h); \
	missing=$$(comm -23 <(printf '%s\n' $$declared) <(printf '%s\n' $$exported)); \
	if [ -n "$$missing" ]; then echo "$(EXPORTS_NAME): declared in decoupled.h but not exported:" $$missing >&2; fail=1; fi; \
	extra=$$(comm -13 <(printf '%s\n' $$declared) <(printf '%s\n' $$exported)); \
	if [ -n "$$extra" ]; then echo "$(EXPORTS_NAME): exported but not declared in decoupled.h:" $$extra >&2; fail=1; fi; \
	echo "$(EXPORTS_NAME): $$(printf '%s\n' $$exported | wc -l) symbols exported, $$(printf '%s\n' $$declared | wc -l) declared"; \
	if [ $$fail -eq 0 ]; then echo "$(EXPORTS_NAME) 1 0 0" > $(RESULTS)/$(EXPORTS_NAME).result; \
	else echo "$(EXPORTS_NAME) 0 1 0" > $(RESULTS)/$(EXPORTS_NAME).result; exit 1; fi
CHECK_TARGETS += check-exports

#==== Layering of lib/ =====================================================
# No file of lib/ calls into a file that calls back into it, directly or
# through others (docs/DESIGN.md, "Layers"): tests/check_lib_layering.sh
# reads the objects' defined and undefined symbols and names any cycle.

CORE_LAYERING_OBJS := $(filter $(BUILD)/obj/libdecoupled/lib/%,$(LIB_OBJS))

.PHONY: check-lib-layering
check-lib-layering: $(CORE_LAYERING_OBJS)
	@tests/check_lib_layering.sh $(RESULTS) $(CORE_LAYERING_OBJS)
CHECK_TARGETS += check-lib-layering

#==== README embedding example =============================================
# The one ```c block directly after the line <!-- embedding-example -->.

CORE_README_SRC := $(BUILD)/tests/readme_example.c
CORE_README_BIN := $(BUILD)/tests/readme_example

.PHONY: check-readme-example
check-readme-example: $(LIB_A)
	@mkdir -p $(RESULTS) $(dir $(CORE_README_SRC)); rm -f $(CORE_README_SRC) $(CORE_README_BIN); \
	ok=0; \
	if [ ! -f README.md ]; then echo "readme-example: README.md does not exist" >&2; \
	elif ! awk -f tests/support/extract_example.awk README.md > $(CORE_README_SRC); then \
	  echo "readme-example: README.md needs exactly one \`\`\`c block directly after <!-- embedding-example -->" >&2; \
	elif ! $(CC) $(CSTD) $(WARN) -D_POSIX_C_SOURCE=200809L -Iinclude -o $(CORE_README_BIN) $(CORE_README_SRC) $(LIB_A) $(LIB_LIBS); then \
	  echo "readme-example: the example from README.md does not compile ($(CORE_README_SRC))" >&2; \
	elif ! $(CORE_README_BIN); then echo "readme-example: the example from README.md exited with status $$?" >&2; \
	else ok=1; echo "readme-example: README.md example compiled and exited 0"; fi; \
	if [ $$ok -eq 1 ]; then echo "readme-example 1 0 0" > $(RESULTS)/readme-example.result; \
	else echo "readme-example 0 1 0" > $(RESULTS)/readme-example.result; exit 1; fi
CHECK_TARGETS += check-readme-example

#==== docs/HOSTS.md example ================================================
# The one ```c block directly after <!-- hosts-example -->: a host with
# surfaces, checked against a closed form and the unbiased estimator.

CORE_HOSTS_SRC := $(BUILD)/tests/hosts_example.c
CORE_HOSTS_BIN := $(BUILD)/tests/hosts_example

.PHONY: check-hosts-example
check-hosts-example: $(LIB_A)
	@mkdir -p $(RESULTS) $(dir $(CORE_HOSTS_SRC)); rm -f $(CORE_HOSTS_SRC) $(CORE_HOSTS_BIN); \
	ok=0; \
	if ! awk -v marker=hosts-example -f tests/support/extract_example.awk docs/HOSTS.md > $(CORE_HOSTS_SRC); then \
	  echo "hosts-example: docs/HOSTS.md needs exactly one \`\`\`c block directly after <!-- hosts-example -->" >&2; \
	elif ! $(CC) $(CSTD) $(WARN) -D_POSIX_C_SOURCE=200809L -Iinclude -o $(CORE_HOSTS_BIN) $(CORE_HOSTS_SRC) $(LIB_A) $(LIB_LIBS); then \
	  echo "hosts-example: the example from docs/HOSTS.md does not compile ($(CORE_HOSTS_SRC))" >&2; \
	elif ! $(CORE_HOSTS_BIN); then echo "hosts-example: the example from docs/HOSTS.md failed its checks (status $$?)" >&2; \
	else ok=1; echo "hosts-example: docs/HOSTS.md example compiled and its checks hold"; fi; \
	if [ $$ok -eq 1 ]; then echo "hosts-example 1 0 0" > $(RESULTS)/hosts-example.result; \
	else echo "hosts-example 0 1 0" > $(RESULTS)/hosts-example.result; exit 1; fi
CHECK_TARGETS += check-hosts-example

#==== Install ==============================================================
# Install into a staging root (the .pc goes to its own file so build/ keeps
# the one made for the default PREFIX), then build tests/test_installed.c
# from the staged headers and .pc and run it against the staged .so.

CORE_INSTALL_PC := $(BUILD)/tests/install/decoupled.pc

.PHONY: check-install
check-install: lib
	@mkdir -p $(RESULTS) $(BUILD)/tests/install; \
	stage=$$(mktemp -d); trap 'rm -rf "$$stage"' EXIT; ok=0; \
	if ! $(MAKE) --no-print-directory install DESTDIR=$$stage PREFIX=/usr LIB_PC=$(CORE_INSTALL_PC) > $(BUILD)/tests/install/install.log 2>&1; then \
	  cat $(BUILD)/tests/install/install.log >&2; echo "install: make install failed" >&2; \
	elif ! flags=$$(PKG_CONFIG_PATH=$$stage/usr/lib/pkgconfig PKG_CONFIG_LIBDIR=$$stage/usr/lib/pkgconfig \
	               PKG_CONFIG_SYSROOT_DIR=$$stage pkg-config --cflags --libs decoupled); then \
	  echo "install: pkg-config does not find the staged decoupled.pc" >&2; \
	elif [ "$$(PKG_CONFIG_LIBDIR=$$stage/usr/lib/pkgconfig pkg-config --modversion decoupled)" != "$(VERSION)" ]; then \
	  echo "install: the staged decoupled.pc does not carry version $(VERSION)" >&2; \
	elif ! $(CC) $(CSTD) $(WARN) -o $(BUILD)/tests/install/test_installed tests/test_installed.c $$flags -lm; then \
	  echo "install: tests/test_installed.c does not build with: $$flags" >&2; \
	elif ! LD_LIBRARY_PATH=$$stage/usr/lib $(BUILD)/tests/install/test_installed $$stage/usr/lib; then \
	  echo "install: the program built against the staged install failed" >&2; \
	else ok=1; echo "install: built with '$$flags' and ran against $$stage/usr/lib"; fi; \
	if [ $$ok -eq 1 ]; then echo "install 1 0 0" > $(RESULTS)/install.result; \
	else echo "install 0 1 0" > $(RESULTS)/install.result; exit 1; fi
CHECK_TARGETS += check-install

DEPS_PACKAGES += libcmocka-dev pkg-config binutils g++

# The host-contract test under ASan/UBSan too (it takes the evil plugin).
CORE_ASAN_CONTRACT := $(BUILD)/asan/tests/test_contract
$(BUILD)/asan/obj/tests/test_contract.o: tests/test_contract.c | $(CORE_CMOCKA_STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_TEST_CFLAGS) $(CORE_ASAN_FLAGS) $(DEPFLAGS) -c $< -o $@
$(CORE_ASAN_CONTRACT): $(BUILD)/asan/obj/tests/test_contract.o $(CORE_ASAN_SUPPORT_OBJS) $(CORE_ASAN_LIB_A)
	@mkdir -p $(dir $@)
	$(CC) $(CORE_ASAN_FLAGS) -o $@ $< $(CORE_ASAN_SUPPORT_OBJS) $(CORE_ASAN_LIB_A) $(CORE_TEST_LIBS)
.PHONY: check-asan-contract
check-asan-contract: $(CORE_ASAN_CONTRACT) $(CORE_EVIL_SO)
	@$(CORE_ASAN_ENV) tests/run-suite.sh $(RESULTS) asan-contract $< $(CORE_EVIL_SO)
CHECK_TARGETS += check-asan-contract
