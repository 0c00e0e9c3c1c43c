# The two front-door commands (see README.md):
#   make demo   set up everything and run the main job
#   make test   set up everything and run every check
# Both install what they need themselves on a fresh machine (rustup target, .venv).

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
THUMB := thumbv7em-none-eabihf
CARGO ?= cargo
# The firmware's flash budget, bytes: the measured 86,548 B + 2 % (issue 16's goal, 64 KiB =
# 65536, is not met: docs/firmware.md). scripts/firmware_budget.sh also checks static RAM
# (16 KiB) and that no panic symbol is linked.
FIRMWARE_FLASH_BUDGET := 88279
# The serial image's (issue 17): the measured 119,100 B + 2 %; it links two panic symbols
# today, from nalgebra's `zeros`/`repeat` outlined (`panic_fmt`), cobs' decoder and
# postcard's varints (`panic_bounds_check`): any other fails (docs/firmware.md).
SERIAL_FLASH_BUDGET := 121482
SERIAL_KNOWN_PANICS := core::panicking::panic_bounds_check$$|core::panicking::panic_fmt$$

.PHONY: demo test setup venv thumb qemu rust-checks firmware python-build python-test bench

demo: venv python-build
	$(PY) -m pingpong demo

test: setup rust-checks firmware python-build python-test
	@echo "make test: all checks passed"

setup: venv thumb qemu

venv: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet "maturin>=1.16,<2" "numpy>=2" "pytest>=8" "hypothesis>=6" "mypy>=1.10" "matplotlib>=3.8" "tqdm>=4.66" types-tqdm
	touch $@

thumb:
	@rustup target list --installed | grep -qx $(THUMB) || rustup target add $(THUMB)
	@rustup component list --installed | grep -q '^clippy' || rustup component add clippy
	@rustup component list --installed | grep -q '^rustfmt' || rustup component add rustfmt

# Debian's qemu-system-arm runs the firmware image (issue 7).
qemu:
	@command -v qemu-system-arm >/dev/null || { apt-get update -qq && apt-get install -y -qq qemu-system-arm >/dev/null; }

rust-checks:
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) test --workspace

# The firmware images: pingpong-core linked for thumbv7em-none-eabihf with no global
# allocator (any allocation in the core fails this link), then run under QEMU (Cortex-M4F):
# the replay compared with the same replay on the host, and the serial image playing 10
# closed-loop trials over its UART against its f32 twin (docs/wire.md).
firmware: thumb qemu
	cd crates/firmware && $(CARGO) build --release --target-dir ../../target
	cd crates/firmware && $(CARGO) clippy --release --target-dir ../../target -- -D warnings
	$(CARGO) clippy -p pingpong-core --no-default-features -- -D warnings
	FLASH_BUDGET=$(FIRMWARE_FLASH_BUDGET) scripts/firmware_budget.sh target/$(THUMB)/release/pingpong-firmware
	FLASH_BUDGET=$(SERIAL_FLASH_BUDGET) KNOWN_PANICS='$(SERIAL_KNOWN_PANICS)' scripts/firmware_budget.sh target/$(THUMB)/release/pingpong-firmware-serial
	$(CARGO) test --release --test firmware_replay --test firmware_serial -- --include-ignored

python-build: venv
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet

# The optional extras for their tests only (not in the demo's venv): Ray, the sweep's backend
# (`pip install .[ray]`), and the Foxglove SDK with the mcap reader for the trial logs (`.[mcap]`).
$(VENV)/.extras: $(VENV)/.installed
	$(PIP) install --quiet "ray>=2.9" "foxglove-sdk>=0.9" "mcap>=1.2"
	touch $@

python-test: python-build $(VENV)/.extras
	$(PY) -m pytest -q tests/python
	$(VENV)/bin/mypy --strict python/pingpong
	$(PY) -m mypy.stubtest pingpong._core

bench:
	$(CARGO) bench --bench ball
