# decoupled - top-level GNU Makefile.
#
#   make            library, plugins and tools into build/
#   make deps       install the Debian packages the project needs (apt-get) and
#                   make the Python environment build/venv (pinned, from PyPI)
#   make check      every test, then the unit tests again under ASan/UBSan
#   make demo       render scenes/demo.json to out/
#   make fuzz       long libFuzzer runs (tests/fuzz.mk)
#   make python     the Python package's extension in place; make wheel: its wheel
#                   into build/dist/ (python/python.mk, docs/PYTHON.md)
#   make SANITIZE=address|thread|undefined   everything built with that
#                   sanitizer, into build-address/ (build-thread/, ...)
#   CPPFLAGS, CFLAGS, CXXFLAGS, LDFLAGS are the user's: appended to ours
#   make install    PREFIX=/usr/local DESTDIR= (headers, libraries, .pc, plugins)
#   make clean
#
# Components add themselves through fragments included below
# (plugins/*/plugin.mk, tools/*/tool.mk, tests/*.mk, validation/*.mk,
# python/python.mk, hosts/*/host.mk, bench/bench.mk). A fragment appends to:
#   PLUGINS          shared objects under build/plugins/
#   TOOLS            executables under build/bin/
#   CHECK_TARGETS    phony targets that `make check` runs (each must fail on failure)
#   DEPS_PACKAGES    Debian packages it needs
#   (Python code runs with $(VENV_PYTHON), see "Python" below)
#   SHARE_FILES      data files under $(BUILD)/share/decoupled/, installed to
#                    $(PREFIX)/share/decoupled/ (tools find them from their own folder)
#   CLEAN_DIRS       extra directories `make clean` removes

.DEFAULT_GOAL := all
SHELL := /bin/bash

# make SANITIZE=address (or thread, undefined, or a comma list such as
# address,undefined): the library, plugins and tools built with that
# sanitizer into their own folder, build-address/ etc.
SANITIZE ?=
comma := ,
ifneq ($(SANITIZE),)
BUILD ?= build-$(subst $(comma),-,$(SANITIZE))
else
BUILD ?= build
endif
OUT   ?= out
# Real production volumes (tests and benchmarks only; never copied here).
DC_DATA ?= ../shared/data

CC  ?= cc
CXX ?= c++
ifeq ($(origin CC),default)
CC := gcc
endif
ifeq ($(origin CXX),default)
CXX := g++
endif

ifneq ($(SANITIZE),)
OPT      ?= -O1 -g
LIB_OPT  ?= -O1 -g
SAN_FLAGS := -fsanitize=$(SANITIZE) -fno-omit-frame-pointer -fno-sanitize-recover=all
else
OPT      ?= -O2 -g
# The library's per-ray loops are written to vectorise; -O3 lets them.
LIB_OPT  ?= -O3 -g
SAN_FLAGS :=
endif
# The user's flags (GNU conventions): CPPFLAGS and CFLAGS (C) or CXXFLAGS
# (C++) come after the project's own on every compile line, LDFLAGS on every
# link line, so that they can add to or override ours.
CPPFLAGS ?=
CFLAGS   ?=
CXXFLAGS ?=
LDFLAGS  ?=
USER_CFLAGS   = $(SAN_FLAGS) $(CPPFLAGS) $(CFLAGS)
USER_CXXFLAGS = $(SAN_FLAGS) $(CPPFLAGS) $(CXXFLAGS)
USER_LDFLAGS  = $(SAN_FLAGS) $(LDFLAGS)
# Nothing in the library traps on floating-point exceptions, so a select
# between two arithmetic results (one of which may divide by zero) can be
# computed on both sides in vector lanes. Results do not change.
LIB_FP   := -fno-trapping-math
WARN     := -Wall -Wextra -Wpedantic -Werror -Wshadow -Wstrict-prototypes -Wpointer-arith -Wundef
CSTD     := -std=c99
DEPFLAGS  = -MMD -MP
LIB_CFLAGS := $(CSTD) $(WARN) $(LIB_OPT) $(LIB_FP) -fPIC -fvisibility=hidden -DDC_BUILDING_LIB -D_XOPEN_SOURCE=700 -Iinclude -Ilib -Iplugins/homogeneous -Iplugins/common $(USER_CFLAGS)
# Plugins and tools: same warnings, C99 or C++17 where a dependency is C++.
PLUGIN_CFLAGS   := $(CSTD) $(WARN) $(OPT) -fPIC -fvisibility=hidden -D_XOPEN_SOURCE=700 -Iinclude -Iplugins/common $(USER_CFLAGS)
PLUGIN_CXXFLAGS := -std=c++17 -Wall -Wextra -Werror $(OPT) -fPIC -fvisibility=hidden -Iinclude -Iplugins/common $(USER_CXXFLAGS)
TOOL_CFLAGS     := $(CSTD) $(WARN) $(OPT) -D_XOPEN_SOURCE=700 -Iinclude $(USER_CFLAGS)
TOOL_CXXFLAGS   := -std=c++17 -Wall -Wextra -Werror $(OPT) -Iinclude $(USER_CXXFLAGS)

