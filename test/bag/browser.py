"""Headless Chromium driven over the DevTools protocol on a pipe (no driver, no network).

Chromium is started with ``--remote-debugging-pipe``: it reads protocol commands on its file
descriptor 3 and writes replies and events on 4, each a JSON object ended by a NUL byte.
:func:`render` opens one page in a fresh profile, waits for its load event and returns what
a test checks: the console errors and uncaught exceptions, every image's load state, and a
full-page screenshot.
"""
from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
"""Debian's chromium package (scripts/setup.sh installs it when missing)."""
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run",
         "--remote-debugging-pipe")
WIDTH_PX = 1200
"""Viewport width of the rendering (CSS px)."""
IMAGES_JS = ("JSON.stringify(Array.from(document.images, i => ({alt: i.alt, "
             "complete: i.complete, width: i.naturalWidth, height: i.naturalHeight})))")


@dataclass
class Page:
    """What a rendered page showed: console errors, images, screenshot, load time."""

    errors: list
    images: list
    screenshot: Path
    load_s: float


class DevTools:
    """One Chromium process and its protocol pipe."""

    def __init__(self, profile_dir: Path, log) -> None:
        commands_read, self._commands = os.pipe()
        self._replies, replies_write = os.pipe()

        def descriptors_3_and_4() -> None:     # in the child, before exec
            high = [fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (commands_read,
                                                                  replies_write)]
            os.dup2(high[0], 3)
            os.dup2(high[1], 4)

        self.process = subprocess.Popen(
            [CHROMIUM, *FLAGS, f"--user-data-dir={profile_dir}", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=log, stderr=log, pass_fds=(3, 4),
            preexec_fn=descriptors_3_and_4)
        os.close(commands_read)
        os.close(replies_write)
        self._buffer = b""
        self._next_id = 0
        self.events: list[dict] = []

    def call(self, method: str, session: str | None = None, timeout_s: float = 30.0,
             **params) -> dict:
        """Send one command and return its result (RuntimeError on a protocol error)."""
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        os.write(self._commands, json.dumps(message).encode() + b"\0")
        reply = self._wait(lambda m: m.get("id") == self._next_id, timeout_s, method)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply["result"]

    def wait_event(self, method: str, timeout_s: float = 30.0) -> dict:
        """Return the first event ``method`` received (kept ones first)."""
        return self._wait(lambda m: m.get("method") == method, timeout_s, method,
                          seen=self.events)

    def _wait(self, wanted, timeout_s: float, what: str, seen=()) -> dict:
        for message in seen:
            if wanted(message):
                return message
        deadline = time.monotonic() + timeout_s
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                message = json.loads(raw)
                if "id" not in message:
                    self.events.append(message)
                if wanted(message):
                    return message
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._replies], [], [], left)[0]:
                raise TimeoutError(f"chromium did not answer {what} in {timeout_s:g} s")
            chunk = os.read(self._replies, 1 << 20)
            if not chunk:
                raise RuntimeError(f"chromium closed its pipe waiting for {what} "
                                   f"(exit code {self.process.poll()})")
            self._buffer += chunk

    def close(self) -> None:
        """Close the browser (and kill it when it does not end in 10 s)."""
        try:
            self.call("Browser.close", timeout_s=5.0)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._commands)
        os.close(self._replies)


def console_errors(events) -> list[str]:
    """Return the console errors, uncaught exceptions and error log entries among events."""
    errors = []
    for event in events:
        params = event.get("params", {})
        if event.get("method") == "Runtime.consoleAPICalled" and \
                params.get("type") in ("error", "assert"):
            errors.append(" ".join(str(a.get("value", a.get("description", "")))
                                   for a in params.get("args", [])))
        elif event.get("method") == "Runtime.exceptionThrown":
            errors.append(params["exceptionDetails"].get("text", "exception"))
        elif event.get("method") == "Log.entryAdded" and \
                params["entry"].get("level") == "error":
            errors.append(params["entry"].get("text", ""))
    return errors


def render(page: Path, out_dir: Path, timeout_s: float = 60.0) -> Page:
    """Open ``page`` in headless Chromium with a fresh profile (removed after) under ``out_dir``.

    Writes ``out_dir/screenshot.png`` (the whole page, WIDTH_PX wide) and
    ``out_dir/chromium.log`` (the browser's own output).
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    profile = out_dir / "profile"
    shutil.rmtree(profile, ignore_errors=True)
    with open(out_dir / "chromium.log", "wb") as log:
        browser = DevTools(profile, log)
        try:
            target = browser.call("Target.createTarget", url="about:blank")["targetId"]
            session = browser.call("Target.attachToTarget", targetId=target,
                                   flatten=True)["sessionId"]
            for domain in ("Page", "Runtime", "Log"):
                browser.call(f"{domain}.enable", session)
            browser.call("Emulation.setDeviceMetricsOverride", session, width=WIDTH_PX,
                         height=900, deviceScaleFactor=1, mobile=False)
            started = time.monotonic()
            browser.call("Page.navigate", session, url=page.resolve().as_uri())
            browser.wait_event("Page.loadEventFired", timeout_s)
            load_s = time.monotonic() - started
            images = json.loads(browser.call("Runtime.evaluate", session,
                                             expression=IMAGES_JS,
                                             returnByValue=True)["result"]["value"])
            size = browser.call("Page.getLayoutMetrics", session)["cssContentSize"]
            shot = browser.call("Page.captureScreenshot", session, format="png",
                                captureBeyondViewport=True,
                                clip={"x": 0, "y": 0, "width": WIDTH_PX,
                                      "height": size["height"], "scale": 1})
            screenshot = out_dir / "screenshot.png"
            screenshot.write_bytes(base64.b64decode(shot["data"]))
            errors = console_errors(browser.events)
        finally:
            browser.close()
            shutil.rmtree(profile, ignore_errors=True)
    return Page(errors, images, screenshot, load_s)
