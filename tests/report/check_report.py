#!/usr/bin/python3
"""Checks a hyperlayout report page in headless Chromium.

    check_report.py OUT_DIR [--scene STEM] [--screenshot PNG] [--chromium PATH]
    check_report.py --self-test [DIR]

Opens file://OUT_DIR/index.html#3d=STEM (STEM: the first figure's scene unless given) and checks
that the page loads with no console error or warning, no uncaught exception and no request outside
OUT_DIR; that the grid has figures and the legend is filled; and that the 3D viewer draws the scene:
its canvas differs from the background in a good share of pixels with several colours, and when the
scene has a "before" pose, switching to it draws something else.

Prints one summary line and exits 0, or prints every problem and exits 1. Chromium (Debian's
package "chromium") is required: without it the check fails. --self-test writes a small hand-made
report (two rooms, Three.js from Debian's libjs-three) into DIR or a temporary folder and checks it.
Standard library only.
"""

import argparse
import base64
import fcntl
import html.parser
import json
import os
import select
import shutil
import signal
import struct
import sys
import tempfile
import time
import urllib.parse
import zlib

READY_TIMEOUT_S = 30  # for the viewer's first frame
COMMAND_TIMEOUT_S = 10  # for any one DevTools reply
WINDOW = (1280, 860)  # [px]

MIN_DRAWN_SHARE = 0.15  # of the canvas's pixels that differ from the background
MIN_COLOURS = 6  # colours (5 bits per channel) that each cover >= COLOUR_SHARE of the canvas
COLOUR_SHARE = 0.001
MIN_POSE_CHANGE = 0.005  # of the pixels that change when switching to "before"
CHANNEL_TOLERANCE = 8  # a pixel differs when one channel differs by more than this

# WebGL with no GPU: ANGLE on SwiftShader, the CPU Vulkan/GL implementation Chromium ships.
# Chromium no longer falls back to it by itself, hence the "unsafe" opt-in (fine for local files).
CHROMIUM_FLAGS = [
    "--headless=new",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--remote-debugging-pipe",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-default-apps",
    "--disable-sync",
    "--mute-audio",
    "--hide-scrollbars",
    "--window-size=%d,%d" % WINDOW,
]

THREE_FILES = {  # Debian's libjs-three -> the report's vendor/ folder
    "/usr/share/javascript/three/build/three.min.js": "three.min.js",
    "/usr/share/javascript/three/examples/js/controls/OrbitControls.js": "OrbitControls.js",
}


class CheckError(Exception):
    """The check cannot go on (no browser, no page, a browser that stopped answering)."""


# ------------------------------------------------------------------------------------------------
# The page and its scenes as files.


class FigureParser(html.parser.HTMLParser):
    """Collects the data-scene attribute of every <figure> that has one, in page order."""

    def __init__(self):
        super().__init__()
        self.scenes = []

    def handle_starttag(self, tag, attrs):
        scene = dict(attrs).get("data-scene")
        if tag == "figure" and scene:
            self.scenes.append(scene)


def scene_stems(index_html):
    """STEMs of the figures' data-scene="scenes/STEM.js", in page order."""
    parser = FigureParser()
    parser.feed(index_html)
    return [os.path.basename(s)[:-3] for s in parser.scenes if s.endswith(".js")]


def read_scene(out_dir, stem):
    """The data of OUT_DIR/scenes/STEM.js, a file holding one call hlScene({...});"""
    path = os.path.join(out_dir, "scenes", stem + ".js")
    with open(path, encoding="utf-8") as f:
        text = f.read().strip()
    if not (text.startswith("hlScene(") and text.endswith(");")):
        raise ValueError("%s is not one hlScene({...}); call" % path)
    return json.loads(text[len("hlScene("):-2])


# ------------------------------------------------------------------------------------------------
# PNG decoding (8-bit RGB or RGBA, not interlaced: what canvas.toDataURL() writes).


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    return b if pb <= pc else c


