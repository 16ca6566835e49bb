"""The Diagnose section's file picker: the page checks a file's size before it reads it.

Panel's FileInput reads any file the user picks and sends it base64-coded in one websocket
message; a message over the server's limit (``bearing-app serve``: 150 MiB) ends the page's
connection before the app sees it, so the user would get no message at all. This picker (a
ReactiveHTML ``<input type=file>``, whose model is in Panel's own bundle: nothing extra is
loaded) looks at ``file.size`` first: a file over :attr:`max_bytes` is reported to the server
as its name and size only, which the section says in the page with the limit; a file within it
is read and sent as FileInput would. Each pick is one change of :attr:`pick`: the name, the
size and the data (``None`` when refused) together, numbered so that a repeat is a change.
"""

from __future__ import annotations

import param
from panel.reactive import ReactiveHTML

__all__ = ["SizedFileInput"]


class SizedFileInput(ReactiveHTML):
    """``<input type=file>`` that refuses a file over ``max_bytes`` before reading it."""

    accept = param.String(".csv,.npy,.wav", constant=True)
    max_bytes = param.Integer(100_000_000, bounds=(1, None), constant=True)
    #: The last pick: ``{"name", "bytes", "n", "b64"}``, ``b64`` None for a file refused.
    pick = param.Dict(default={})

    _template = ('<input id="input" type="file" accept="${accept}" '
                 'style="width: 100%; font: inherit" onchange="${script(\'change\')}"></input>')

    # a refused file is cleared from the input (it says "No file chosen", and picking it
    # again is a change again); one taken keeps its name shown, as FileInput does
    _scripts = {"change": """
      const f = input.files[0]
      if (!f) return
      const n = (data.pick.n || 0) + 1
      if (f.size > data.max_bytes) {
        input.value = ''
        data.pick = {name: f.name, bytes: f.size, n: n, b64: null}
        return
      }
      const reader = new FileReader()
      reader.onload = () => {
        const url = reader.result
        data.pick = {name: f.name, bytes: f.size, n: n, b64: url.slice(url.indexOf(',') + 1)}
      }
      reader.onerror = () => {
        input.value = ''
        data.pick = {name: f.name, bytes: f.size, n: n, b64: null, error: String(reader.error)}
      }
      reader.readAsDataURL(f)
    """}