# Version: the header is the single source of truth.
VERSION_MAJOR := $(shell sed -n 's/^\#define DC_VERSION_MAJOR \([0-9]*\)/\1/p' include/decoupled.h)
VERSION_MINOR := $(shell sed -n 's/^\#define DC_VERSION_MINOR \([0-9]*\)/\1/p' include/decoupled.h)
VERSION_PATCH := $(shell sed -n 's/^\#define DC_VERSION_PATCH \([0-9]*\)/\1/p' include/decoupled.h)
VERSION := $(VERSION_MAJOR).$(VERSION_MINOR).$(VERSION_PATCH)

# Install layout (GNU style, all overridable).
DESTDIR      ?=
PREFIX       ?= /usr/local
LIBDIR       ?= $(PREFIX)/lib
INCLUDEDIR   ?= $(PREFIX)/include
BINDIR       ?= $(PREFIX)/bin
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
PLUGINDIR    ?= $(LIBDIR)/decoupled/plugins
INSTALL      ?= install
INSTALL_DATA ?= $(INSTALL) -m 644

PLUGINS :=
TOOLS :=
SHARE_FILES :=
CHECK_TARGETS :=
DEPS_PACKAGES := build-essential pkg-config libcmocka-dev
CLEAN_DIRS :=

#==== Library ==============================================================

