"""A headless Chromium driven over the DevTools protocol (on 127.0.0.1), for looking at Meshcat pages.

Screenshots are taken once the page says it is ready (a JavaScript condition), not after a fixed
wait: a loaded machine then only makes the test slower, never wrong.
"""

from __future__ import annotations

import asyncio
import base64
import io
import json
import shutil
import subprocess
import tempfile
import time
import urllib.request

import numpy as np
import tornado.websocket
from PIL import Image

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
         "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0"]


class Browser:
    """One headless Chromium with one page, driven synchronously."""

    def __init__(self, width: int = 800, height: int = 600) -> None:
        assert CHROMIUM, "Chromium is not installed: apt-get install chromium (see README)"
        self._profile = tempfile.TemporaryDirectory(ignore_cleanup_errors=True)
        self._process = subprocess.Popen([CHROMIUM, *FLAGS, f"--window-size={width},{height}",
                                          f"--user-data-dir={self._profile.name}", "about:blank"],
                                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        self._loop = asyncio.new_event_loop()
        self._id = 0
        self._socket = self._loop.run_until_complete(self._connect())

    async def _connect(self):
        deadline = time.monotonic() + 60
        endpoint = None
        while endpoint is None and time.monotonic() < deadline:
            line = self._process.stderr.readline()
            if "DevTools listening on ws://" in line:
                endpoint = line.split("ws://", 1)[1].split("/", 1)[0]
        assert endpoint, "Chromium did not open its DevTools endpoint"
        with urllib.request.urlopen(f"http://{endpoint}/json") as answer:
            page = next(t for t in json.load(answer) if t["type"] == "page")
        return await tornado.websocket.websocket_connect(page["webSocketDebuggerUrl"], max_message_size=1 << 28)

    def _call(self, method: str, **params) -> dict:
        async def call():
            self._id += 1
            await self._socket.write_message(json.dumps({"id": self._id, "method": method, "params": params}))
            while True:
                message = json.loads(await asyncio.wait_for(self._socket.read_message(), 60))
                if message.get("id") == self._id:
                    assert "error" not in message, message["error"]
                    return message["result"]
        return self._loop.run_until_complete(call())

    def open(self, url: str) -> None:
        self._call("Page.navigate", url=url)

    def evaluate(self, expression: str):
        result = self._call("Runtime.evaluate", expression=expression, returnByValue=True)
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 60.0) -> None:
        """Until the JavaScript `expression` is true (errors count as not yet)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.evaluate(f"(() => {{ try {{ return !!({expression}); }} catch (e) {{ return false; }} }})()"):
                return
            time.sleep(0.25)
        raise AssertionError(f"the page never got to: {expression}")

    def screenshot(self) -> np.ndarray:
        """The page as an RGB array (height, width, 3) of ints."""
        png = base64.b64decode(self._call("Page.captureScreenshot", format="png")["data"])
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)

    def close(self) -> None:
        self._socket.close()
        self._process.terminate()
        self._process.wait(30)
        self._loop.close()
        self._profile.cleanup()

    def __enter__(self) -> "Browser":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
