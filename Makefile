# Entry points named in the README: `make demo` (the main job) and `make test`.
.PHONY: setup demo test lint bench clean

setup: .venv/.setup-done

.venv/.setup-done: pyproject.toml tools/setup.sh
	bash tools/setup.sh

demo: setup
	.venv/bin/cnnslam demo -o results/demo

test: setup
	.venv/bin/python -m pytest -q

lint: setup
	.venv/bin/ruff check cnnslam tests tools

bench: setup
	EXTRAS=dev,bench bash tools/setup.sh
	.venv/bin/python tools/benchmark.py --quick

clean:
	rm -rf .venv results .pytest_cache
