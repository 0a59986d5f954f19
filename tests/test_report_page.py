"""The HTML report: a page in every run folder, the summary page of `toolkit run --all`, the page builder's escaping
and link rules, and these pages and a sweep's loaded in a real headless browser (Debian's chromium, driven through
its DevTools protocol over a pipe: no server, no extra package)."""

from __future__ import annotations

import contextlib
import io
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image
import pytest

import toolkit as tk
import toolkit.scenario as sc
from toolkit import cli
from toolkit.sim import pages, report_page
from toolkit.sim.report_page import RUN_COLUMNS

#: A short planar run with a tiny video: 0.3 s at 10 frames/s, 160×120. The description tests the escaping.
GOOD = """robot = "planar2r"
description = "planar <b>two-link</b> & friends"
[trajectory]
type = "quintic"
q0 = [0.0, 0.5]
q1 = [0.1, 0.6]
duration = 0.3
[controller]
type = "computed_torque"
[outputs]
video = true
fps = 10.0
size = [160, 120]
"""
#: A scenario whose reference leaves the joint range: it fails before its run.
BAD = GOOD.replace("q1 = [0.1, 0.6]", "q1 = [9.0, 0.6]")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


class _Links(HTMLParser):
    """Every href and src of a page, and the text of its table cells."""

    def __init__(self) -> None:
        super().__init__()
        self.targets: list[str] = []
        self.cells: list[str] = []
        self._in_cell = False

    def handle_starttag(self, tag, attrs):
        self.targets += [value for name, value in attrs if name in ("href", "src")]
        self._in_cell = tag == "td" or self._in_cell
        if tag == "td":
            self.cells.append("")

    def handle_endtag(self, tag):
        if tag == "td":
            self._in_cell = False

    def handle_data(self, data):
        if self._in_cell:
            self.cells[-1] += data


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8"))
    return parser


@pytest.fixture(scope="module")
def run_all(tmp_path_factory) -> tuple[Path, int, str]:
    """`toolkit run --all --out OUT` over a failing and a good scenario: (OUT, exit code, stdout)."""
    tmp = tmp_path_factory.mktemp("report")
    paths = []
    for name, text in (("bad", BAD), ("good", GOOD)):
        (tmp / f"{name}.toml").write_text(text)
        paths.append(tmp / f"{name}.toml")
    out = tmp / "out"
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(sc, "scenario_paths", lambda: paths)
        stdout = io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
            code = cli.main(["run", "--all", "--out", str(out)])
    return out, code, stdout.getvalue()


def test_pages_escape_everything_and_link_only_relative_paths():
    page = pages.summary_page("<title>", ["a<", "b"], [[pages.Link("x<script>", "a b/index.html"),
                                                        pages.Marked("<i>bad</i>", "bad")]],
                              subtitle="& more")
    assert "<script>" not in page and "x&lt;script&gt;" in page and "&lt;i&gt;bad&lt;/i&gt;" in page
    assert "<title>&lt;title&gt;</title>" in page and "&amp; more" in page and 'href="a%20b/index.html"' in page
    assert pages.GENERATOR in page
    for bad in ("https://example.com/a.png", "/etc/passwd", "//host/x", "file:///tmp/x", "javascript:alert(1)"):
        with pytest.raises(ValueError, match="a page links only relative paths"):
            pages.Image(bad, "x")
    with pytest.raises(ValueError, match="row 0 of the table has 1 cells for 2 columns"):
        pages.table(["a", "b"], [["only one"]])
    assert pages.number(1000.0) == "1000" and pages.number(2.5e-13) == "2.5e-13" and pages.number(float("nan")) == "–"


def test_write_page_replaces_only_a_page_the_toolkit_wrote(tmp_path):
    first = pages.write_page(tmp_path, pages.page("one"))
    assert pages.write_page(tmp_path, pages.page("two")) == first and "<h1>two</h1>" in first.read_text()
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "index.html").write_text("<html>my own page</html>")
    with pytest.raises(FileExistsError, match="was not written by the toolkit: not replacing it"):
        pages.write_page(mine, pages.page("three"))
    assert (mine / "index.html").read_text() == "<html>my own page</html>"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.html", "mine"]      # no temporary left


