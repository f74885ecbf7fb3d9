# Two entry points for a fresh machine: `make demo` and `make test`.
# Each creates the virtual environment in .venv when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# uv installs the environment from uv.lock. It is bootstrapped into its own small venv from
# tools/uv.txt (one pinned release, with hashes) and never downloads a Python of its own.
TOOLS := .tools
UV := $(TOOLS)/bin/uv
LATEST := .venv-latest
export UV_PYTHON_DOWNLOADS := never
export UV_PROJECT_ENVIRONMENT := $(VENV)

DEMO := demo
DEMO_SEED ?= 1

.PHONY: demo test test-latest lock lint bench clean showcase fuzz

$(UV): tools/uv.txt
	rm -rf $(TOOLS)
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS)/bin/python -m pip install --quiet --disable-pip-version-check --no-deps \
		--require-hashes -r tools/uv.txt
	touch $(UV)

# Exactly what uv.lock pins (with hashes), the test tools included; --locked refuses a lock
# that no longer matches pyproject.toml instead of silently re-resolving.
$(STAMP): $(UV) pyproject.toml uv.lock
	$(UV) sync --quiet --locked --extra test --python $(PYTHON)
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/reefcli build --out $(DEMO)/reef --seed $(DEMO_SEED)
	@echo "Open $(DEMO)/reef/package/reef.usda (or the workspace $(DEMO)/reef/reef.usda) in any"
	@echo "USD tool; thumbnails are in $(DEMO)/reef/thumbnails/"

# The clown-fish clip of the README (examples/clownfish/showcase.sh).
showcase: $(STAMP)
	REEFCLI=$(BIN)/reefcli examples/clownfish/showcase.sh docs/images/clownfish.gif $(DEMO)/showcase

test: $(STAMP)
	$(BIN)/ruff check reefcli tests bench
	$(BIN)/python -m pytest -q

# The whole adversarial corpus (tests/corpus: every hypothesis example, not CI's fixed sample),
# then atheris on each parser for FUZZ_SECONDS; findings are saved under .fuzz/.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := species site grammar expression csv manifest views exr
fuzz: $(STAMP)
	$(UV) sync --quiet --locked --extra test --extra fuzz --python $(PYTHON)
	REEFCLI_FUZZ_ALL=1 $(BIN)/python -m pytest -q tests/test_corpus_*.py
	mkdir -p .fuzz
	for t in $(FUZZ_TARGETS); do (cd .fuzz && ../$(BIN)/python ../tests/corpus/fuzz_parsers.py \
		$$t -max_total_time=$(FUZZ_SECONDS)) || exit 1; done

# The same suite on the newest release of every dependency that pyproject.toml allows, in a
# separate venv, ignoring the lock: run it before `make lock`.
test-latest: $(UV)
	$(UV) venv --quiet --clear --python $(PYTHON) $(LATEST)
	$(UV) pip install --quiet --python $(LATEST)/bin/python --upgrade --refresh -e '.[test]'
	$(LATEST)/bin/reefcli --version
	$(LATEST)/bin/ruff check reefcli tests bench
	$(LATEST)/bin/python -m pytest -q

# Re-resolve every pin to the newest allowed release (then `make test` installs it).
lock: $(UV)
	$(UV) lock --upgrade

bench: $(STAMP)
	$(BIN)/python bench/run.py

clean:
	rm -rf $(DEMO) bench/results $(LATEST)