def unfilter_row(kind, row, prev, bpp):
    """Undoes PNG filter `kind` on `row` (a bytearray, changed in place) given the previous row."""
    n = len(row)
    if kind == 1:
        for i in range(bpp, n):
            row[i] = (row[i] + row[i - bpp]) & 0xFF
    elif kind == 2:
        for i in range(n):
            row[i] = (row[i] + prev[i]) & 0xFF
    elif kind == 3:
        for i in range(n):
            left = row[i - bpp] if i >= bpp else 0
            row[i] = (row[i] + ((left + prev[i]) >> 1)) & 0xFF
    elif kind == 4:
        for i in range(n):
            left = row[i - bpp] if i >= bpp else 0
            upper_left = prev[i - bpp] if i >= bpp else 0
            row[i] = (row[i] + paeth(left, prev[i], upper_left)) & 0xFF
    elif kind != 0:
        raise ValueError("PNG filter type %d" % kind)


def decode_png(data):
    """(width, height, pixels) of PNG bytes `data`; pixels are (r, g, b) tuples, row by row."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, header = 8, [], None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError("PNG depth %d colour type %d interlace %d" % (depth, colour, interlace))
    bpp = 4 if colour == 6 else 3
    raw = zlib.decompress(b"".join(idat))
    stride = width * bpp
    prev = bytearray(stride)
    pixels = []
    for y in range(height):
        start = y * (stride + 1)
        row = bytearray(raw[start + 1:start + 1 + stride])
        unfilter_row(raw[start], row, prev, bpp)
        pixels.extend(zip(row[0::bpp], row[1::bpp], row[2::bpp]))
        prev = row
    return width, height, pixels


def differs(p, q):
    return max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2])) > CHANNEL_TOLERANCE


def image_stats(width, height, pixels):
    """(share of pixels unlike the background, number of colours covering COLOUR_SHARE each).

    The background is the commonest colour on the image's border."""
    border = pixels[:width] + pixels[-width:] + pixels[::width] + pixels[width - 1::width]
    counts = {}
    for p in border:
        counts[p] = counts.get(p, 0) + 1
    background = max(counts, key=counts.get)
    drawn = sum(1 for p in pixels if differs(p, background))
    colours = {}
    for r, g, b in pixels:
        key = (r >> 3, g >> 3, b >> 3)
        colours[key] = colours.get(key, 0) + 1
    common = sum(1 for c in colours.values() if c >= COLOUR_SHARE * len(pixels))
    return drawn / len(pixels), common


def changed_share(a, b):
    """Share of pixels that differ between equally sized pixel lists `a` and `b`."""
    return sum(1 for p, q in zip(a, b) if differs(p, q)) / max(len(a), 1)


# ------------------------------------------------------------------------------------------------
# Chromium over the DevTools pipe: the browser reads commands on its fd 3 and writes replies and
# events on its fd 4, one JSON message per NUL-terminated chunk.


def find_chromium(path):
    found = shutil.which(path) if path else (shutil.which("chromium") or
                                             shutil.which("chromium-browser"))
    if not found:
        raise CheckError("chromium not found%s: it is required for this check; install Debian's "
                         "package (apt-get install chromium) or pass --chromium PATH" %
                         (" at " + path if path else ""))
    return found


def high_fd(fd):
    """`fd` moved to a number above 9 (close-on-exec), clear of the child's 3 and 4."""
    moved = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
    os.close(fd)
    return moved


