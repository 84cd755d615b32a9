"""A Chrome timeline trace of one interaction, over a second DevTools connection.

chromedriver starts chromium with a remote-debugging port
(``goog:chromeOptions.debuggerAddress``); this module opens its own WebSocket
to the page's target (``websocket-client``, a dependency of selenium) and runs
``Tracing.start`` / ``Tracing.end`` there, which selenium's
``execute_cdp_cmd`` cannot (the trace arrives as events).

What it answers is what a CPU profile cannot: the main thread's native work
(style recalculation, layout, paint) with its size.  The live test
(tests/test_jupyter_live.py) traces every mouse drag of a slider: the largest
style recalculation after the mouse release, in elements, is how the end of a
noUiSlider drag was found to restyle the whole notebook page
(:data:`ehdob_core.sliders.CURSOR_JS`).
"""
from __future__ import annotations

import itertools
import json
import urllib.request
from collections import Counter

CATEGORIES = ",".join([
    "devtools.timeline", "disabled-by-default-devtools.timeline",
    "disabled-by-default-devtools.timeline.invalidationTracking",
])


class Trace:
    """``with Trace(driver) as tr: ...`` traces the block; then ``tr.events`` and :meth:`summary`."""

    def __init__(self, driver):
        import websocket

        addr = driver.capabilities["goog:chromeOptions"]["debuggerAddress"]
        here = driver.current_url.split("?")[0]
        targets = json.load(urllib.request.urlopen(f"http://{addr}/json", timeout=10))
        target = next(t for t in targets if t["type"] == "page" and t["url"].split("?")[0] == here)
        self._ws = websocket.create_connection(target["webSocketDebuggerUrl"], timeout=60, suppress_origin=True)
        self._ids = itertools.count(1)
        self.events: list[dict] = []

    def _call(self, method: str, params: dict | None = None) -> int:
        i = next(self._ids)
        self._ws.send(json.dumps({"id": i, "method": method, "params": params or {}}))
        return i

    def __enter__(self):
        i = self._call("Tracing.start", {"categories": CATEGORIES, "transferMode": "ReportEvents"})
        while json.loads(self._ws.recv()).get("id") != i:
            pass
        return self

    def __exit__(self, *exc):
        self._call("Tracing.end")
        while True:
            msg = json.loads(self._ws.recv())
            if msg.get("method") == "Tracing.dataCollected":
                self.events += msg["params"]["value"]
            elif msg.get("method") == "Tracing.tracingComplete":
                break
        self._ws.close()
        return False

    def summary(self, after: str = "mouseup") -> dict:
        """The page's main thread from the last ``after`` event on.

        ``restyled``: the largest style recalculation (elements); ``restyle_ms``:
        the time of all of them; ``invalidations``: the most frequent style
        invalidation reasons, with the node they were scheduled on.
        """
        names = {(e["pid"], e["tid"]): e["args"]["name"] for e in self.events
                 if e.get("ph") == "M" and e.get("name") == "thread_name"}
        main = {k for k, v in names.items() if v == "CrRendererMain"}
        starts = [e["ts"] for e in self.events if e.get("name") == "EventDispatch"
                  and e.get("args", {}).get("data", {}).get("type") == after]
        t0 = starts[-1] if starts else 0
        recalcs = [e for e in self.events if e.get("name") == "UpdateLayoutTree" and e.get("ph") == "X"
                   and (e.get("pid"), e.get("tid")) in main and e["ts"] >= t0]
        reasons = Counter()
        for e in self.events:
            if e.get("ts", 0) >= t0 and e.get("name") == "StyleRecalcInvalidationTracking":
                d = e.get("args", {}).get("data", {})
                reasons[f'{d.get("reason")} @ {d.get("nodeName")}'] += 1
        return {"restyled": max((e.get("args", {}).get("elementCount") or 0 for e in recalcs), default=0),
                "restyle_ms": round(sum(e.get("dur", 0) for e in recalcs) / 1e3, 1),
                "invalidations": reasons.most_common(5)}
