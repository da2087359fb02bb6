"""A minimal Chrome DevTools Protocol client for the browser test: headless Chromium, one page at a
time, the network requests it made and JavaScript evaluated in it."""

from __future__ import annotations

import json
import re
import subprocess
import time
from pathlib import Path

import websocket  # websocket-client, in the lock with JupyterLab


class Chromium:
    """``with Chromium(binary, profile_dir) as browser: browser.open(url)``."""

    def __init__(self, binary: str, profile_dir: Path):
        self.process = subprocess.Popen(
            [
                binary,
                "--headless=new",
                "--no-sandbox",
                "--disable-gpu",
                f"--user-data-dir={profile_dir}",
                "--remote-debugging-port=0",
                "--host-resolver-rules=MAP * ~NOTFOUND",  # the network is off: any other host fails
            ],
            stderr=subprocess.PIPE,
            text=True,
        )
        for line in self.process.stderr:  # Chromium names its endpoint on standard error
            match = re.search(r"DevTools listening on (ws://\S+)", line)
            if match:
                break
        else:
            raise RuntimeError("Chromium did not start its DevTools endpoint")
        self.socket = websocket.create_connection(match.group(1), timeout=60)
        self.next_id, self.events = 0, []

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc) -> None:
        self.socket.close()
        self.process.terminate()
        self.process.wait(timeout=30)

    def call(self, method: str, session: str | None = None, **params) -> dict:
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        self.socket.send(json.dumps(message))
        while True:
            reply = json.loads(self.socket.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method: str, timeout: float = 60) -> None:
        end = time.monotonic() + timeout
        while not any(e.get("method") == method for e in self.events):
            if time.monotonic() > end:
                raise TimeoutError(method)
            self.events.append(json.loads(self.socket.recv()))

    def open(self, url: str, *, settle_s: float = 3.0) -> tuple[str, list[str]]:
        """Load ``url`` in a new tab; return ``(session, urls requested)`` once the page has loaded and
        ``settle_s`` more seconds have passed (for MathJax to typeset)."""
        self.events = []
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.call("Network.enable", session)
        self.call("Page.enable", session)
        self.call("Page.navigate", session, url=url)
        self.wait_for("Page.loadEventFired")
        time.sleep(settle_s)
        self.call("Runtime.evaluate", session, expression="1")  # collect the events sent meanwhile
        requested = [
            e["params"]["request"]["url"]
            for e in self.events
            if e.get("method") == "Network.requestWillBeSent"
        ]
        return session, requested

    def evaluate(self, session: str, expression: str):
        result = self.call("Runtime.evaluate", session, expression=expression, returnByValue=True)
        return result["result"].get("value")