class Browser:
    """A headless Chromium with one page, driven through the DevTools protocol. Not thread-safe."""

    def __init__(self, chromium, profile_dir, log_path):
        to_browser_r, to_browser_w = map(high_fd, os.pipe())
        from_browser_r, from_browser_w = map(high_fd, os.pipe())
        flags = list(CHROMIUM_FLAGS) + ["--user-data-dir=" + profile_dir]
        if os.geteuid() == 0:
            flags.append("--no-sandbox")  # Chromium's sandbox refuses to run as root
        self.log = open(log_path, "wb")
        devnull = os.open(os.devnull, os.O_RDONLY)
        try:
            # The browser's own pipe ends become its fds 3 and 4; ours stay close-on-exec.
            self.pid = os.posix_spawn(chromium, [chromium] + flags + ["about:blank"], os.environ,
                                      file_actions=[
                                          (os.POSIX_SPAWN_DUP2, devnull, 0),
                                          (os.POSIX_SPAWN_DUP2, self.log.fileno(), 1),
                                          (os.POSIX_SPAWN_DUP2, self.log.fileno(), 2),
                                          (os.POSIX_SPAWN_DUP2, to_browser_r, 3),
                                          (os.POSIX_SPAWN_DUP2, from_browser_w, 4),
                                      ], setpgroup=0)
        finally:
            for fd in (devnull, to_browser_r, from_browser_w):
                os.close(fd)
        self.commands = to_browser_w
        self.replies = from_browser_r
        self.buffer = b""
        self.next_id = 0
        self.session = None
        self.events = []  # (method, params) of the page's events, in arrival order

    def send(self, method, params=None, page=True, timeout=COMMAND_TIMEOUT_S):
        """Result of `method`, sent to the page (or to the browser when page is False)."""
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if page and self.session:
            message["sessionId"] = self.session
        data = json.dumps(message).encode() + b"\0"
        while data:
            data = data[os.write(self.commands, data):]
        deadline = time.monotonic() + timeout
        while True:
            reply = self.read_message(deadline)
            if reply is None:
                raise CheckError("chromium did not answer %s within %d s" % (method, timeout))
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise CheckError("%s: %s" % (method, reply["error"].get("message")))
                return reply.get("result", {})
            if "method" in reply:
                self.events.append((reply["method"], reply.get("params", {})))

    def pump(self, seconds):
        """Collects the events that arrive within `seconds`."""
        deadline = time.monotonic() + seconds
        while True:
            message = self.read_message(deadline)
            if message is None:
                return
            if "method" in message:
                self.events.append((message["method"], message.get("params", {})))

    def read_message(self, deadline):
        """The next message, or None at the deadline. Raises CheckError if the browser is gone."""
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.replies], [], [], left)[0]:
                return None
            chunk = os.read(self.replies, 1 << 20)
            if not chunk:
                raise CheckError("chromium exited before answering; the end of its log:\n" +
                                 (self.log_tail() or "(empty)"))
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def open_page(self):
        target = self.send("Target.createTarget", {"url": "about:blank"}, page=False)
        attached = self.send("Target.attachToTarget",
                             {"targetId": target["targetId"], "flatten": True}, page=False)
        self.session = attached["sessionId"]
        for domain in ("Runtime", "Log", "Network", "Page"):
            self.send(domain + ".enable")

    def evaluate(self, expression):
        """The JSON value of page expression `expression` (promises are awaited)."""
        reply = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                               "awaitPromise": True})
        if "exceptionDetails" in reply:
            details = reply["exceptionDetails"]
            raise CheckError("page expression failed: %s" % (
                details.get("exception", {}).get("description") or details.get("text")))
        return reply["result"].get("value")

    def log_tail(self, lines=15):
        self.log.flush()
        with open(self.log.name, "rb") as f:
            text = f.read().decode(errors="replace").splitlines()
        return "\n".join(text[-lines:])

    def close(self):
        try:
            self.send("Browser.close", page=False, timeout=3)
        except (CheckError, OSError):
            pass
        for fd in (self.commands, self.replies):
            os.close(fd)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            if os.waitpid(self.pid, os.WNOHANG)[0]:
                break
            time.sleep(0.05)
        else:
            os.killpg(self.pid, signal.SIGKILL)  # the process group started for this browser
            os.waitpid(self.pid, 0)
        self.log.close()


# ------------------------------------------------------------------------------------------------
# The check.


