# The two commands of the README, each installing missing system packages first:
#   make render   renders the embedded default scene to render.png
#   make test     runs the whole test suite under the Vulkan validation layer
# and, besides them:
#   make bench    runs the benchmark's default suite (docs/benchmarks.md)
#   make view     opens the default scene in a window (keys: README, or h in the window)
#   make soak     10,000 frames rendered and benched; fails if memory, files or
#                 device allocations grow (docs/soak.md)
#   make docs-images  renders the pictures of docs/models/, docs/brdf.md and
#                 docs/rasterization.md again
#   make fuzz     runs every fuzz target for FUZZ_SECONDS seconds (docs/fuzzing.md; not in CI)
#   make dependent  builds and runs examples/dependent, a crate outside the workspace that
#                 depends on shadelab with no configuration, as a user's would (in CI)

CARGO ?= cargo

.PHONY: render test bench view soak docs-images fuzz dependent deps test-deps check clean

deps:
	@./scripts/install-deps.sh

test-deps:
	@./scripts/install-deps.sh --test

render: deps
	$(CARGO) run --release --quiet -- render

bench: deps
	$(CARGO) run --release --quiet -- bench

view: deps
	$(CARGO) run --release --quiet -- view

soak: deps
	nice -n 10 ./scripts/soak.sh

SHADELAB = $(CARGO) run --release --quiet --
docs-images: deps
	$(SHADELAB) gallery --only reflection-models --out docs/images/models --size 192x144
	rm -f docs/images/models/index.html
	$(SHADELAB) gallery --only rasterization --out docs/images/rasterization
	rm -f docs/images/rasterization/index.html
	$(SHADELAB) brdf --plot docs/images/brdf/lobes-45.svg > /dev/null
	$(SHADELAB) brdf --plot docs/images/brdf/lobes-microfacet-70.svg --plot-incidence 70 \
		--material cook-torrance:base_color=1:metallic=1:roughness=0.3 \
		--material cook-torrance:base_color=1:metallic=1:roughness=0.6 \
		--material cook-torrance-beckmann:base_color=1:metallic=1:roughness=0.6 \
		--material oren-nayar:diffuse=1:sigma=0.8 --material lambert:diffuse=1 > /dev/null

# Each target of fuzz/fuzz_targets/ in turn, on the nightly toolchain. New inputs go
# to fuzz/target/corpus/ (the committed corpus is read, not written); a crasher stops
# the run, in fuzz/artifacts/. LP_NUM_THREADS=1 keeps lavapipe to one thread.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS = scene_file obj_mtl specs texture pipeline_cache
fuzz: test-deps
	@command -v cargo-fuzz > /dev/null || $(CARGO) install cargo-fuzz --locked
	cd fuzz && for target in $(FUZZ_TARGETS); do \
		mkdir -p target/corpus/$$target && \
		LP_NUM_THREADS=1 $(CARGO) +nightly fuzz run $$target target/corpus/$$target corpus/$$target -- \
			-max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=2048 -timeout=10 || exit 1; \
	done

# examples/dependent is built in a copy under target/, with the repository's Cargo.lock
# (so the same versions) and target/ (so only shadelab and the dependent are compiled):
# nothing is written next to the sources. From target/dependent, its `path = "../.."`
# is the repository as from examples/dependent.
DEPENDENT = target/dependent
dependent: deps
	rm -rf $(DEPENDENT) && mkdir -p $(DEPENDENT)
	cp -r examples/dependent/Cargo.toml examples/dependent/src Cargo.lock $(DEPENDENT)/
	cd $(DEPENDENT) && CARGO_TARGET_DIR="$(CURDIR)/target" $(CARGO) run --quiet -- "$(CURDIR)/$(DEPENDENT)/dependent.png"

# CI sets nothing else: SHADELAB_REQUIRE_VALIDATION=1 makes a missing validation layer
# an error instead of a note, SHADELAB_REQUIRE_BROWSER=1 a missing chromium and
# SHADELAB_REQUIRE_XVFB=1 a missing virtual X server, so the suite cannot silently run
# unvalidated or leave the gallery page or the viewer's window unchecked.
test: test-deps
	SHADELAB_REQUIRE_VALIDATION=1 SHADELAB_REQUIRE_BROWSER=1 SHADELAB_REQUIRE_XVFB=1 \
		$(CARGO) test --all-targets
	SHADELAB_REQUIRE_VALIDATION=1 $(CARGO) test --doc

# What CI checks besides the tests.
check: test
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets -- -D warnings

clean:
	$(CARGO) clean