def test_a_run_folder_has_a_page_whose_every_link_is_a_file_of_the_folder(run_all):
    out, _, _ = run_all
    folder = out / "good"
    metrics = json.loads((folder / "metrics.json").read_text())
    assert {"index.html", "thumbnail.png", "video.mp4", "tool_error.png"} <= set(metrics["files"])
    assert sorted(metrics["files"]) == sorted(p.name for p in folder.iterdir())
    page = (folder / "index.html").read_text(encoding="utf-8")
    assert "planar &lt;b&gt;two-link&lt;/b&gt; &amp; friends" in page and "<b>" not in page
    parsed = _parse(folder / "index.html")
    assert set(parsed.targets) == set(metrics["files"])             # every file linked, nothing else
    assert f"{metrics['max_tracking_error']:.3g}" in parsed.cells and metrics["provenance"]["model_sha256"] in parsed.cells
    assert matplotlib.image.imread(folder / "thumbnail.png").shape[:2] == (150, 200)   # the video's 4:3, 200 wide


def test_the_status_says_what_went_wrong_and_a_failed_video_is_named_not_embedded(run_all):
    out, _, _ = run_all
    metrics = json.loads((out / "good" / "metrics.json").read_text())
    assert report_page.status(metrics) == pages.Marked("ok", "good")
    violation = {"quantity": "speed", "joint": "elbow", "first": 0.1, "peak": 3.0, "peak_time": 0.2, "limit": 2.0,
                 "unit": "rad/s"}
    warned = {**metrics, "saturated_fraction": 0.25, "limit_violations": [violation]}
    assert report_page.status(warned) == pages.Marked("at the effort limits 25% of the time, 1 limit violation(s)",
                                                      "warn")
    broken = {**warned, "video_error": "RenderError: <no display>",
              "files": [f for f in metrics["files"] if f != "video.mp4"]}
    assert report_page.status(broken) == pages.Marked("video failed", "bad")
    page = report_page.run_page(tk.load_model("planar2r"), broken)
    assert "<video" not in page and "RenderError: &lt;no display&gt;" in page
    assert "<td>elbow</td>" in page and "<td>3 rad/s</td>" in page           # the violations table


def test_run_all_writes_a_summary_page_with_a_row_per_scenario(run_all):
    out, code, stdout = run_all
    assert code == 1                                                  # one scenario failed
    assert f"summary page: {out / 'index.html'}" in stdout
    parsed = _parse(out / "index.html")
    assert parsed.targets == ["good/index.html", "good/index.html", "good/thumbnail.png"]
    assert all((out / target).is_file() for target in parsed.targets)
    cells = parsed.cells
    assert len(cells) == 2 * len(RUN_COLUMNS)                         # two rows
    assert cells[0] == "bad" and cells[3].startswith("failed: ValueError: the reference leaves joint 'shoulder'")
    assert cells[9:13] == ["good", "planar2r", "computed_torque", "ok"]
    good = json.loads((out / "good" / "metrics.json").read_text())
    assert cells[13] == f"{good['max_tracking_error']:.3g}" and cells[15] == f"{good['torque_agreement_mj_inverse']:.3g}"


def test_run_all_leaves_a_page_it_did_not_write_alone_before_any_run(tmp_path, monkeypatch, capsys):
    (tmp_path / "good.toml").write_text(GOOD)
    monkeypatch.setattr(sc, "scenario_paths", lambda: [tmp_path / "good.toml"])
    out = tmp_path / "out"
    out.mkdir()
    (out / "index.html").write_text("my notes")
    assert cli.main(["run", "--all", "--out", str(out)]) == 1
    assert capsys.readouterr().err.strip() == (f"toolkit run: error: {out / 'index.html'} exists and was not written by "
                                               f"the toolkit: not replacing it (move it away, or write into another "
                                               f"folder)")
    assert sorted(p.name for p in out.iterdir()) == ["index.html"] and (out / "index.html").read_text() == "my notes"