def page_problems(events, out_dir):
    """Console errors and warnings, exceptions and outside requests among the page's events, and
    the number of requests seen."""
    problems = []
    requests = 0
    inside = os.path.abspath(out_dir) + os.sep
    for method, params in events:
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "warning",
                                                                          "assert"):
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in
                            params.get("args", []))
            problems.append("console %s: %s" % (params["type"], text))
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            problems.append("uncaught exception: %s (%s:%s)" % (
                details.get("exception", {}).get("description") or details.get("text"),
                details.get("url", "?"), details.get("lineNumber", "?")))
        elif method == "Log.entryAdded" and params["entry"].get("level") in ("error", "warning"):
            entry = params["entry"]
            problems.append("browser log %s: %s %s" % (entry["level"], entry.get("text", ""),
                                                       entry.get("url", "")))
        elif method == "Network.requestWillBeSent":
            url = params["request"]["url"]
            if url.startswith("data:"):
                continue
            requests += 1
            parsed = urllib.parse.urlsplit(url)
            path = os.path.normpath(urllib.parse.unquote(parsed.path))
            if parsed.scheme != "file" or not path.startswith(inside):
                problems.append("request outside the report folder: %s" % url)
        elif method == "Inspector.targetCrashed":
            problems.append("the page crashed")
    return problems, requests


# A PNG of the viewer's canvas as base64, or null when there is none: every k-th pixel of every
# k-th row, k chosen for at most CAPTURE_WIDTH columns (decoding is pure Python).
CAPTURE_WIDTH = 480
CANVAS_PNG = """(() => {
  const canvas = document.querySelector('#viewer canvas');
  if (!canvas) return null;
  const k = Math.max(1, Math.ceil(canvas.width / %d));
  const sample = document.createElement('canvas');
  sample.width = Math.floor(canvas.width / k);
  sample.height = Math.floor(canvas.height / k);
  const context = sample.getContext('2d');
  context.imageSmoothingEnabled = false;
  context.drawImage(canvas, 0, 0, sample.width * k, sample.height * k, 0, 0, sample.width,
    sample.height);
  return sample.toDataURL('image/png').split(',')[1];
})()""" % CAPTURE_WIDTH

# Waits for the viewer: its first frame, or the message it shows instead.
VIEWER_STATE = """(() => ({
  ready: window.hlViewerReady === true,
  state: document.body ? document.body.dataset.viewer || '' : '',
  message: (document.querySelector('#viewer .viewer-message:not([hidden])') || {}).textContent ||
    '',
}))()"""

PAGE_FACTS = """(() => ({
  figures: document.querySelectorAll('.grid figure').length,
  scenes: document.querySelectorAll('.grid figure[data-scene]').length,
  legendText: (document.getElementById('legend') || {textContent: ''}).textContent.trim().length,
  legendSwatches: document.querySelectorAll('#legend svg').length,
  viewerOpen: !!document.getElementById('viewer') && !document.getElementById('viewer').hidden,
  frames: window.hlViewerFrames || 0,
}))()"""

SHOW_POSE = """((pose) => {
  const button = document.querySelector('#viewer button[data-pose="' + pose + '"]');
  if (!button || button.offsetParent === null) return null;
  button.click();
  return {pose: document.getElementById('viewer').dataset.pose, frames: window.hlViewerFrames};
})(%s)"""


def wait_for_viewer(browser):
    """The viewer's state once it is ready or shows an error, else at READY_TIMEOUT_S."""
    deadline = time.monotonic() + READY_TIMEOUT_S
    while True:
        state = browser.evaluate(VIEWER_STATE)
        if state["ready"] or state["state"] == "error" or time.monotonic() > deadline:
            return state
        browser.pump(0.1)


def canvas_pixels(browser):
    png = browser.evaluate(CANVAS_PNG)
    if png is None:
        raise CheckError("the viewer has no canvas")
    return decode_png(base64.b64decode(png))


