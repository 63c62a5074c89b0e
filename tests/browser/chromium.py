"""Headless Chromium driven over the DevTools protocol, with the Python standard library alone.

Chromium talks the protocol over a pair of pipes (--remote-debugging-pipe: it reads commands
from file descriptor 3 and writes answers and events on 4, each message JSON ending in a NUL
byte), so no WebSocket client, no npm package and no open port are needed. WebGL runs on
SwiftShader, Chromium's software renderer (no GPU on CI machines).

    with Browser() as browser:
        page = browser.open("file:///.../level.html", width=1280, height=720)
        page.evaluate("gbspViewer.state()")
        page.screenshot()            # PNG bytes
        page.errors                  # console errors, exceptions, failed or blocked requests
        page.requests                # every URL the page asked for
"""
import base64
import json
import os
import select
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--mute-audio", "--hide-scrollbars",
    "--disable-extensions", "--disable-default-apps", "--no-default-browser-check",
]


def find_chromium():
    """The Chromium binary (CHROMIUM overrides), or None."""
    for name in [os.environ.get("CHROMIUM", ""), "chromium", "chromium-browser", "google-chrome"]:
        if name and shutil.which(name):
            return shutil.which(name)
    return None


class ProtocolError(Exception):
    pass


class Browser:
    def __init__(self, binary=None, timeout=60):
        self.binary = binary or find_chromium()
        if not self.binary:
            raise FileNotFoundError("no chromium")
        self.timeout = timeout
        self.profile = tempfile.mkdtemp(prefix="gbsp-chromium-")
        commands_read, self._commands = os.pipe()  # we write, Chromium reads (its fd 3)
        self._answers, answers_write = os.pipe()   # Chromium writes (its fd 4), we read

        def child_fds():
            os.dup2(commands_read, 3)
            os.dup2(answers_write, 4)

        self.log = open(os.path.join(self.profile, "chromium.log"), "w")
        self.process = subprocess.Popen(
            [self.binary, *FLAGS, f"--user-data-dir={self.profile}", "--remote-debugging-pipe", "about:blank"],
            preexec_fn=child_fds, pass_fds=(3, 4), stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log)
        os.close(commands_read)
        os.close(answers_write)
        self._buffer = b""
        self._next = 0
        self._events = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        if self.process.poll() is None:
            try:
                self.send("Browser.close")
                self.process.wait(timeout=10)
            except Exception:
                self.process.kill()
                self.process.wait()
        for fd in (self._commands, self._answers):
            try:
                os.close(fd)
            except OSError:
                pass
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)

    def _post(self, method, params=None, session=None):
        self._next += 1
        message = {"id": self._next, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        data = json.dumps(message).encode() + b"\0"
        while data:
            data = data[os.write(self._commands, data):]
        return self._next

    def _receive(self, deadline):
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer from chromium")
            ready, _, _ = select.select([self._answers], [], [], left)
            if ready:
                chunk = os.read(self._answers, 1 << 20)
                if not chunk:
                    raise ProtocolError("chromium closed the pipe (see its log: " + self.log.name + ")")
                self._buffer += chunk
        message, _, self._buffer = self._buffer.partition(b"\0")
        return json.loads(message)

    def send(self, method, params=None, session=None, timeout=None):
        """Sends a command and waits for its answer; events that arrive meanwhile are kept."""
        ident = self._post(method, params, session)
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            message = self._receive(deadline)
            if message.get("id") == ident:
                if "error" in message:
                    raise ProtocolError(f"{method}: {message['error']}")
                return message.get("result", {})
            self._events.append(message)

    def wait_event(self, method, session, timeout=None):
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            for i, event in enumerate(self._events):
                if event.get("method") == method and event.get("sessionId") == session:
                    return self._events.pop(i)
            self._events.append(self._receive(deadline))

    def events(self, session):
        """The events of a session so far (taken out of the queue)."""
        taken = [e for e in self._events if e.get("sessionId") == session]
        self._events = [e for e in self._events if e.get("sessionId") != session]
        return taken

    def open(self, url, width=1280, height=720, before_load=None):
        """A new tab showing `url`, once its load event fired. `before_load`: a script run in
        the page before any of its own."""
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        page = Page(self, session, target)
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.send(f"{domain}.enable", None, session)
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}, session)
        if before_load:
            self.send("Page.addScriptToEvaluateOnNewDocument", {"source": before_load}, session)
        self.send("Page.navigate", {"url": url}, session)
        self.wait_event("Page.loadEventFired", session)
        return page


