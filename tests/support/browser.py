#!/usr/bin/env python3
"""Opens a page in a real browser (headless Chromium, software WebGL) and waits until the Rerun
web viewer has drawn a run: red and blue particles and the grey wall on the screen.

Usage: browser.py URL OUT.png DEADLINE_SECONDS

Prints one JSON line: the page's title, the pixel counts of each colour and how long the drawing
took; exits 0 once the drawing is there, 1 with what the browser reports (title, page text,
console messages, whether WebGL exists) when the deadline passes first. The Wasm viewer takes
20–40 s to compile on two cores, so the page is looked at every two seconds until then.
"""

import base64
import io
import json
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

import websocket
from PIL import Image

# The simulator's palette (src/output/palette.rs).
COLOURS = {"red": (214, 39, 40), "blue": (31, 119, 180), "wall": (150, 150, 150)}
# A drawn particle covers some 50–100 pixels; a few dozen of each colour make a run, not noise.
ENOUGH = {"red": 500, "blue": 500, "wall": 300}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def counts(png):
    image = Image.open(io.BytesIO(png)).convert("RGB")
    found = dict.fromkeys(COLOURS, 0)
    for n, (r, g, b) in image.getcolors(maxcolors=1 << 24):
        for name, (cr, cg, cb) in COLOURS.items():
            if abs(r - cr) <= 12 and abs(g - cg) <= 12 and abs(b - cb) <= 12:
                found[name] += n
    return found


def main():
    url, out, deadline_s = sys.argv[1], sys.argv[2], float(sys.argv[3])
    port = free_port()
    profile = tempfile.mkdtemp(prefix="confine-chromium-")
    browser = subprocess.Popen(
        ["chromium", "--headless=new", "--no-sandbox", "--enable-unsafe-swiftshader",
         "--use-angle=swiftshader", "--window-size=1600,1000", f"--user-data-dir={profile}",
         f"--remote-debugging-port={port}", "about:blank"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    start = time.monotonic()
    try:
        tabs = None
        while tabs is None:
            try:
                tabs = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json"))
            except OSError:
                if time.monotonic() - start > 60:
                    raise SystemExit("chromium never opened its DevTools port")
                time.sleep(0.2)
        page = [t for t in tabs if t["type"] == "page"][0]
        ws = websocket.create_connection(page["webSocketDebuggerUrl"])
        console = []
        counter = [0]

        def call(method, **params):
            counter[0] += 1
            ws.send(json.dumps({"id": counter[0], "method": method, "params": params}))
            while True:
                message = json.loads(ws.recv())
                if message.get("method") == "Runtime.consoleAPICalled":
                    args = message["params"].get("args", [])
                    console.append(" ".join(str(a.get("value", "")) for a in args)[:300])
                if message.get("id") == counter[0]:
                    return message

        def evaluate(expression):
            result = call("Runtime.evaluate", expression=expression)
            return result.get("result", {}).get("result", {}).get("value")

        call("Runtime.enable")
        call("Page.enable")
        call("Page.navigate", url=url)
        while True:
            shot = call("Page.captureScreenshot", format="png")
            seconds = time.monotonic() - start
            if "result" not in shot:
                # The page is still loading and has nothing to capture yet.
                if seconds > deadline_s:
                    print(json.dumps({"error": shot.get("error"), "seconds": seconds}))
                    return 1
                time.sleep(2)
                continue
            png = base64.b64decode(shot["result"]["data"])
            found = counts(png)
            if all(found[k] >= ENOUGH[k] for k in ENOUGH):
                open(out, "wb").write(png)
                print(json.dumps({"title": evaluate("document.title"), "pixels": found,
                                  "seconds": round(seconds, 1)}))
                return 0
            if seconds > deadline_s:
                open(out, "wb").write(png)
                print(json.dumps({
                    "title": evaluate("document.title"),
                    "text": evaluate("document.body.innerText.slice(0, 400)"),
                    "webgl": evaluate(
                        "!!document.createElement('canvas').getContext('webgl2')"),
                    "pixels": found, "console": console[-20:], "seconds": round(seconds, 1)}))
                return 1
            time.sleep(2)
    finally:
        browser.terminate()
        try:
            browser.wait(timeout=10)
        except subprocess.TimeoutExpired:
            browser.kill()
            browser.wait()
        shutil.rmtree(profile, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
