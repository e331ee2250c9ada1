# The two commands of the README, each installing missing system packages first:
#   make render   renders the embedded default scene to render.png
#   make test     runs the whole test suite under the Vulkan validation layer
# and, besides them:
#   make bench    runs the benchmark's default suite (docs/benchmarks.md)

CARGO ?= cargo

.PHONY: render test bench deps test-deps check clean

deps:
	@./scripts/install-deps.sh

test-deps:
	@./scripts/install-deps.sh --test

render: deps
	$(CARGO) run --release --quiet -- render

bench: deps
	$(CARGO) run --release --quiet -- bench

# CI sets nothing else: SHADELAB_REQUIRE_VALIDATION=1 makes a missing validation layer
# an error instead of a note, and SHADELAB_REQUIRE_BROWSER=1 a missing chromium, so
# the suite cannot silently run unvalidated or leave the gallery page unchecked.
test: test-deps
	SHADELAB_REQUIRE_VALIDATION=1 SHADELAB_REQUIRE_BROWSER=1 $(CARGO) test --all-targets
	SHADELAB_REQUIRE_VALIDATION=1 $(CARGO) test --doc

# What CI checks besides the tests.
check: test
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets -- -D warnings

clean:
	$(CARGO) clean
