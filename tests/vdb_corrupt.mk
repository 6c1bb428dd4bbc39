# tests/vdb_corrupt.mk - truncated and corrupt VDB files.
#
#   check-vdb-corrupt  tests/test_vdb_corrupt.sh: cuts and bit flips of
#                      $(DC_DATA)/vdb/smoke.vdb, made at test time into
#                      $(BUILD)/test-vdb-corrupt (never committed), rendered
#                      by dcrender through vdb.so

VDB_CORRUPT_SCRATCH := $(BUILD)/test-vdb-corrupt
CLEAN_DIRS    += $(VDB_CORRUPT_SCRATCH)
DEPS_PACKAGES += time

.PHONY: check-vdb-corrupt
check-vdb-corrupt: $(DCRENDER) $(VDB_SO)
	@tests/test_vdb_corrupt.sh $(RESULTS) $(DCRENDER) $(DC_DATA)/vdb $(VDB_CORRUPT_SCRATCH)
CHECK_TARGETS += check-vdb-corrupt