LIB_SRCS := $(wildcard lib/*.c) plugins/homogeneous/homogeneous_shader.c
LIB_OBJS := $(patsubst %.c,$(BUILD)/obj/libdecoupled/%.o,$(LIB_SRCS))
LIB_A    := $(BUILD)/lib/libdecoupled.a
LIB_SO_REAL := $(BUILD)/lib/libdecoupled.so.$(VERSION)
LIB_SO_MAJOR := $(BUILD)/lib/libdecoupled.so.$(VERSION_MAJOR)
LIB_SO   := $(BUILD)/lib/libdecoupled.so
LIB_PC   := $(BUILD)/decoupled.pc
LIB_LIBS := -lm -ldl -lpthread

$(BUILD)/obj/libdecoupled/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(LIB_CFLAGS) $(DEPFLAGS) -c $< -o $@

# The static library is one relocatable object whose hidden symbols (every
# internal function: the sources are built with -fvisibility=hidden) are made
# local, so that a static link sees only the DC_API functions, as a dynamic
# one does.
LIB_A_OBJ := $(BUILD)/obj/libdecoupled/decoupled.o
define dc_static_lib
	rm -f $(1) $(2) && $(CC) -r -nostdlib -o $(2) $(3) && objcopy --localize-hidden $(2) && ar rcs $(1) $(2)
endef

$(LIB_A): $(LIB_OBJS)
	@mkdir -p $(dir $@)
	$(call dc_static_lib,$@,$(LIB_A_OBJ),$^)

$(LIB_SO_REAL): $(LIB_OBJS)
	@mkdir -p $(dir $@)
	$(CC) $(USER_LDFLAGS) -shared -Wl,-soname=libdecoupled.so.$(VERSION_MAJOR) -Wl,--no-undefined -o $@ $^ $(LIB_LIBS)

$(LIB_SO_MAJOR) $(LIB_SO): $(LIB_SO_REAL)
	ln -sf $(notdir $<) $@

# The .pc is generated from the install variables: build/decoupled.pc for the
# default PREFIX, and again at install time for whatever PREFIX is given.
PC_SED = sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|' \
             -e 's|@VERSION@|$(VERSION)|' -e 's|@PLUGINDIR@|$(PLUGINDIR)|'

$(LIB_PC): decoupled.pc.in include/decoupled.h
	@mkdir -p $(dir $@)
	$(PC_SED) $< > $@

.PHONY: all lib plugins tools
lib: $(LIB_A) $(LIB_SO) $(LIB_SO_MAJOR) $(LIB_PC)

#==== Python ===============================================================

# The project's Python environment: a virtual environment that `make deps`
# makes with Debian's /usr/bin/python3 (python3-venv) and fills with the
# exact pins of config/python-requirements.txt. Fragments run Python tools
# and tests with $(VENV_PYTHON) and put $(VENV_CHECK) first in such a recipe
# (it stops with the fix when the environment is missing or stale); nothing
# is installed at build or test time. Python is not instrumented, so
# sanitizer builds share the one environment.
VENV                := build/venv
VENV_PYTHON         := $(VENV)/bin/python
PYTHON_REQUIREMENTS := config/python-requirements.txt
VENV_STAMP          := $(VENV)/.requirements
VENV_CHECK = @cmp -s $(PYTHON_REQUIREMENTS) $(VENV_STAMP) && [ -x $(VENV_PYTHON) ] || { \
    echo "$@: the Python environment $(VENV) is missing or older than $(PYTHON_REQUIREMENTS): run 'make deps'" >&2; \
    exit 1; }
DEPS_PACKAGES += python3 python3-venv

#==== Components ===========================================================

include $(sort $(wildcard plugins/*/plugin.mk))
include $(sort $(wildcard tools/*/tool.mk))
include $(sort $(wildcard tests/*.mk))
include $(sort $(wildcard validation/*.mk))
include $(wildcard python/python.mk)
include $(sort $(wildcard hosts/*/host.mk))
include $(wildcard bench/bench.mk)

plugins: $(PLUGINS)
tools: $(TOOLS)
all: lib plugins tools $(SHARE_FILES)

#==== Dependencies =========================================================

