"""map.html in a real browser: lslam-run maps a tiny synthetic flight, Debian's headless Chromium
opens the page it wrote (file://, no server, no network), and the test drives it over the DevTools
protocol on a pipe (--remote-debugging-pipe: JSON messages ending in NUL on fds 3 and 4, no
WebSocket or npm package needed). It checks that the console stays free of errors, that the
screenshot shows the map (experiences drawn in their colour), that a real mouse click on an
experience shows its view cell's thumbnail, and that the frame slider moves the platform.
Skipped where Chromium is not installed (tools/install-deps.sh installs it)."""
import base64
import json
import os
import shutil
import subprocess
import zlib

import numpy as np
import pytest

APPS = os.environ["LSLAM_APP_DIR"]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
WIDTH, HEIGHT = 1000, 700


class DevTools:
    """A Chromium started with --remote-debugging-pipe, and one page attached to it."""

    def __init__(self, profile):
        to_browser_r, self._w = os.pipe()
        self._r, from_browser_w = os.pipe()
        # The browser reads commands on fd 3 and writes replies and events on fd 4.
        self._proc = subprocess.Popen(
            [CHROMIUM, "--headless=new", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
             "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--disable-dev-shm-usage",
             f"--user-data-dir={profile}", "about:blank"],
            pass_fds=(3, 4), preexec_fn=lambda: self._child_fds(to_browser_r, from_browser_w),
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer = b""
        self._next_id = 0
        self.events = []
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]

    @staticmethod
    def _child_fds(commands, replies):
        """In the child: the pipe ends on fds 3 and 4 (copied first, so neither overwrites the other)."""
        a, b = os.dup(commands), os.dup(replies)
        os.dup2(a, 3)
        os.dup2(b, 4)

    def _read_message(self):
        while b"\0" not in self._buffer:
            chunk = os.read(self._r, 1 << 16)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, session=None, **params):
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        os.write(self._w, json.dumps(message).encode() + b"\0")
        while True:
            m = self._read_message()
            if m.get("id") == self._next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m["result"]
            self.events.append(m)

    def page(self, method, **params):
        return self.call(method, session=self.session, **params)

    def wait_for(self, method):
        for k, m in enumerate(self.events):
            if m.get("method") == method:
                return self.events.pop(k)
        while True:
            m = self._read_message()
            if m.get("method") == method:
                return m
            self.events.append(m)

    def evaluate(self, expression):
        r = self.page("Runtime.evaluate", expression=expression, returnByValue=True)
        assert "exceptionDetails" not in r, r["exceptionDetails"]
        return r["result"].get("value")

    def errors(self):
        """Console errors and uncaught exceptions the page reported so far."""
        out = []
        for m in self.events:
            p = m.get("params", {})
            if m.get("method") == "Runtime.exceptionThrown":
                out.append(p["exceptionDetails"].get("exception", {}).get("description", str(p)))
            elif m.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(str(p.get("args")))
            elif m.get("method") == "Log.entryAdded" and p["entry"]["level"] == "error":
                out.append(p["entry"]["text"])
        return out

    def close(self):
        try:
            self.call("Browser.close")
        except RuntimeError:
            pass
        self._proc.wait(timeout=30)