def check_report(out_dir, stem, chromium, screenshot):
    """Problems found (empty when none) and the summary line."""
    index = os.path.join(out_dir, "index.html")
    if not os.path.isfile(index):
        raise CheckError("%s: no such file" % index)
    with open(index, encoding="utf-8") as f:
        stems = scene_stems(f.read())
    if stem is None:
        if not stems:
            raise CheckError("%s has no figure with a data-scene" % index)
        stem = stems[0]
    scene = read_scene(out_dir, stem)
    chromium = find_chromium(chromium)
    problems = []
    with tempfile.TemporaryDirectory(prefix="check_report.") as scratch:
        browser = Browser(chromium, os.path.join(scratch, "profile"),
                          os.path.join(scratch, "chromium.log"))
        try:
            browser.open_page()
            url = "file://" + urllib.parse.quote(os.path.abspath(index)) + "#3d=" + \
                urllib.parse.quote(stem)
            browser.send("Page.navigate", {"url": url})
            state = wait_for_viewer(browser)
            if not state["ready"]:
                raise CheckError("viewer not ready for scene %s after %d s%s" % (
                    stem, READY_TIMEOUT_S, ": " + state["message"] if state["message"] else ""))
            facts = browser.evaluate(PAGE_FACTS)
            after = canvas_pixels(browser)
            if screenshot:
                shot = browser.send("Page.captureScreenshot", {"format": "png"})
                with open(screenshot, "wb") as f:
                    f.write(base64.b64decode(shot["data"]))
            pose_change = None
            if scene.get("before") is not None:
                pose_change, pose_problems = check_before_pose(browser, after)
                problems += pose_problems
            browser.pump(0.3)  # late console messages
            found, requests = page_problems(browser.events, out_dir)
            problems += found
        finally:
            browser.close()
    drawn, colours = image_stats(*after)
    problems += fact_problems(facts, stem, drawn, colours)
    summary = "report: %d figures, scene %s drew %.0f%% non-background pixels in %d colours" % (
        facts["figures"], stem, 100 * drawn, colours)
    if pose_change is not None:
        summary += ", before pose changed %.0f%%" % (100 * pose_change)
    errors = sum(1 for p in problems if p.startswith(("console", "uncaught", "browser log")))
    outside = sum(1 for p in problems if p.startswith("request outside"))
    summary += ", %d console errors or warnings, %d network requests outside the report " \
        "(%d in all)" % (errors, outside, requests)
    return problems, summary


def check_before_pose(browser, after):
    """Switches the viewer to "before": (share of pixels changed or None, problems)."""
    shown = browser.evaluate(SHOW_POSE % '"before"')
    if shown is None:
        return None, ['the scene has a "before" pose but the viewer shows no "before" button']
    if shown["pose"] != "before":
        return None, ['the "before" button left the viewer in pose %r' % shown["pose"]]
    before = canvas_pixels(browser)
    share = changed_share(after[2], before[2]) if before[:2] == after[:2] else 1.0
    problems = []
    if share < MIN_POSE_CHANGE:
        problems.append('switching to "before" changed only %.2f%% of the pixels' % (100 * share))
    browser.evaluate(SHOW_POSE % '"after"')
    return share, problems


def fact_problems(facts, stem, drawn, colours):
    problems = []
    if facts["figures"] == 0:
        problems.append("the grid has no figures")
    if facts["legendText"] == 0 or facts["legendSwatches"] == 0:
        problems.append("#legend is empty (%d characters, %d swatches)" % (
            facts["legendText"], facts["legendSwatches"]))
    if not facts["viewerOpen"]:
        problems.append("#viewer is hidden after opening #3d=%s" % stem)
    if drawn < MIN_DRAWN_SHARE:
        problems.append("scene %s: only %.1f%% of the canvas differs from the background "
                        "(want %.0f%%)" % (stem, 100 * drawn, 100 * MIN_DRAWN_SHARE))
    if colours < MIN_COLOURS:
        problems.append("scene %s: %d colours on the canvas (want %d)" % (stem, colours,
                                                                           MIN_COLOURS))
    return problems


# ------------------------------------------------------------------------------------------------
# --self-test: a hand-made report folder in the markup the coordinator writes.


def fixture_object(oid, category, group, center, size, theta=0.0, placed=True):
    return {"id": oid, "model": category + "-01", "category": category, "group": group,
            "placed": placed, "center": center, "size": size, "theta": theta}


