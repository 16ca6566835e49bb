#!/usr/bin/env bash
# Set up everything this project needs, idempotently:
#   scripts/bootstrap.sh          .venv with the app's runtime dependencies
#   scripts/bootstrap.sh test     ... plus the test extra and Debian's chromium for browser tests
# Re-running is cheap: pip runs again only when pyproject.toml changed (stamp file in .venv).
set -euo pipefail
cd "$(dirname "$0")/.."
want="${1:-app}"
PY="${PYTHON:-python3}"

if [ ! -x .venv/bin/python ]; then
    echo "bootstrap: creating .venv with $($PY --version)" >&2
    "$PY" -m venv .venv
fi

extras=""
[ "$want" = "test" ] && extras="[test]"
stamp=".venv/.stamp-$want-$(sha1sum pyproject.toml | cut -c1-12)"
if [ ! -f "$stamp" ]; then
    echo "bootstrap: installing bearing_app$extras into .venv" >&2
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -e ".$extras"
    rm -f .venv/.stamp-"$want"-*
    touch "$stamp"
fi

if [ "$want" = "test" ] && ! command -v chromium >/dev/null 2>&1; then
    echo "bootstrap: installing Debian's chromium for the browser tests" >&2
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get install -y --no-install-recommends chromium >/dev/null \
        || { $SUDO apt-get update >/dev/null && $SUDO apt-get install -y --no-install-recommends chromium >/dev/null; }
fi
