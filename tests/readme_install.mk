# tests/readme_install.mk - README's staged-install commands, run as written.
#
#   check-readme-install  the ```sh block after <!-- staged-install --> in
#                         README.md, run in a scratch folder holding the
#                         README's embedding example as example.c, with
#                         `make` pointed back at this tree
#
# tests/core.mk's check-install builds a test program from a staged install;
# this one checks that the commands README gives a newcomer do the same.

README_INSTALL_DIR := $(BUILD)/tests/readme-install
CLEAN_DIRS += $(README_INSTALL_DIR)

.PHONY: check-readme-install
check-readme-install: lib
	@mkdir -p $(RESULTS); rm -rf $(README_INSTALL_DIR); mkdir -p $(README_INSTALL_DIR); ok=0; \
	if ! awk -v marker='<!-- staged-install -->' -v fence='```sh' -f tests/support/extract_block.awk README.md \
	      > $(README_INSTALL_DIR)/commands.sh; then \
	  echo "readme-install: README.md needs one \`\`\`sh block directly after <!-- staged-install -->" >&2; \
	elif ! awk -f tests/support/extract_example.awk README.md > $(README_INSTALL_DIR)/example.c; then \
	  echo "readme-install: README.md has no embedding example" >&2; \
	elif ! ( cd $(README_INSTALL_DIR) && \
	         make() { command $(MAKE) --no-print-directory -C $(abspath .) LIB_PC=$(abspath $(README_INSTALL_DIR))/decoupled.pc "$$@"; } && \
	         unset PKG_CONFIG_PATH && set -e -x && . ./commands.sh ) > $(README_INSTALL_DIR)/log 2>&1; then \
	  cat $(README_INSTALL_DIR)/log >&2; echo "readme-install: README's staged-install commands failed (above)" >&2; \
	else ok=1; echo "readme-install: README's staged-install commands built and ran the example"; fi; \
	if [ $$ok -eq 1 ]; then echo "readme-install 1 0 0" > $(RESULTS)/readme-install.result; \
	else echo "readme-install 0 1 0" > $(RESULTS)/readme-install.result; exit 1; fi
CHECK_TARGETS += check-readme-install