def fixture_scenes():
    """Two rooms: a rectangular bedroom laid out again (it has "before") and an L-shaped living
    room with an object that was not placed."""
    bedroom = {
        "stem": "bedroom-1", "room": "bedroom-1", "file": "bedroom-1.json", "type": "Bedroom",
        "height": 2.7, "floor": [[0, 0], [4, 0], [4, 3.5], [0, 3.5]],
        "openings": [
            {"id": "door", "kind": "door", "min": [0.4, 0, -0.05], "max": [1.3, 2.05, 0.05]},
            {"id": "window", "kind": "window", "min": [3.95, 0.9, 1.0], "max": [4.05, 2.1, 2.6]},
        ],
        "after": [
            fixture_object("bed", "bed", 0, [2.2, 0.28, 2.45], [1.6, 0.56, 2.0], 3.14159),
            fixture_object("ns1", "nightstand", 0, [1.1, 0.25, 3.25], [0.45, 0.5, 0.4], 3.14159),
            fixture_object("ns2", "nightstand", 0, [3.3, 0.25, 3.25], [0.45, 0.5, 0.4], 3.14159),
            fixture_object("lamp", "lamp", 0, [1.1, 0.7, 3.25], [0.25, 0.4, 0.25], 3.14159),
            fixture_object("wardrobe", "wardrobe", 1, [0.3, 1.0, 1.9], [1.2, 2.0, 0.6], 1.5708),
            fixture_object("desk", "desk", 2, [3.0, 0.38, 0.35], [1.2, 0.76, 0.6]),
            fixture_object("chair", "chair", 2, [3.0, 0.45, 0.95], [0.5, 0.9, 0.5], 3.14159),
            fixture_object("rug", "rug", -1, [2.2, 0.005, 1.3], [1.8, 0.01, 1.2]),
        ],
    }
    moved = {"bed": ([2.0, 0.28, 1.2], 0.0), "wardrobe": ([3.3, 1.0, 3.2], 3.14159),
             "desk": ([0.4, 0.38, 2.2], 1.5708), "chair": ([1.0, 0.45, 2.2], -1.5708)}
    bedroom["before"] = [dict(o, center=moved.get(o["id"], (o["center"],))[0],
                              theta=moved.get(o["id"], (0, o["theta"]))[1])
                         for o in bedroom["after"]]
    living = {
        "stem": "living-2", "room": "living-2", "file": "living-2.json", "type": "LivingRoom",
        "height": 2.8, "floor": [[0, 0], [6, 0], [6, 3], [3, 3], [3, 5], [0, 5]],
        "openings": [
            {"id": "door", "kind": "door", "min": [4.0, 0, 2.95], "max": [4.9, 2.1, 3.05]},
            {"id": "w1", "kind": "window", "min": [1.0, 0.8, -0.05], "max": [2.6, 2.2, 0.05]},
            {"id": "w2", "kind": "window", "min": [-0.05, 1.0, 3.2], "max": [0.05, 2.0, 4.4]},
        ],
        "after": [
            fixture_object("sofa", "sofa", 0, [1.5, 0.4, 4.5], [2.2, 0.8, 0.9], 3.14159),
            fixture_object("table", "coffee_table", 0, [1.5, 0.22, 3.4], [1.1, 0.44, 0.6]),
            fixture_object("tv", "tv_stand", 0, [1.5, 0.25, 2.2], [1.6, 0.5, 0.45]),
            fixture_object("dining", "dining_table", 1, [4.6, 0.38, 1.3], [1.6, 0.76, 0.9]),
            fixture_object("c1", "chair", 1, [4.2, 0.45, 0.6], [0.45, 0.9, 0.45]),
            fixture_object("c2", "chair", 1, [5.0, 0.45, 0.6], [0.45, 0.9, 0.45]),
            fixture_object("c3", "chair", 1, [4.2, 0.45, 2.0], [0.45, 0.9, 0.45], 3.14159),
            fixture_object("c4", "chair", 1, [5.0, 0.45, 2.0], [0.45, 0.9, 0.45], 3.14159),
            fixture_object("shelf", "shelf", -1, [5.8, 0.9, 1.3], [0.35, 1.8, 1.0], -1.5708),
            fixture_object("piano", "piano", -1, [0, 0, 0], [1.5, 1.2, 0.6], placed=False),
        ],
    }
    return [bedroom, living]


