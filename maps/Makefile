# The sample maps, built the way a game's asset pipeline builds its levels: one rule per
# output, every rule's dependencies recorded in a depfile by the tool itself (-MD), so that
# touching a map — or anything the compiler read for it — rebuilds exactly what depends on it.
#
#   make -C maps BSPC=../build/tools/bspc BSPINFO=../build/tools/bspinfo OUT=../build/maps
#
# For each map NAME.obj (or NAME.gltf, NAME.glb) in this folder, into $(OUT):
#   NAME.gbsp             bspc NAME.obj -o NAME.gbsp -MD         (+ NAME.gbsp.d)
#   NAME.canonical.gbsp   the same without the provenance lump   (+ .d)
#   NAME.stats.txt        bspinfo statistics of the canonical file
#   NAME.stats.json       the same as JSON
#   NAME.svg              top-down picture of the partition      (+ .d)
# tests/golden/ holds the expected stats and canonical bytes (see tests/golden/README.md).
#
# The compiler itself is a prerequisite of every .gbsp, so a rebuilt bspc recompiles the
# maps. Text outputs are written to a temporary name and renamed, so an interrupted make
# never leaves a truncated file that looks up to date.

BSPC      ?= ../build/tools/bspc
BSPINFO   ?= ../build/tools/bspinfo
OUT       ?= ../build/maps
BSPCFLAGS ?=

MAPS      := $(sort $(wildcard *.obj *.gltf *.glb))
NAMES     := $(basename $(MAPS))
GBSP      := $(NAMES:%=$(OUT)/%.gbsp)
CANONICAL := $(NAMES:%=$(OUT)/%.canonical.gbsp)
STATS     := $(NAMES:%=$(OUT)/%.stats.txt) $(NAMES:%=$(OUT)/%.stats.json)
SVG       := $(NAMES:%=$(OUT)/%.svg)

.PHONY: all clean
.DELETE_ON_ERROR:

all: $(GBSP) $(CANONICAL) $(STATS) $(SVG)

$(OUT):
	mkdir -p $@

$(OUT)/%.gbsp: %.obj $(BSPC) | $(OUT)
	$(BSPC) $< -o $@ -MD -q $(BSPCFLAGS)

$(OUT)/%.gbsp: %.gltf $(BSPC) | $(OUT)
	$(BSPC) $< -o $@ -MD -q $(BSPCFLAGS)

$(OUT)/%.gbsp: %.glb $(BSPC) | $(OUT)
	$(BSPC) $< -o $@ -MD -q $(BSPCFLAGS)

$(OUT)/%.canonical.gbsp: $(OUT)/%.gbsp $(BSPINFO)
	$(BSPINFO) $< --canonical-dump $@ -MD -q

$(OUT)/%.stats.txt: $(OUT)/%.canonical.gbsp $(BSPINFO)
	$(BSPINFO) $< > $@.tmp && mv $@.tmp $@

$(OUT)/%.stats.json: $(OUT)/%.canonical.gbsp $(BSPINFO)
	$(BSPINFO) $< --json > $@.tmp && mv $@.tmp $@

$(OUT)/%.svg: $(OUT)/%.gbsp $(BSPINFO)
	$(BSPINFO) $< --svg $@ -MD -q

clean:
	rm -f $(GBSP) $(CANONICAL) $(STATS) $(SVG) $(addsuffix .d,$(GBSP) $(CANONICAL) $(SVG))

# The depfiles the tools wrote on earlier runs (none on the first run: then everything is
# built anyway).
-include $(wildcard $(OUT)/*.d)