#: Start argv[3:] with the pipe ends argv[1], argv[2] as its fds 3 and 4 (a shell cannot name fds above 9).
WIRING = "import os, sys; os.dup2(int(sys.argv[1]), 3); os.dup2(int(sys.argv[2]), 4); os.execv(sys.argv[3], sys.argv[3:])"


class _Chromium:
    """Headless chromium driven through the DevTools protocol on a pipe (``--remote-debugging-pipe``: it reads
    commands on fd 3 and writes answers and events on fd 4, each a JSON text ending in a NUL byte)."""

    FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--remote-debugging-pipe", "--autoplay-policy=no-user-gesture-required")

    def __init__(self, executable: str) -> None:
        self.profile = tempfile.mkdtemp(prefix="chromium-")
        to_browser, self._commands = os.pipe()
        self._answers, from_browser = os.pipe()
        self.process = subprocess.Popen([sys.executable, "-c", WIRING, str(to_browser), str(from_browser), executable,
                                         *self.FLAGS, f"--user-data-dir={self.profile}", "about:blank"],
                                        pass_fds=(to_browser, from_browser), stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser)
        os.close(from_browser)
        self._buffer, self._id, self.messages = b"", 0, []
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.send("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for domain in ("Runtime", "Log", "Page"):
            self.send(f"{domain}.enable", session=self.session)

    def _receive(self, deadline: float) -> None:
        ready, _, _ = select.select([self._answers], [], [], max(0.0, deadline - time.monotonic()))
        if not ready:
            raise TimeoutError("chromium did not answer in time")
        chunk = os.read(self._answers, 1 << 16)
        if not chunk:
            raise EOFError("chromium closed its DevTools pipe")
        self._buffer += chunk
        *whole, self._buffer = self._buffer.split(b"\0")
        self.messages += [json.loads(message) for message in whole]

    def send(self, method: str, *, session: str | None = None, timeout: float = 30.0, **params) -> dict:
        self._id += 1
        message = {"id": self._id, "method": method, "params": params, **({"sessionId": session} if session else {})}
        os.write(self._commands, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            for i, answer in enumerate(self.messages):
                if answer.get("id") == self._id:
                    del self.messages[i]
                    if "error" in answer:
                        raise RuntimeError(f"{method}: {answer['error']}")
                    return answer["result"]
            self._receive(deadline)

    def open(self, path: Path, timeout: float = 30.0) -> None:
        """Load file://path and wait for its load event."""
        self.messages.clear()
        self.send("Page.navigate", session=self.session, url=path.resolve().as_uri())
        deadline = time.monotonic() + timeout
        while not any(m.get("method") == "Page.loadEventFired" for m in self.messages):
            self._receive(deadline)

    def evaluate(self, expression: str) -> object:
        """The value of a JavaScript expression in the page (awaited when it is a promise)."""
        result = self.send("Runtime.evaluate", session=self.session, expression=expression, awaitPromise=True,
                           returnByValue=True)
        assert "exceptionDetails" not in result, result["exceptionDetails"]
        return result["result"]["value"]

    def errors(self) -> list[str]:
        """What the page reported as errors: exceptions, console.error/assert, failed loads (the Log domain)."""
        found = []
        for m in self.messages:
            params = m.get("params", {})
            if m.get("method") == "Runtime.exceptionThrown":
                found.append(params["exceptionDetails"].get("text", "exception"))
            elif m.get("method") == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
                found.append(" ".join(str(a.get("value", a.get("description"))) for a in params.get("args", [])))
            elif m.get("method") == "Log.entryAdded" and params["entry"]["level"] == "error":
                found.append(f"{params['entry'].get('text')} {params['entry'].get('url', '')}")
        return found

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=10.0)
            self.process.wait(timeout=10.0)
        except Exception:
            self.process.kill()
            self.process.wait()
        os.close(self._commands)
        os.close(self._answers)
        shutil.rmtree(self.profile, ignore_errors=True)


#: Every picture of the page decoded (complete, naturalWidth > 0): [src, naturalWidth] of each, after they loaded.
IMAGES = """Promise.all([...document.images].map(img => { img.loading = "eager"; return img.decode().then(
    () => [img.getAttribute("src"), img.naturalWidth], () => [img.getAttribute("src"), 0]); }))"""
#: The video's metadata, then playback to its end: [duration, videoWidth, frames decoded, error code]; each wait ends
#: at the video's error event or after 20 s, so that a video that cannot play answers instead of hanging.
VIDEO = """(async () => { const v = document.querySelector("video");
  const until = event => new Promise(ok => { v.addEventListener(event, ok, {once: true});
                                            v.addEventListener("error", ok, {once: true}); setTimeout(ok, 20000); });
  if (v.readyState < 1 && !v.error) await until("loadedmetadata");
  if (v.error) return [v.duration, v.videoWidth, 0, v.error.code];
  v.loop = false; await v.play(); if (!v.ended) await until("ended");
  return [v.duration, v.videoWidth, v.getVideoPlaybackQuality().totalVideoFrames, v.error && v.error.code]; })()"""


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium here (Debian: apt-get install -y chromium; .ci/run "
                                             "installs it): the report pages are not loaded in a browser")
def test_the_summary_and_report_pages_load_in_a_real_browser(run_all):
    out, _, _ = run_all
    browser = _Chromium(CHROMIUM)
    try:
        browser.open(out / "index.html")
        assert browser.evaluate("document.title") == "toolkit run: summary"
        summary_images = browser.evaluate(IMAGES)
        assert summary_images == [["good/thumbnail.png", 200]]
        assert browser.evaluate("document.querySelectorAll('tbody tr').length") == 2
        assert browser.errors() == []
        browser.open(out / "good" / "index.html")
        images = dict(browser.evaluate(IMAGES))
        assert set(images) == {"tracking.png", "error.png", "torque.png", "tool_error.png"}
        assert all(width > 0 for width in images.values()), images
        duration, width, frames, error = browser.evaluate(VIDEO)
        assert duration == pytest.approx(0.3, abs=0.051) and width == 160 and frames >= 3 and error is None
        assert browser.errors() == []
    finally:
        browser.close()


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium here (Debian: apt-get install -y chromium; .ci/run "
                                             "installs it): the sweep page is not loaded in a browser")
def test_a_sweep_page_and_its_worst_run_load_in_a_real_browser(tmp_path):
    """`toolkit sweep`'s index.html (statistics, gates, one figure per axis, the histogram) and the report of its
    worst run, re-run with plots and video, load without errors; every picture decodes and the video plays."""
    from toolkit.sweep import sweep_from_table

    table = {"name": "payload", "scenario": "ur5_payload",
             "set": {"trajectory.duration": 0.3, "trajectory.q1": [0.3, -1.3, 1.3, -1.4, -1.4, 0.2],
                     "outputs.size": [160, 120], "outputs.fps": 10.0},
             "axes": {"mismatch.payload_mass": [0.0, 1.0, 2.0]}, "gates": {"failures": "== 0"}}
    result = tk.sweep(sweep_from_table(table), jobs=1, out=tmp_path)
    folder = tmp_path / "payload"
    assert result.statistics["failures"] == 0 and (folder / "worst" / "index.html").is_file()
    browser = _Chromium(CHROMIUM)
    try:
        browser.open(folder / "index.html")
        images = dict(browser.evaluate(IMAGES))
        assert set(images) == {p.name for p in folder.glob("*.png")} and len(images) == 2, images
        assert all(width > 0 for width in images.values()), images
        assert browser.evaluate("[...document.links].some(a => a.getAttribute('href') === 'worst/index.html')")
        assert browser.errors() == []
        browser.open(folder / "worst" / "index.html")
        assert all(width > 0 for width in dict(browser.evaluate(IMAGES)).values())
        duration, width, frames, error = browser.evaluate(VIDEO)
        assert duration == pytest.approx(0.3, abs=0.11) and width == 160 and frames >= 2 and error is None
        assert browser.errors() == []
    finally:
        browser.close()