class Page:
    def __init__(self, browser, session, target):
        self.browser = browser
        self.session = session
        self.target = target
        self.errors = []
        self.requests = []

    def collect(self):
        """Console errors, exceptions, failed loads and the requests made, from the events."""
        for event in self.browser.events(self.session):
            method, params = event.get("method"), event.get("params", {})
            if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
                texts = [a.get("value", a.get("description", "")) for a in params.get("args", [])]
                self.errors.append("console." + params["type"] + ": " + " ".join(map(str, texts)))
            elif method == "Runtime.exceptionThrown":
                details = params.get("exceptionDetails", {})
                text = details.get("exception", {}).get("description") or details.get("text", "")
                self.errors.append("exception: " + text)
            elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
                entry = params["entry"]
                self.errors.append(f"log ({entry.get('source')}): {entry.get('text')} {entry.get('url', '')}")
            elif method == "Network.requestWillBeSent":
                self.requests.append(params.get("request", {}).get("url", ""))
            elif method == "Network.loadingFailed":
                self.errors.append("request failed: " + params.get("errorText", "") + " " +
                                   params.get("blockedReason", ""))

    def send(self, method, params=None, timeout=None):
        return self.browser.send(method, params, self.session, timeout)

    def evaluate(self, expression, timeout=None):
        """The value of a JavaScript expression (JSON-serializable); a thrown error raises."""
        result = self.send("Runtime.evaluate",
                           {"expression": expression, "returnByValue": True, "awaitPromise": True}, timeout)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            raise ProtocolError("evaluate: " + (details.get("exception", {}).get("description") or details.get("text")))
        return result.get("result", {}).get("value")

    def screenshot(self):
        """A PNG of the page as shown. optimizeForSpeed: Chromium then filters every row with
        "up", which decode_png undoes quickly."""
        return base64.b64decode(self.send("Page.captureScreenshot", {"format": "png", "optimizeForSpeed": True})["data"])

    def click(self, x, y):
        for kind in ("mousePressed", "mouseReleased"):
            self.send("Input.dispatchMouseEvent",
                      {"type": kind, "x": x, "y": y, "button": "left", "buttons": 1 if kind == "mousePressed" else 0,
                       "clickCount": 1})

    def close(self):
        self.browser.send("Target.closeTarget", {"targetId": self.target})


def decode_png(data):
    """(width, height, channels, rows): an 8-bit RGB or RGBA, non-interlaced PNG (what Chromium
    writes), each row a bytes object of width × channels."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    at, idat, header = 8, b"", None
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        at += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError(f"unsupported PNG (depth {depth}, colour type {colour}, interlace {interlace})")
    channels = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    low, high = int.from_bytes(b"\x7f" * stride, "big"), int.from_bytes(b"\x80" * stride, "big")
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if kind == 0:
            rows.append(bytes(line))
            previous = line
            continue
        if kind == 2:
            # Bytewise sums modulo 256 of the line and the one above, all at once: the low seven
            # bits of each byte add without a carry out of the byte, the high bit is an xor.
            a, b = int.from_bytes(line, "big"), int.from_bytes(previous, "big")
            line = bytearray((((a & low) + (b & low)) ^ ((a ^ b) & high)).to_bytes(stride, "big"))
            rows.append(bytes(line))
            previous = line
            continue
        for i in range(stride):
            left = line[i - channels] if i >= channels else 0
            up = previous[i]
            corner = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + left) & 255
            elif kind == 2:
                line[i] = (line[i] + up) & 255
            elif kind == 3:
                line[i] = (line[i] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                line[i] = (line[i] + (left if pa <= pb and pa <= pc else up if pb <= pc else corner)) & 255
        rows.append(bytes(line))
        previous = line
    return width, height, channels, rows


def viewer_screenshot(build, map_path, out, width, height, calls):
    """Compiles `map_path` with the build's bspc, writes its viewer page with bspinfo --html,
    runs each JavaScript call of `calls` on the page once the viewer is ready (a camera, an
    order) and writes the page's picture to `out` (PNG). Exits naming the page's errors."""
    name = os.path.splitext(os.path.basename(map_path))[0]
    with tempfile.TemporaryDirectory() as work:
        gbsp, html = os.path.join(work, name + ".gbsp"), os.path.join(work, name + ".html")
        subprocess.run([os.path.join(build, "tools", "bspc"), map_path, "-o", gbsp, "-q"], check=True)
        subprocess.run([os.path.join(build, "tools", "bspinfo"), gbsp, "--html", html, "-q"], check=True)
        with Browser() as browser:
            page = browser.open("file://" + html, width, height)
            page.evaluate("gbspViewerReady.then(() => true)")
            for call in calls:
                page.evaluate(call)
            png = page.screenshot()
            page.collect()
            if page.errors:
                sys.exit("screenshot: " + "; ".join(page.errors))
    with open(out, "wb") as f:
        f.write(png)
    print(f"screenshot: wrote {out} ({len(png)} bytes)")
