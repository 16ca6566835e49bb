# The two commands of the README:
#   make serve   set up .venv and serve the app on http://localhost:5006
#   make test    set up .venv (with test extras and chromium) and run the whole test suite
# and for quick feedback while working:
#   make test-fast   the unit tests only: no browser, no notebooks (about a minute)
.PHONY: serve test test-fast bench peers bench-long warmup clean

PORT ?= 5006

serve:
	scripts/bootstrap.sh app
	.venv/bin/bearing-app serve --port $(PORT)

test:
	scripts/bootstrap.sh test
	.venv/bin/bearing-app warmup --quiet
	.venv/bin/python -m pytest

test-fast:
	scripts/bootstrap.sh test
	.venv/bin/bearing-app warmup --quiet
	.venv/bin/python -m pytest -p no:nbmake -o addopts="-ra --strict-markers" tests --ignore=tests/browser -m "not browser"

bench:
	scripts/bootstrap.sh test
	for b in benchmarks/*.py; do .venv/bin/python $$b || exit 1; done

# the long-signal benchmark with its peers (rqa-analysis, pyrqa) from .venv-peers
peers:
	scripts/bootstrap.sh peers

bench-long: peers
	scripts/bootstrap.sh test
	.venv/bin/python benchmarks/rqa.py --long --peer-python .venv-peers/bin/python

warmup:
	scripts/bootstrap.sh app
	.venv/bin/bearing-app warmup

clean:
	rm -rf .venv .venv-peers .pytest_cache .hypothesis
	find . -name __pycache__ -prune -exec rm -rf {} +