def write_fixture(out_dir, report_dir):
    """Writes a report folder for the scenes of fixture_scenes() into `out_dir`."""
    for sub in ("vendor", "scenes", "previews"):
        os.makedirs(os.path.join(out_dir, sub), exist_ok=True)
    for source, name in THREE_FILES.items():
        if not os.path.isfile(source):
            raise CheckError("%s missing: install Debian's libjs-three" % source)
        shutil.copy(source, os.path.join(out_dir, "vendor", name))
    for name in ("report.js", "report.css"):
        shutil.copy(os.path.join(report_dir, name), os.path.join(out_dir, name))
    figures = []
    for scene in fixture_scenes():
        stem = scene["stem"]
        with open(os.path.join(out_dir, "scenes", stem + ".js"), "w") as f:
            f.write("hlScene(%s);\n" % json.dumps(scene))
        with open(os.path.join(out_dir, "previews", stem + ".svg"), "w") as f:
            f.write('<svg xmlns="http://www.w3.org/2000/svg" width="260" height="200"><rect '
                    'width="260" height="200" fill="#f7f4ee" stroke="#333"/></svg>\n')
        figures.append(
            '<figure data-scene="scenes/%s.js" data-room="%s"><a href="previews/%s.svg"><img '
            'loading="lazy" src="previews/%s.svg" alt="%s"></a><figcaption>%s &middot; crowding '
            '0.42 &middot; 0.31 ms <button type="button" class="view3d">3D</button></figcaption>'
            "</figure>" % (stem, scene["room"], stem, stem, scene["room"], scene["room"]))
    figures.append('<figure><figcaption class="error">broken-3: floor: fewer than 3 points'
                   "</figcaption></figure>")
    with open(os.path.join(out_dir, "index.html"), "w") as f:
        f.write('<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
                '<title>fixture</title>\n<link rel="stylesheet" href="report.css">\n</head>\n'
                '<body>\n<h1>fixture</h1>\n<h2>Layouts</h2>\n<div class="grid">\n%s\n</div>\n'
                '<div id="legend"></div>\n<div id="viewer" hidden></div>\n'
                '<script src="vendor/three.min.js"></script>\n'
                '<script src="vendor/OrbitControls.js"></script>\n'
                '<script src="report.js"></script>\n</body>\n</html>\n' % "\n".join(figures))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out_dir", nargs="?", help="the report folder (holds index.html)")
    parser.add_argument("--scene", help="STEM of the scene to open (default: the first figure's)")
    parser.add_argument("--screenshot", help="write a PNG of the page with the viewer open")
    parser.add_argument("--chromium", help="the Chromium binary (default: chromium on PATH)")
    parser.add_argument("--self-test", action="store_true",
                        help="write a hand-made report into OUT_DIR (default: a temporary "
                        "folder) and check it")
    args = parser.parse_args()
    if not args.self_test and not args.out_dir:
        parser.error("OUT_DIR is required (or --self-test)")
    try:
        if args.self_test:
            report_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                      "report")
            with tempfile.TemporaryDirectory(prefix="report-fixture.") as scratch:
                out_dir = args.out_dir or scratch
                write_fixture(out_dir, report_dir)
                problems, summary = check_report(out_dir, args.scene, args.chromium,
                                                 args.screenshot)
        else:
            problems, summary = check_report(args.out_dir, args.scene, args.chromium,
                                             args.screenshot)
    except (CheckError, OSError, ValueError) as e:
        print("report check failed: %s" % e)
        return 1
    if problems:
        print("report check failed: %s" % summary)
        for p in problems:
            print("  " + p)
        return 1
    print(summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