# Idempotent and non-interactive: a no-op when every package is present.
.PHONY: deps
deps:
	@missing=$$(for p in $(sort $(DEPS_PACKAGES)); do \
	    dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed$$' || echo $$p; done); \
	if [ -z "$$missing" ]; then echo "deps: all $(words $(sort $(DEPS_PACKAGES))) packages present"; \
	else echo "deps: installing" $$missing; \
	  SUDO=$$( [ $$(id -u) -eq 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; fi
	@if cmp -s $(PYTHON_REQUIREMENTS) $(VENV_STAMP) && [ -x $(VENV_PYTHON) ]; then \
	  echo "deps: the Python environment $(VENV) matches $(PYTHON_REQUIREMENTS)"; \
	else echo "deps: making the Python environment $(VENV) from $(PYTHON_REQUIREMENTS)"; \
	  rm -rf $(VENV) && /usr/bin/python3 -m venv $(VENV) && \
	  $(VENV_PYTHON) -m pip install --quiet --disable-pip-version-check --no-deps \
	      -r $(PYTHON_REQUIREMENTS) && \
	  $(VENV_PYTHON) -m pip check && cp $(PYTHON_REQUIREMENTS) $(VENV_STAMP); fi

#==== Tests ================================================================

.PHONY: check test
# Every suite runs even when an earlier one fails (-k); the summary decides.
RESULTS := $(BUILD)/test-results
# The build runs on every core unless make already has a job server (-j).
NPROC := $(shell nproc 2>/dev/null || echo 2)
PARALLEL := $(if $(findstring jobserver,$(MAKEFLAGS)),,-j$(NPROC))
check:
	@$(MAKE) --no-print-directory $(PARALLEL) all
	@rm -rf $(RESULTS); mkdir -p $(RESULTS)
	@$(MAKE) --no-print-directory -k $(CHECK_TARGETS); rc=$$?; \
	tests/summarize.sh $(RESULTS) || exit 1; \
	if [ $$rc -ne 0 ]; then echo "check: some targets failed before their tests ran (errors above)" >&2; fi; exit $$rc
test: check

#==== Install ==============================================================

DATADIR ?= $(PREFIX)/share/decoupled

.PHONY: install install-lib install-includes install-pc install-plugins install-tools install-data uninstall
install: install-lib install-includes install-pc install-plugins install-tools install-data

install-lib: lib
	$(INSTALL) -d $(DESTDIR)$(LIBDIR)
	$(INSTALL_DATA) $(LIB_A) $(DESTDIR)$(LIBDIR)/
	$(INSTALL) -m 755 $(LIB_SO_REAL) $(DESTDIR)$(LIBDIR)/
	ln -sf libdecoupled.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libdecoupled.so.$(VERSION_MAJOR)
	ln -sf libdecoupled.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libdecoupled.so

install-includes:
	$(INSTALL) -d $(DESTDIR)$(INCLUDEDIR)
	$(INSTALL_DATA) include/decoupled.h include/decoupled_shader.h $(DESTDIR)$(INCLUDEDIR)/

install-pc: decoupled.pc.in
	$(INSTALL) -d $(DESTDIR)$(PKGCONFIGDIR)
	$(PC_SED) $< > $(DESTDIR)$(PKGCONFIGDIR)/decoupled.pc && chmod 644 $(DESTDIR)$(PKGCONFIGDIR)/decoupled.pc

install-plugins: plugins
	$(INSTALL) -d $(DESTDIR)$(PLUGINDIR)
	$(if $(PLUGINS),$(INSTALL) -m 755 $(PLUGINS) $(DESTDIR)$(PLUGINDIR)/)

install-tools: tools
	$(INSTALL) -d $(DESTDIR)$(BINDIR)
	$(if $(TOOLS),$(INSTALL) -m 755 $(TOOLS) $(DESTDIR)$(BINDIR)/)

install-data: $(SHARE_FILES)
	$(foreach f,$(SHARE_FILES),$(INSTALL) -d $(dir $(DESTDIR)$(DATADIR)/$(f:$(BUILD)/share/decoupled/%=%)) && \
	    $(INSTALL_DATA) $(f) $(DESTDIR)$(DATADIR)/$(f:$(BUILD)/share/decoupled/%=%);)

uninstall:
	rm -rf $(DESTDIR)$(DATADIR)
	rm -f $(DESTDIR)$(LIBDIR)/libdecoupled.a $(DESTDIR)$(LIBDIR)/libdecoupled.so*
	rm -f $(DESTDIR)$(INCLUDEDIR)/decoupled.h $(DESTDIR)$(INCLUDEDIR)/decoupled_shader.h
	rm -f $(DESTDIR)$(PKGCONFIGDIR)/decoupled.pc
	rm -rf $(DESTDIR)$(PLUGINDIR)
	$(foreach t,$(TOOLS),rm -f $(DESTDIR)$(BINDIR)/$(notdir $(t));)

#==== Housekeeping =========================================================

.PHONY: clean list
clean:
	rm -rf $(BUILD) $(OUT) $(CLEAN_DIRS)

list:
	@echo "targets: all lib plugins tools deps check demo fuzz validate bench install uninstall clean"
	@echo "plugins: $(PLUGINS)"
	@echo "tools:   $(TOOLS)"

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