def decode_png(data):
    """RGB(A) pixels of an 8-bit PNG, unfiltered by hand (no imaging library needed)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = body
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    w, h = int.from_bytes(header[0:4], "big"), int.from_bytes(header[4:8], "big")
    assert header[8] == 8 and header[9] in (2, 6), "8-bit RGB or RGBA"
    bpp = 3 if header[9] == 2 else 4
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + w * bpp)
    out = np.zeros((h, w * bpp), np.int32)
    for y in range(h):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        up = out[y - 1] if y > 0 else np.zeros(w * bpp, np.int32)
        if f == 0:
            out[y] = line
        elif f == 2:
            out[y] = (line + up) & 255
        else:  # Sub, Average, Paeth depend on the pixel to the left: one pixel at a time
            row = np.zeros(w * bpp, np.int32)
            for x in range(w * bpp):
                a = row[x - bpp] if x >= bpp else 0
                b, c = up[x], (up[x - bpp] if x >= bpp else 0)
                if f == 1:
                    pred = a
                elif f == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                row[x] = (line[x] + pred) & 255
            out[y] = row
    return out.reshape(h, w, bpp)[:, :, :3].astype(np.uint8)


@pytest.fixture(scope="module")
def page_path(tmp_path_factory):
    d = tmp_path_factory.mktemp("viewer")
    run = lambda *a: subprocess.run([f"{APPS}/{a[0]}", "--log-level", "warn", *a[1:]], capture_output=True, text=True)
    r = run("lslam-synth", "--preset", "tiny", "--set", "frames=300", "--out", str(d / "tiny.h5"))
    assert r.returncode == 0, r.stderr
    r = run("lslam-run", "--flight", str(d / "tiny.h5"), "--view-cells", "template", "--out", str(d / "run"))
    assert r.returncode == 0, r.stderr
    r = run("lslam-eval", "--run", str(d / "run"), "--flight", str(d / "tiny.h5"), "--out", str(d / "report"))
    assert r.returncode == 0, r.stderr
    return d / "run" / "map.html"


@pytest.fixture()
def browser(tmp_path):
    if CHROMIUM is None:
        pytest.skip("Debian's chromium is not installed (tools/install-deps.sh installs it)")
    b = DevTools(tmp_path / "profile")
    yield b
    b.close()


def open_page(b, path):
    """Loads `path` at WIDTH x HEIGHT and returns its screenshot."""
    for domain in ("Page", "Runtime", "Log"):
        b.page(f"{domain}.enable")
    b.page("Emulation.setDeviceMetricsOverride", width=WIDTH, height=HEIGHT, deviceScaleFactor=1, mobile=False)
    b.page("Page.navigate", url=path.as_uri())
    b.wait_for("Page.loadEventFired")
    assert b.evaluate("typeof window.lslamViewer") == "object", b.errors()
    shot = decode_png(base64.b64decode(b.page("Page.captureScreenshot", format="png")["data"]))
    assert shot.shape == (HEIGHT, WIDTH, 3)
    return shot


def test_the_map_page_shows_the_map_and_a_clicked_experiences_view(page_path, browser):
    b = browser
    shot = open_page(b, page_path)
    summary = json.loads((page_path.parent / "summary.json").read_text())
    assert b.evaluate("lslamViewer.experiences") == summary["experiences"]
    assert b.evaluate("lslamViewer.frames") == summary["frames"]

    # The experiences' blue (#1565c0) and the links' gray are drawn: a non-blank map.
    blue = np.all(np.abs(shot.astype(int) - [0x15, 0x65, 0xc0]) <= 30, axis=2).sum()
    assert blue >= 5 * summary["experiences"] // 2, f"{blue} blue pixels for {summary['experiences']} experiences"
    assert (shot.min(axis=2) < 200).mean() > 0.005, "mostly blank"

    # A real click on an experience that no other is within 12 px of, on the page.
    pick = b.evaluate("""(() => {
      const n = lslamViewer.experiences, p = [];
      for (let e = 0; e < n; ++e) p.push(lslamViewer.experiencePagePosition(e));
      for (let e = n - 1; e >= 0; --e) {
        if (p.every((q, k) => k === e || Math.hypot(q.x - p[e].x, q.y - p[e].y) > 12)) return {e, x: p[e].x, y: p[e].y};
      }
      return null;
    })()""")
    assert pick is not None, "no experience stands alone on the page"
    assert b.evaluate("lslamViewer.selected()") == -1
    for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
        b.page("Input.dispatchMouseEvent", type=kind, x=pick["x"], y=pick["y"], button="left", clickCount=1)
    assert b.evaluate("lslamViewer.selected()") == pick["e"]
    text = b.evaluate("document.getElementById('selected-text').textContent")
    cell = json.loads((page_path.parent / "map.json").read_text())["experiences"][pick["e"]]["view_cell"]
    assert text.startswith(f"view cell {cell};"), text
    # The thumbnail is a real image the browser decoded.
    r = b.page("Runtime.evaluate", awaitPromise=True, returnByValue=True, expression="""new Promise((done) => {
      const img = document.getElementById('thumbnail');
      if (!img) return done(null);
      const report = () => done([img.naturalWidth, img.naturalHeight]);
      if (img.complete) report(); else img.onload = report;
    })""")
    size = r["result"].get("value")
    assert size is not None and size[0] > 0 and size[1] > 0, size

    # The slider moves the platform to the frame it is set to.
    info = b.evaluate("""(() => {
      const s = document.getElementById('frame');
      s.value = 10;
      s.dispatchEvent(new Event('input'));
      return document.getElementById('frame-info').textContent;
    })()""")
    frames = [json.loads(line) for line in (page_path.parent / "frames.jsonl").read_text().splitlines()]
    assert info.startswith(f"frame 10 of {len(frames)}: experience {frames[10]['experience']},"), info
    assert b.errors() == []


def test_the_reports_page_shows_the_aligned_map(page_path, browser):
    b = browser
    report = page_path.parent.parent / "report"
    shot = open_page(b, report / "maps" / "run.html")
    r = json.loads((report / "report.json").read_text())["runs"][0]
    assert b.evaluate("lslamViewer.frames") == r["frames"]
    assert b.evaluate("lslamViewer.experiences") == 0, "a report's page has the tracks, not the graph"
    # The aligned map's track is drawn in its blue, over the ground truth's green.
    blue = np.all(np.abs(shot.astype(int) - [0x15, 0x65, 0xc0]) <= 30, axis=2).sum()
    green = np.all(np.abs(shot.astype(int) - [0x2e, 0x7d, 0x32]) <= 30, axis=2).sum()
    assert blue > 100 and green > 100, (blue, green)
    assert b.errors() == []
