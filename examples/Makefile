# Build every example with rigc, incrementally: each output depends on its spec and on every
# mesh file the spec reads, through the depfiles rigc writes (--depfile), so touching
# meshes/head.obj rebuilds exactly the rigs that use it.
#   make -C examples            # or: make -C examples RIGC="../.venv/bin/rigc"
RIGC ?= rigc
OUT ?= build
SPECS := $(wildcard *.yaml)

all: $(SPECS:%.yaml=$(OUT)/%.usdc)

$(OUT)/%.usdc: %.yaml | $(OUT)
	$(RIGC) compile $< -o $@ --depfile $(OUT)/$*.d --quiet

$(OUT):
	mkdir -p $@

clean:
	rm -rf $(OUT)

.PHONY: all clean
-include $(wildcard $(OUT)/*.d)
