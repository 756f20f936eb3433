#!/usr/bin/env python3
"""Drives one headless Chromium page over --remote-debugging-pipe (the DevTools protocol, CDP),
for heave monitor's browser tests (docs/monitor.md §6). The page stays open through every step,
so what it shows is what its event stream made of it, as in a lab browser.

  page_probe.py CHROMIUM URL PROFILE_DIR TIMEOUT_S STEP...
  steps:  wait:JS        poll until the expression is true (every 0.2 s, up to TIMEOUT_S)
          waitfile:PATH  wait until PATH exists, then as wait: with the expression it holds
          dump:PATH      write document.documentElement.outerHTML to PATH
          shot:PATH      write a PNG screenshot (1280 x 1100) to PATH
Exit 0 when every step passed; 1 (with the page dumped to PROFILE_DIR/timeout.html) when a wait
timed out; 2 for bad usage.
"""
import base64
import json
import os
import subprocess
import sys
import time

POLL_S = 0.2
WIDTH, HEIGHT = 1280, 1100


class Page:
    def __init__(self, chromium, url, profile):
        to_r, self.to_w = os.pipe()  # CDP reads commands on its fd 3 and answers on its fd 4
        self.from_r, from_w = os.pipe()

        def fds():  # via fresh numbers, so neither dup2 clobbers the other pipe
            a, b = os.dup(to_r), os.dup(from_w)
            os.dup2(a, 3)
            os.dup2(b, 4)
            for fd in (a, b, to_r, from_w, self.to_w, self.from_r):
                if fd > 4:
                    os.close(fd)

        flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
                 "--remote-debugging-pipe", f"--user-data-dir={profile}", f"--window-size={WIDTH},{HEIGHT}"]
        self.proc = subprocess.Popen([chromium, *flags, "about:blank"], preexec_fn=fds, close_fds=False,
                                     stdout=subprocess.DEVNULL, stderr=open(os.path.join(profile, "chromium.log"), "w"))
        os.close(to_r)
        os.close(from_w)
        self.next_id = 0
        self.buffer = b""
        target = self.call("Target.createTarget", {"url": url})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": False}, self.session)

    def call(self, method, params, session=None):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        os.write(self.to_w, json.dumps(msg).encode() + b"\0")
        while True:  # answers and events share the pipe, NUL-separated
            while b"\0" not in self.buffer:
                chunk = os.read(self.from_r, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the DevTools pipe")
                self.buffer += chunk
            raw, self.buffer = self.buffer.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]

    def eval(self, expression):
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True}, self.session)
        return r.get("result", {}).get("value")

    def close(self):
        try:
            self.call("Browser.close", {})
        except RuntimeError:
            pass
        self.proc.wait(timeout=10)


def wait(page, expression, timeout_s, profile):
    deadline = time.monotonic() + timeout_s
    while not page.eval(f"(() => {{ try {{ return !!({expression}); }} catch (e) {{ return false; }} }})()"):
        if time.monotonic() > deadline:
            with open(os.path.join(profile, "timeout.html"), "w") as f:
                f.write(page.eval("document.documentElement.outerHTML") or "")
            print(f"page_probe: timed out after {timeout_s} s waiting for: {expression}", file=sys.stderr)
            return False
        time.sleep(POLL_S)
    return True


def main(argv):
    if len(argv) < 6:
        print(__doc__, file=sys.stderr)
        return 2
    chromium, url, profile, timeout_s, steps = argv[1], argv[2], argv[3], float(argv[4]), argv[5:]
    os.makedirs(profile, exist_ok=True)
    page = Page(chromium, url, profile)
    try:
        for step in steps:
            kind, _, arg = step.partition(":")
            if kind == "wait":
                if not wait(page, arg, timeout_s, profile):
                    return 1
            elif kind == "waitfile":
                deadline = time.monotonic() + timeout_s
                while not os.path.exists(arg):
                    if time.monotonic() > deadline:
                        print(f"page_probe: no {arg} after {timeout_s} s", file=sys.stderr)
                        return 1
                    time.sleep(POLL_S)
                with open(arg) as f:
                    if not wait(page, f.read().strip(), timeout_s, profile):
                        return 1
            elif kind == "dump":
                with open(arg, "w") as f:
                    f.write(page.eval("document.documentElement.outerHTML"))
            elif kind == "shot":
                png = page.call("Page.captureScreenshot", {"format": "png"}, page.session)["data"]
                with open(arg, "wb") as f:
                    f.write(base64.b64decode(png))
            else:
                print(f"page_probe: unknown step '{step}' (wait:, waitfile:, dump:, shot:)", file=sys.stderr)
                return 2
            print(f"page_probe: {kind} done", flush=True)
        return 0
    finally:
        page.close()


if __name__ == "__main__":
    sys.exit(main(sys.argv))
