# The README's two commands are `make demo` and `make test`; each installs what it needs.

CARGO ?= cargo
NPM ?= npm
FUZZ_SECONDS ?= 600
FUZZ_TARGETS := obj tds gltf ply
VALIDATOR := tools/gltf-validator
DEMO_OUT := target/demo

.PHONY: demo test lint unit-tests toolchain validator bench fuzz fuzz-tools clean

## demo: build the CLI and run it on the small models the repository carries.
demo: toolchain
	$(CARGO) build --release -p meshwalk-cli
	mkdir -p $(DEMO_OUT)
	./target/release/meshwalk info examples/models/campus-mini.obj examples/models/pyramid.ply
	./target/release/meshwalk convert --force examples/models/campus-mini.obj $(DEMO_OUT)/campus-mini.glb
	./target/release/meshwalk convert --force $(DEMO_OUT)/campus-mini.glb $(DEMO_OUT)/campus-mini.obj
	./target/release/meshwalk info $(DEMO_OUT)/campus-mini.glb

## test: formatting, lints and every test.
test: lint unit-tests

lint: toolchain
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets --locked -- -D warnings

unit-tests: toolchain validator
	$(CARGO) test --workspace --locked

toolchain:
	@command -v $(CARGO) >/dev/null || { echo "cargo not found: install Rust from rustup.rs"; exit 1; }
	@$(CARGO) fmt --version >/dev/null 2>&1 || rustup component add rustfmt
	@$(CARGO) clippy --version >/dev/null 2>&1 || rustup component add clippy

## validator: the Khronos glTF-Validator that the GLB tests run.
validator: $(VALIDATOR)/node_modules/.package-lock.json

$(VALIDATOR)/node_modules/.package-lock.json: $(VALIDATOR)/package-lock.json
	@command -v $(NPM) >/dev/null || { echo "npm not found: install Node.js 20 or later"; exit 1; }
	$(NPM) ci --prefix $(VALIDATOR) --no-audit --no-fund

## bench: the benchmarks, each against its named peer in the same run (not part of test).
bench: toolchain
	$(CARGO) bench -p meshwalk-simplify --bench versus_meshopt
	$(CARGO) bench -p meshwalk-spatial --bench spatial
	$(CARGO) bench -p meshwalk-campus --bench generate

## fuzz: run each loader's fuzz target for FUZZ_SECONDS (needs a nightly toolchain).
fuzz: $(addprefix fuzz-,$(FUZZ_TARGETS))

# Each corpus starts from the repository's small models plus the real ones in ../shared,
# copied into the (ignored) corpus folder at run time rather than into the repository.
SEEDS_obj = $(wildcard examples/models/*.obj ../shared/models/beetle.obj ../shared/models/suzanne.obj ../shared/scenes/cornell_box/*.obj)
SEEDS_tds = $(wildcard ../shared/models/portalgun/*.3ds ../shared/scenes/koupelna/*.3DS)
SEEDS_gltf = $(wildcard target/demo/*.glb ../shared/models/collision-world.glb)
SEEDS_ply = $(wildcard examples/models/*.ply)

fuzz-%: fuzz-tools
	mkdir -p fuzz/corpus/$*
	$(if $(SEEDS_$*),cp -n $(SEEDS_$*) fuzz/corpus/$*/)
	cd fuzz && $(CARGO) +nightly fuzz run $* corpus/$* -- \
		-max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=2048 -timeout=10

fuzz-tools:
	@rustup toolchain list | grep -q nightly || rustup toolchain install nightly --profile minimal
	@command -v cargo-fuzz >/dev/null || $(CARGO) install cargo-fuzz --locked

clean:
	$(CARGO) clean
	rm -rf $(VALIDATOR)/node_modules fuzz/target
