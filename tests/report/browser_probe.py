#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Does an image of a page move in real time? Drives headless Chromium over the DevTools protocol on a pipe
# (--remote-debugging-pipe: NUL-terminated JSON on file descriptors 3 and 4, no network, no package beyond
# Python's standard library), loads the page, counts its images that loaded and the rows of
# `#failing-targets`, saves a screenshot of the page's top 1280 x 2400 px (GB_SCREENSHOT=FILE), and for each
# CSS selector scrolls its element into view, takes
# screenshots of it (its content box, without the border) INTERVAL seconds apart in real time, decodes the PNGs and counts the pixels that differ
# between consecutive ones (three captures: an animation whose loop is a multiple of INTERVAL would look still
# in two).
#   browser_probe.py CHROMIUM PAGE_FILE PROFILE_DIR INTERVAL SELECTOR...
# prints one JSON object: {"images": [loaded, total], "failing_rows": n,
# "SELECTOR": {"width": w, "height": h, "changed": [n01, n12]}, ...}; exit 1 on any
# failure (GB_ANIMATION_DUMP=PREFIX keeps the captures as PREFIX<k>_<i>.png).
# Used by tests/report/report_cli_test.cpp (the animation plays; a still image's captures do not differ).
import base64
import fcntl
import json
import os
import struct
import subprocess
import sys
import time
import zlib


def decode_png(data):
    """The PNG's rows of pixels, unfiltered (PNG spec sec. 9): 8-bit greyscale, RGB or RGBA, no interlace."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    at, idat, ihdr = 8, b"", None
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        kind, body = data[at + 4:at + 8], data[at + 8:at + 8 + length]
        at += 12 + length
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    width, height, depth, colour, _, _, interlace = ihdr
    assert depth == 8 and interlace == 0 and colour in (0, 2, 6), f"unsupported PNG {ihdr}"
    bpp = {0: 1, 2: 3, 6: 4}[colour]
    raw, stride = zlib.decompress(idat), width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], (prev[i - bpp] if i >= bpp else 0)
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


class Browser:
    def __init__(self, chromium, profile):
        # descriptors above 4, so that moving them to 3 and 4 in the child cannot overwrite one another
        high = lambda fd: (fcntl.fcntl(fd, fcntl.F_DUPFD, 10), os.close(fd))[0]
        to_chrome_r, self.to_chrome = map(high, os.pipe())
        self.from_chrome, from_chrome_w = map(high, os.pipe())
        # the child's descriptors 3 (commands in) and 4 (replies out)
        def fds():
            os.dup2(to_chrome_r, 3)
            os.dup2(from_chrome_w, 4)
        self.proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--remote-debugging-pipe", f"--user-data-dir={profile}", "--window-size=1280,1000",
             "--hide-scrollbars", "about:blank"],
            preexec_fn=fds, pass_fds=(3, 4),
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self.buffer, self.next_id, self.events = b"", 0, []

    def _read(self, deadline):
        while b"\0" not in self.buffer:
            if time.monotonic() > deadline:
                raise TimeoutError("no reply from Chromium")
            chunk = os.read(self.from_chrome, 1 << 16)
            if not chunk:
                raise EOFError("Chromium closed the pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method, params=None, session=None, timeout=20.0):
        self.next_id += 1
        m = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            m["sessionId"] = session
        os.write(self.to_chrome, json.dumps(m).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            r = self._read(deadline)
            if r.get("id") == self.next_id:
                if "error" in r:
                    raise RuntimeError(f"{method}: {r['error']}")
                return r.get("result", {})
            self.events.append(r)

    def wait_event(self, method, timeout=20.0):
        deadline = time.monotonic() + timeout
        while True:
            for i, e in enumerate(self.events):
                if e.get("method") == method:
                    return self.events.pop(i)
            self.events.append(self._read(deadline))

    def close(self):
        try:
            self.send("Browser.close", timeout=5.0)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def main():
    chromium, page, profile, interval, selectors = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), sys.argv[5:]
    b = Browser(chromium, profile)
    try:
        # the window's own tab (a second one would be a background tab, whose animations do not run)
        pages = [t for t in b.send("Target.getTargets")["targetInfos"] if t["type"] == "page"]
        target = pages[0]["targetId"] if pages else b.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        s = b.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        b.send("Page.enable", session=s)
        b.send("Page.bringToFront", session=s)
        b.send("Page.navigate", {"url": "file://" + os.path.abspath(page)}, session=s)
        b.wait_event("Page.loadEventFired")
        out = {}
        value = lambda js: b.send("Runtime.evaluate", {"expression": js, "returnByValue": True}, session=s)["result"].get("value")
        out["images"] = value("[[...document.images].filter(i => i.complete && i.naturalWidth > 0).length,"
                              " document.images.length]")
        out["failing_rows"] = value("document.querySelectorAll('#failing-targets tbody tr').length")
        if os.environ.get("GB_SCREENSHOT"):
            shot = b.send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True,
                                                     "clip": {"x": 0, "y": 0, "width": 1280, "height": 2400, "scale": 1}},
                          session=s)["data"]
            with open(os.environ["GB_SCREENSHOT"], "wb") as f:
                f.write(base64.b64decode(shot))
        for sel in selectors:
            js = ("(() => { const e = document.querySelector(%s); if (!e) return null;"
                  " e.scrollIntoView({block: 'center'}); const r = e.getBoundingClientRect();"
                  " return [r.left + e.clientLeft + window.scrollX, r.top + e.clientTop + window.scrollY,"
                  " e.clientWidth, e.clientHeight,"
                  " e.complete === undefined || e.complete]; })()") % json.dumps(sel)
            rect = value(js)
            if not rect or rect[2] < 1 or rect[3] < 1 or not rect[4]:
                raise RuntimeError(f"{sel}: no such element, or not loaded: {rect}")
            clip = {"x": rect[0], "y": rect[1], "width": rect[2], "height": rect[3], "scale": 1}
            time.sleep(0.3)  # the scroll painted
            shots = []
            for k in range(3):
                if k:
                    time.sleep(interval)
                png = base64.b64decode(b.send("Page.captureScreenshot", {"format": "png", "clip": clip}, session=s)["data"])
                if os.environ.get("GB_ANIMATION_DUMP"):
                    with open(f"{os.environ['GB_ANIMATION_DUMP']}{len(out)}_{k}.png", "wb") as f:
                        f.write(png)
                shots.append(decode_png(png))
            w, h, bpp = shots[0][:3]
            changed = []
            for (_, _, _, a), (_, _, _, c) in zip(shots, shots[1:]):
                changed.append(sum(1 for ra, rc in zip(a, c) for x in range(w)
                                   if ra[x * bpp:(x + 1) * bpp] != rc[x * bpp:(x + 1) * bpp]))
            out[sel] = {"width": w, "height": h, "changed": changed}
        print(json.dumps(out))
    finally:
        b.close()


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # noqa: BLE001 - reported to the test
        print(f"browser_probe: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(1)
