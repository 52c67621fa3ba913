# The README's two commands are `make demo` and `make test`; each installs what it needs.

CARGO ?= cargo
NPM ?= npm
FUZZ_SECONDS ?= 600
FUZZ_TARGETS := obj tds gltf ply
VALIDATOR := tools/gltf-validator

.PHONY: demo test lint unit-tests web-tests viewer chromium toolchain validator open3d-libs bench fuzz fuzz-tools clean

## demo: build the CLI and the viewer, then build the generated campus and serve it on
## http://127.0.0.1:8080 (Ctrl-C stops).
demo: toolchain viewer
	$(CARGO) build --release --locked -p meshwalk-cli
	./target/release/meshwalk demo --viewer web/dist

## test: formatting, lints and every test (Rust, the viewer's unit and browser tests).
test: lint unit-tests web-tests

lint: toolchain
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets --locked -- -D warnings

# The viewer is built first: the CLI's demo-site test serves its files.
unit-tests: toolchain validator viewer
	$(CARGO) test --workspace --locked

web-tests: viewer chromium
	$(NPM) test --prefix web

## viewer: the WebAssembly core and the web viewer, into web/dist.
viewer: web/node_modules/.package-lock.json
	tools/build-wasm.sh
	$(NPM) run build --prefix web

web/node_modules/.package-lock.json: web/package-lock.json
	@command -v $(NPM) >/dev/null || { echo "npm not found: install Node.js 20 or later"; exit 1; }
	$(NPM) ci --prefix web --no-audit --no-fund

# Browser tests drive Debian's Chromium (no browser download).
chromium:
	@command -v chromium >/dev/null || { apt-get update && apt-get install -y --no-install-recommends chromium; }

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
## Open3D's decimations come first (tools/open3d-peer, a Python venv); without them (no
## python3-venv, no registry) the simplifier's bench runs and leaves its Open3D columns empty.
bench: toolchain open3d-libs
	tools/open3d-peer/run.sh || { rm -f target/open3d-peer/timings.json; \
		echo "bench: Open3D skipped (tools/open3d-peer/run.sh failed, see above)"; }
	$(CARGO) bench -p meshwalk-simplify --bench versus_meshopt
	$(CARGO) bench -p meshwalk-spatial --bench spatial
	$(CARGO) bench -p meshwalk-campus --bench generate

# The system libraries Open3D's wheel loads (libusb was the one a fresh machine lacked);
# installing them may fail without root or a registry, and the bench then goes on
# without Open3D, as above.
OPEN3D_LIBS := libGL.so.1 libEGL.so.1 libX11.so.6 libusb-1.0.so.0 libudev.so.1
open3d-libs:
	@missing=0; for lib in $(OPEN3D_LIBS); do ldconfig -p | grep -q "$$lib" || missing=1; done; \
	[ $$missing = 0 ] || { apt-get update && apt-get install -y --no-install-recommends \
		libgl1 libegl1 libx11-6 libusb-1.0-0 libudev1; } || \
		echo "bench: could not install Open3D's system libraries"

## fuzz: run each loader's fuzz target for FUZZ_SECONDS (needs a nightly toolchain).
fuzz: $(addprefix fuzz-,$(FUZZ_TARGETS))

# Each corpus starts from the repository's small models plus the real ones in ../shared,
# copied into the (ignored) corpus folder at run time rather than into the repository.
SEEDS_obj = $(wildcard examples/models/*.obj ../shared/models/beetle.obj ../shared/models/suzanne.obj ../shared/scenes/cornell_box/*.obj)
SEEDS_tds = $(wildcard ../shared/models/portalgun/*.3ds ../shared/scenes/koupelna/*.3DS)
SEEDS_gltf = $(wildcard ../shared/models/collision-world.glb)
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
	rm -rf $(VALIDATOR)/node_modules web/node_modules web/dist fuzz/target
