#!/usr/bin/env bash
# Set up everything this project needs, idempotently:
#   scripts/bootstrap.sh          .venv with the app's runtime dependencies
#   scripts/bootstrap.sh test     ... plus the test extra and Debian's chromium for browser tests
#   scripts/bootstrap.sh peers    .venv-peers: the long-signal benchmark's peers (rqa-analysis,
#                                 pyrqa on PoCL's OpenCL CPU device) in a Python 3.12 of its own
# Re-running is cheap: pip runs again only when pyproject.toml changed (stamp file in .venv).
set -euo pipefail
cd "$(dirname "$0")/.."
want="${1:-app}"
PY="${PYTHON:-python3}"

if [ "$want" = "peers" ]; then
    # rqa-analysis needs Python >= 3.12 (it builds from source); pyrqa needs an OpenCL runtime
    PEER_PY=""
    for c in ${PEER_PYTHON:-} python3.12 python3.13 "$HOME"/.pyenv/versions/3.1[2-9]*/bin/python3; do
        if "$c" -c 'import sys; assert sys.version_info >= (3, 12)' >/dev/null 2>&1; then
            PEER_PY="$c"; break
        fi
    done
    [ -n "$PEER_PY" ] || { echo "bootstrap: the peers need Python >= 3.12: set PEER_PYTHON" >&2; exit 1; }
    if ! dpkg -s pocl-opencl-icd ocl-icd-libopencl1 >/dev/null 2>&1; then
        echo "bootstrap: installing Debian's PoCL (OpenCL on the CPU) for pyrqa" >&2
        SUDO=""
        [ "$(id -u)" -ne 0 ] && SUDO="sudo"
        export DEBIAN_FRONTEND=noninteractive
        $SUDO apt-get install -y --no-install-recommends pocl-opencl-icd ocl-icd-libopencl1 >/dev/null \
            || { $SUDO apt-get update >/dev/null && $SUDO apt-get install -y --no-install-recommends pocl-opencl-icd ocl-icd-libopencl1 >/dev/null; }
    fi
    [ -x .venv-peers/bin/python ] || "$PEER_PY" -m venv .venv-peers
    if [ ! -f .venv-peers/.stamp ]; then
        echo "bootstrap: installing rqa-analysis and pyrqa into .venv-peers (builds from source)" >&2
        .venv-peers/bin/python -m pip install --quiet --upgrade pip
        .venv-peers/bin/python -m pip install --quiet numpy rqa-analysis==1.0.1 pyopencl pyrqa==8.1.0
        touch .venv-peers/.stamp
    fi
    exit 0
fi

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
