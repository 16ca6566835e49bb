"""``bearing-app serve``: the Panel app under ``panel serve``, in this process."""

from __future__ import annotations

import sys


#: ``panel serve``'s own default port, and threads for two sessions' point and sweep at once.
PORT, THREADS = 5006, 4
#: Websocket message limit. The app's upload (at most 100 MB, ui/diagnose_state.py) travels
#: base64-coded in one message (4/3 of its size); Bokeh's default, 20 MiB, would end the page's
#: connection on a file over ~15 MB. The page refuses a larger file before reading it.
WEBSOCKET_MAX_BYTES = 150 * 1024 * 1024
#: Most server processes (``--num-procs``): each holds its own copy of the app (~230 MB).
MAX_PROCS = 64


def add_parser(sub) -> None:
    import math

    from .._fields import FieldSpec
    from ._options import number_type, spec_range

    port, threads = FieldSpec(1, 65535, integer=True), FieldSpec(1, math.inf, integer=True)
    procs = FieldSpec(1, MAX_PROCS, integer=True)
    p = sub.add_parser("serve", help="serve the app with panel serve (kernels warmed at start)")
    p.add_argument("--port", type=number_type("port", port), default=PORT, metavar="N",
                   help=f"port, range {spec_range(port)}, default {PORT}")
    p.add_argument("--address", default="localhost", help="address to bind, default %(default)s")
    p.add_argument("--num-threads", type=number_type("num_threads", threads), default=THREADS,
                   metavar="N", help=f"threads for session callbacks (kernels release the GIL), "
                                     f"range {spec_range(threads)}, default {THREADS}")
    p.add_argument("--num-procs", type=number_type("num_procs", procs), default=1, metavar="N",
                   help=f"server processes on one port (panel serve --num-procs; no session "
                        f"affinity: a page may run in two, see README), range "
                        f"{spec_range(procs)}, default 1")
    p.add_argument("--allow-websocket-origin", action="append",
                   help="extra host[:port] allowed to connect (repeatable)")
    p.add_argument("--show", action="store_true", help="open a browser")
    p.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    from ..warmup import compile_bytecode

    compile_bytecode()   # the server imports every module: from .pyc, ~0.15 s sooner

    ui = Path(__file__).resolve().parent.parent / "ui"
    cmd = ["panel", "serve", str(ui / "serve_app.py"),
           "--port", str(args.port), "--address", args.address,
           "--num-threads", str(args.num_threads), "--setup", str(ui / "_setup.py"),
           "--index", "serve_app", "--liveness",
           "--websocket-max-message-size", str(WEBSOCKET_MAX_BYTES)]
    if args.num_procs > 1:
        cmd += ["--num-procs", str(args.num_procs)]
    for origin in args.allow_websocket_origin or []:
        cmd += ["--allow-websocket-origin", origin]
    if args.show:
        cmd.append("--show")
    print(f"bearing-app serve: http://{args.address}:{args.port}/serve_app", file=sys.stderr)
    # `panel serve` in this process, not exec'ed: a second interpreter would start from
    # scratch and import NumPy again (~0.2 s of the server's start)
    from panel.command import main as panel_main

    sys.argv = cmd
    panel_main()
    return 0
