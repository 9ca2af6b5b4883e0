# SPDX-License-Identifier: MIT
"""The progress display of `pggpm.train`: the library's progress lines
(include/pggpm/experiment/progress.hpp) drawn where the caller is. In a Jupyter notebook
the live line (every active run) is one output area updated in place and each finished
run's line is printed below; on a terminal the live line is redrawn with a carriage
return; elsewhere (a pipe, a log file, CI) only the lines that stay are printed."""

from __future__ import annotations

import sys


def _in_notebook() -> bool:
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    try:
        ip = shell.get_ipython()
    except Exception:
        return False
    return ip is not None and "IPKernelApp" in getattr(ip, "config", {})


class Display:
    """A callable (text, final) for `pggpm.train(progress=...)`."""

    def __init__(self, stream=None):
        self._stream = stream if stream is not None else sys.stderr
        self._notebook = stream is None and _in_notebook()
        isatty = getattr(self._stream, "isatty", None)
        self._terminal = not self._notebook and bool(isatty and isatty())
        self._handle = None
        self._width = 0

    def __call__(self, text: str, final: bool) -> None:
        if self._notebook:
            from IPython.display import display

            if final:
                print(text, flush=True)
            elif self._handle is None:
                self._handle = display(text, display_id=True)
            else:
                self._handle.update(text)
            return
        if not self._terminal:
            if final:
                print(text, file=self._stream, flush=True)
            return
        pad = " " * max(0, self._width - len(text))
        if final:
            self._stream.write("\r" + text + pad + "\n")
            self._width = 0
        else:
            self._stream.write("\r" + text + pad)
            self._width = len(text)
        self._stream.flush()

    def close(self) -> None:
        """Ends a live line left open (an interrupted run)."""
        if self._terminal and self._width:
            self._stream.write("\n")
            self._stream.flush()
            self._width = 0
