"""Look at the built book the way a reader does: every page in headless Chromium.

The built HTML is served from 127.0.0.1 (a local ``http.server`` on a free
port) and opened in Debian's ``chromium`` through its ``chromium-driver``
(selenium; nothing is downloaded). For every page the check reports

* console errors (``console.error``, script errors, failed loads the browser logs);
* requests that failed (network error or HTTP status >= 400) or that went
  anywhere but the local server (those are also refused by the browser);
* images that did not load;
* TeX left as text (outside code) or a formula MathJax could not typeset;
* markdown table syntax left as text (a paragraph with runs of ``|``);
* widget views (``application/vnd.jupyter.widget-view+json``) that did not render;
* on a 390-pixel-wide viewport: content wider than the page outside a scroll
  container;
* figure labels ``ran-fig-X-Y`` that the scorecard places on a page that lacks them.

It saves a full-page screenshot per page (desktop and 390 px wide) and prints
one chapter to PDF, under the output folder, with an ``index.html`` that shows
all screenshots at once. ``python -m booktools.browser HTML_DIR [OUT_DIR]``
runs it from the command line; ``book_tests/test_browser.py`` runs it in the suite.
"""

from __future__ import annotations

import base64
import concurrent.futures
import contextlib
import functools
import html
import http.server
import json
import re
import shutil
import socket
import threading
import time
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit

__all__ = ["PageReport", "check_book", "find_chromium", "pages_of", "serve"]

DESKTOP = (1280, 900)
NARROW = (390, 844)
PAGE_LOAD_TIMEOUT = 60  # s, per page
SETTLE_TIMEOUT = 30  # s, per page: MathJax typesetting, images, widget views
# s, any one request to chromedriver (selenium's default is none: a browser that
# stops answering would hold the check for ever); above the page and script limits
COMMAND_TIMEOUT = PAGE_LOAD_TIMEOUT + 60
_SOCKET_DEFAULT = threading.Lock()  # check_book starts its browsers from threads
NARROW_SETTLE = 3.0  # s: how long an overflow at the narrow width may take to go away
PDF_PAGE = "ch5/hopf-and-pitchfork.html"  # the chapter printed to PDF
_SKIP_PAGES = {"genindex.html", "search.html"}


@dataclass
class PageReport:
    """What the browser found on one page."""

    page: str
    problems: list[str] = field(default_factory=list)
    tables: int = 0
    figures: int = 0
    formulas: int = 0
    widgets: int = 0
    labels: list[str] = field(default_factory=list)
    seconds: float = 0.0
    scorecard: list[list[str]] | None = field(default=None, repr=False)

    def summary(self) -> str:
        verdict = "ok" if not self.problems else f"{len(self.problems)} problem(s)"
        placed = ""
        if self.scorecard is not None:
            n = sum(1 for _, page in self.scorecard if page not in ("", "-"))
            placed = f", {n} of {len(self.scorecard)} scorecard figures placed on pages"
        return (
            f"{self.page}: {self.tables} tables, {self.figures} figures, "
            f"{self.formulas} formulas, {self.widgets} widgets, "
            f"{len(self.labels)} figure labels{placed}; {verdict} ({self.seconds:.1f} s)"
        )


# ---------------------------------------------------------------- local server


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # no access log on stderr
        pass


@contextlib.contextmanager
def serve(root: str | Path):
    """Serve ``root`` on 127.0.0.1 (a free port) in a thread; yields the base URL."""
    handler = functools.partial(_Quiet, directory=str(root))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    server.daemon_threads = True
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


# ---------------------------------------------------------------- browser


def find_chromium() -> tuple[str, str]:
    """Paths of Debian's chromium and chromedriver (RuntimeError if either is missing)."""
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if not browser or not driver:
        raise RuntimeError(
            "the browser check needs Debian's chromium and chromium-driver "
            "(apt-get install chromium chromium-driver)"
        )
    return browser, driver


def _driver(host: str):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    browser, driver = find_chromium()
    opts = webdriver.ChromeOptions()
    opts.binary_location = browser
    for arg in (
        "--headless=new",
        "--no-sandbox",  # CI runs as root
        "--disable-dev-shm-usage",
        "--disable-gpu",
        "--hide-scrollbars",
        "--no-first-run",
        "--disable-extensions",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--mute-audio",
        f"--window-size={DESKTOP[0]},{DESKTOP[1]}",
        # nothing leaves the machine: every host but the local server is unknown
        f"--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE {host}",
    ):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    # the session request (which starts chromium) takes its limit from the socket
    # default, a process-wide setting: one browser at a time sets and restores it
    with _SOCKET_DEFAULT:
        default = socket.getdefaulttimeout()
        socket.setdefaulttimeout(COMMAND_TIMEOUT)
        try:
            d = webdriver.Chrome(service=Service(executable_path=driver), options=opts)
        finally:
            socket.setdefaulttimeout(default)
    d.command_executor.client_config.timeout = COMMAND_TIMEOUT
    d.set_page_load_timeout(PAGE_LOAD_TIMEOUT)
    d.set_script_timeout(SETTLE_TIMEOUT + 10)
    d.execute_cdp_cmd("Network.enable", {})
    return d


# Runs in the page once it has loaded: waits (bounded) for MathJax, the images
# and the widget views, then reports what a reader would see.
_SETTLE_AND_INSPECT = r"""
const done = arguments[arguments.length - 1];
const timeout = arguments[0] * 1000;
const t0 = Date.now();
const sleep = ms => new Promise(r => setTimeout(r, ms));
const views = () => Array.from(document.querySelectorAll(
  'script[type="application/vnd.jupyter.widget-view+json"]'));
const rendered = s => {
  const p = s.previousElementSibling;
  return !!(p && p.classList.contains('widget-subarea') && p.querySelector('.lm-Widget'));
};
(async () => {
  const notes = [];
  document.querySelectorAll('img[loading="lazy"]').forEach(i => { i.loading = 'eager'; });
  const hasMath = document.querySelector('.math, mjx-container') !== null;
  // MathJax: its script is deferred; wait until it exists, then until it has typeset
  while (hasMath && !(window.MathJax && MathJax.startup && MathJax.startup.promise)) {
    if (Date.now() - t0 > timeout) { notes.push('MathJax did not start'); break; }
    await sleep(100);
  }
  if (hasMath && window.MathJax && MathJax.startup && MathJax.startup.promise) {
    try {
      const left = Math.max(timeout - (Date.now() - t0), 0);
      await Promise.race([MathJax.startup.promise, sleep(left)]);
    } catch (e) { notes.push('MathJax failed: ' + e); }
  }
  // views render from the page's widget state: without it there is nothing to wait for
  const hasState = document.querySelector(
    'script[type="application/vnd.jupyter.widget-state+json"]') !== null;
  while (Array.from(document.images).some(i => !i.complete) ||
         (hasState && !views().every(rendered))) {
    if (Date.now() - t0 > timeout) break;
    await sleep(100);
  }
  await sleep(300);  // let late console messages and requests arrive
  const main = document.querySelector('main') || document.body;
  const visible = el => !!(el.offsetWidth || el.offsetHeight || el.getClientRects().length);
  const imgs = Array.from(main.querySelectorAll('img'));
  const broken = Array.from(document.images)
    .filter(i => !i.complete || i.naturalWidth === 0)
    .map(i => i.getAttribute('src'));
  // text a reader sees, without code, formulas typeset by MathJax and scripts
  const readable = el => {
    const c = el.cloneNode(true);
    c.querySelectorAll('mjx-container, script, style, pre, code, .highlight, textarea')
      .forEach(n => n.remove());
    return c.textContent;
  };
  const rawTex = [];
  const texRe = /\\\(|\\\[|\$\$|\\begin\{|\$[^$\n]*[\\^_{][^$\n]*\$/;
  main.querySelectorAll('p, li, dd, dt, td, th, h1, h2, h3, h4, figcaption, .math')
    .forEach(el => {
      if (el.closest('pre, code, .highlight')) return;
      const own = el.matches('.math') ? el.textContent : readable(el);
      if (el.matches('.math') && el.querySelector('mjx-container')) return;
      if (texRe.test(own)) rawTex.push(own.trim().slice(0, 80));
    });
  const texErrors = Array.from(document.querySelectorAll('mjx-math mjx-merror'))
    .map(e => (e.getAttribute('data-mjx-error') || e.textContent).slice(0, 80))
    .concat(Array.from(document.querySelectorAll('mjx-assistive-mml mtext[mathcolor="red"]'))
      .map(e => 'undefined macro ' + e.textContent.slice(0, 60)));
  const pipes = /\|[^|\n]*\|[^|\n]*\|[^|\n]*\||\|\s*:?-{3,}:?\s*\|/;
  const mdTables = Array.from(main.querySelectorAll('p'))
    .map(readable).filter(t => pipes.test(t)).map(t => t.trim().slice(0, 80));
  const unrendered = views().filter(s => !rendered(s)).map(s => {
    try { return JSON.parse(s.textContent).model_id; } catch (e) { return '?'; }
  });
  const labels = Array.from(document.querySelectorAll('[id^="ran-fig-"]')).map(e => e.id);
  // the scorecard: figure -> page, from its table
  let scorecard = null;
  for (const t of main.querySelectorAll('table')) {
    const head = Array.from(t.querySelectorAll('thead th')).map(h => h.textContent.trim());
    const fi = head.indexOf('figure'), pi = head.indexOf('page');
    if (fi < 0 || pi < 0) continue;
    scorecard = Array.from(t.querySelectorAll('tbody tr')).map(r => {
      const c = r.querySelectorAll('td');
      return [c[fi].textContent.trim(), c[pi].textContent.trim()];
    });
  }
  done({
    notes, broken, rawTex, texErrors, mdTables, unrendered, labels, scorecard,
    tables: main.querySelectorAll('table').length,
    figures: imgs.filter(visible).length,
    formulas: document.querySelectorAll('mjx-container').length,
    widgets: views().length,
  });
})().catch(e => done({error: String(e)}));
"""

# Elements wider than the viewport that sit in no horizontal scroll container
# (only the outermost of them is reported).
_OVERFLOW = r"""
const vw = document.documentElement.clientWidth;
const out = [];
if (document.documentElement.scrollWidth > vw + 1)
  out.push(`the page scrolls sideways (${document.documentElement.scrollWidth} px wide)`);
const main = document.querySelector('main') || document.body;
const flagged = new Set();
const scrolls = a => {
  const ox = getComputedStyle(a).overflowX;
  return (ox === 'auto' || ox === 'scroll') && a.getBoundingClientRect().right <= vw + 1;
};
for (const el of main.querySelectorAll('*')) {
  const r = el.getBoundingClientRect();
  if (r.width === 0 || r.right <= vw + 1) continue;
  if (!el.checkVisibility({checkVisibilityCSS: true})) continue;  // off-canvas sidebars
  let a = el.parentElement, ok = false;
  while (a && a !== document.body) {
    if (flagged.has(a) || scrolls(a)) { ok = true; break; }
    a = a.parentElement;
  }
  if (ok) continue;
  flagged.add(el);
  const cls = typeof el.className === 'string' && el.className
    ? '.' + el.className.split(' ')[0] : '';
  const text = (el.textContent || '').trim().slice(0, 40);
  out.push(`${el.tagName.toLowerCase()}${cls} reaches ${Math.round(r.right)} px, outside a ` +
           `scroll container: ${JSON.stringify(text)}`);
  if (out.length > 6) break;
}
return out;
"""


# Resolves once the page has painted twice after a viewport change (the second
# frame is laid out with the new size), and 100 ms of margin.
_FRAMES = r"""
const done = arguments[arguments.length - 1];
requestAnimationFrame(() => requestAnimationFrame(() => setTimeout(done, 100)));
"""


def _settle(d) -> None:
    """Wait for the layout after a viewport change: two painted frames, then 100 ms."""
    d.execute_async_script(_FRAMES)


def _full_screenshot(d, path: Path, width: int, mobile: bool = False) -> None:
    """The whole page at ``width``: the viewport is made as tall as the page for the shot.

    (``captureBeyondViewport`` instead drops the theme's sticky sidebar and shifts
    the page.) The viewport stays so: the phone-width check sets its own, and the
    next page starts from the default.
    """
    height = d.execute_cdp_cmd("Page.getLayoutMetrics", {})["cssContentSize"]["height"]
    d.execute_cdp_cmd(
        "Emulation.setDeviceMetricsOverride",
        {
            "width": width,
            "height": min(int(height), 30000),
            "deviceScaleFactor": 1,
            "mobile": mobile,
        },
    )
    _settle(d)
    # lossless still; a faster deflate (larger files) saves about 3 s of the book's check
    shot = d.execute_cdp_cmd("Page.captureScreenshot", {"format": "png", "optimizeForSpeed": True})
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(base64.b64decode(shot["data"]))


def _network_problems(d, base: str) -> list[str]:
    """Failed requests and requests off the local server, from the performance log."""
    origin = urlsplit(base).netloc
    urls: dict[str, str] = {}
    out: list[str] = []
    for entry in d.get_log("performance"):
        msg = json.loads(entry["message"])["message"]
        method, p = msg.get("method"), msg.get("params", {})
        if method == "Network.requestWillBeSent":
            url = p["request"]["url"]
            if urlsplit(url).path == "/favicon.ico":  # the browser's own, not the book's
                continue
            urls[p["requestId"]] = url
            parts = urlsplit(url)
            if parts.scheme in ("http", "https", "ws", "wss") and parts.netloc != origin:
                out.append(f"request off the local server: {url}")
        elif method == "Network.responseReceived":
            status = p["response"]["status"]
            if status >= 400 and p["requestId"] in urls:
                out.append(f"HTTP {status}: {p['response']['url']}")
        elif method == "Network.loadingFailed":
            url = urls.get(p["requestId"])
            if url and urlsplit(url).netloc == origin:  # off-server ones are reported above
                out.append(f"request failed ({p.get('errorText', '')}): {url}")
    return sorted(set(out))


def _console_problems(d) -> list[str]:
    return [
        f"console: {e['message'][:200]}"
        for e in d.get_log("browser")
        if e.get("level") == "SEVERE" and "favicon.ico" not in e.get("message", "")
    ]


def _pdf_problems(d, path: Path) -> list[str]:
    """Print the current page as a reader's browser would; check the figures survive."""
    d.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
    try:
        lost = d.execute_script(
            "const m = document.querySelector('main') || document.body;"
            "return Array.from(m.querySelectorAll('img'))"
            ".filter(i => i.naturalWidth > 0 && !(i.offsetWidth && i.offsetHeight))"
            ".map(i => i.getAttribute('src'));"
        )
        shown = d.execute_script(
            "const m = document.querySelector('main') || document.body;"
            "return new Set(Array.from(m.querySelectorAll('img'))"
            ".filter(i => i.naturalWidth > 0 && i.offsetWidth).map(i => i.currentSrc)).size;"
        )
    finally:
        d.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})
    pdf = d.execute_cdp_cmd("Page.printToPDF", {"printBackground": True, "preferCSSPageSize": True})
    data = base64.b64decode(pdf["data"])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    out = [f"print: image hidden in print media: {s}" for s in lost]
    embedded = len(re.findall(rb"/Subtype\s*/Image", data))
    if embedded < shown:
        out.append(f"print: the PDF holds {embedded} images, the page shows {shown}")
    return out


def pages_of(html_dir: str | Path) -> list[str]:
    """The book's pages (relative paths), without the generated index and search pages."""
    root = Path(html_dir)
    return sorted(
        str(p.relative_to(root))
        for p in root.rglob("*.html")
        if not ({"_static", "_sources", "_images"} & set(p.relative_to(root).parts))
        and str(p.relative_to(root)) not in _SKIP_PAGES
        and 'http-equiv="refresh"' not in p.read_text(errors="replace")[:2000].lower()
    )


def _check_page(d, base: str, page: str, out: Path | None, narrow: bool) -> PageReport:
    rep = PageReport(page)
    t0 = time.perf_counter()
    d.get_log("browser")
    d.get_log("performance")
    # the previous page is left first: a viewport change there would lay it out again
    d.get("about:blank")
    d.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    d.get(base + page)
    r = d.execute_async_script(_SETTLE_AND_INSPECT, SETTLE_TIMEOUT)
    if "error" in r:
        rep.problems.append(f"the check's script failed: {r['error']}")
        r = {}
    rep.problems += r.get("notes", [])
    rep.problems += [f"image did not load: {s}" for s in r.get("broken", [])]
    rep.problems += [f"TeX left as text: {s!r}" for s in r.get("rawTex", [])]
    rep.problems += [f"MathJax error: {s!r}" for s in r.get("texErrors", [])]
    rep.problems += [f"markdown table left as text: {s!r}" for s in r.get("mdTables", [])]
    rep.problems += [f"widget view did not render: {m}" for m in r.get("unrendered", [])]
    for key in ("tables", "figures", "formulas", "widgets", "labels"):
        setattr(rep, key, r.get(key, getattr(rep, key)))
    rep.scorecard = r.get("scorecard")
    stem = page.removesuffix(".html")
    if out is not None:
        if page == PDF_PAGE:
            rep.problems += _pdf_problems(d, out / "pdf" / f"{stem.replace('/', '-')}.pdf")
        _full_screenshot(d, out / "screenshots" / f"{stem}.png", DESKTOP[0])
        if not narrow:
            d.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    if narrow:
        w, h = NARROW
        d.execute_cdp_cmd(
            "Emulation.setDeviceMetricsOverride",
            {"width": w, "height": h, "deviceScaleFactor": 1, "mobile": True},
        )
        _settle(d)
        found = d.execute_script(_OVERFLOW)
        # the theme's responsive layout may still be moving (the sidebars leave the
        # screen): only what is still outside after NARROW_SETTLE seconds is a finding
        deadline = time.monotonic() + NARROW_SETTLE
        while found and time.monotonic() < deadline:
            time.sleep(0.25)
            found = d.execute_script(_OVERFLOW)
        rep.problems += [f"at {w} px: {s}" for s in found]
        if out is not None:
            _full_screenshot(d, out / "screenshots" / f"{stem}.{w}px.png", w, mobile=True)
    # what the browser logged meanwhile (at every viewport, and while printing)
    rep.problems += _console_problems(d)
    rep.problems += _network_problems(d, base)
    rep.seconds = time.perf_counter() - t0
    return rep


def _scorecard_problems(reports: dict[str, PageReport], full: bool) -> list[str]:
    sc = reports.get("scorecard.html")
    if sc is None:
        return []
    if not sc.scorecard:
        return ["scorecard.html: no table with 'figure' and 'page' columns"]
    out = []
    for fig, nb in sc.scorecard:
        if nb in ("-", ""):
            continue
        page = re.sub(r"\.(ipynb|md)$", ".html", nb)
        label = "ran-fig-" + fig.replace(".", "-")
        if page in reports:
            if label not in reports[page].labels:
                reports[page].problems.append(f"the scorecard places {label} here; it is not")
        elif full:
            sc.problems.append(f"the scorecard names {page} for Fig. {fig}; no such page")
    return out


def check_book(
    html_dir: str | Path,
    out_dir: str | Path | None = None,
    *,
    pages: list[str] | None = None,
    narrow: bool | Collection[str] = True,
    log=print,
    workers: int = 2,
) -> list[PageReport]:
    """Open every page of the built book in headless Chromium; one report per page.

    ``out_dir`` receives the screenshots (``screenshots/``), the printed chapter
    (``pdf/``) and an ``index.html`` showing them all; None saves nothing.
    ``pages`` limits the check to these pages (relative paths). ``narrow``: check
    every page at the phone width too (True), none (False), or only these pages.
    ``workers`` browsers share the pages.
    """
    html_dir = Path(html_dir)
    todo = pages if pages is not None else pages_of(html_dir)
    if not isinstance(narrow, bool):
        if isinstance(narrow, str):
            raise TypeError(f"narrow: give a set of pages, not the string {narrow!r}")
        narrow = frozenset(narrow)
        if not narrow <= set(todo):
            raise ValueError(f"narrow names pages not checked: {sorted(narrow - set(todo))}")
    out = Path(out_dir) if out_dir is not None else None
    if out is not None and out.exists():
        shutil.rmtree(out)
    found: dict[str, PageReport] = {}

    def check_share(share: list[str]) -> None:
        d = _driver("127.0.0.1")
        try:
            for page in share:
                try:
                    at_narrow = narrow if isinstance(narrow, bool) else page in narrow
                    rep = _check_page(d, base, page, out, at_narrow)
                except Exception as exc:  # a hung or crashed page is a finding, not a crash
                    rep = PageReport(page, [f"the browser failed on the page: {exc!r}"[:300]])
                found[page] = rep
        finally:
            d.quit()

    # one browser per share of the pages, each in a thread (the waiting is Chromium's)
    shares = [todo[k::workers] for k in range(max(1, min(workers, len(todo))))]
    with serve(html_dir) as base, concurrent.futures.ThreadPoolExecutor(len(shares)) as pool:
        for done in [pool.submit(check_share, share) for share in shares]:
            done.result()
    reports = {page: found[page] for page in todo}  # in the book's order
    problems = _scorecard_problems(reports, full=pages is None)
    if problems:
        reports["scorecard.html"].problems += problems
    for rep in reports.values():
        log(rep.summary())
        for p in rep.problems:
            log(f"    {p}")
    if out is not None:
        _contact_sheet(out, list(reports.values()))
    return list(reports.values())


def _contact_sheet(out: Path, reports: list[PageReport]) -> None:
    rows = []
    for rep in reports:
        stem = rep.page.removesuffix(".html")
        shots = "".join(
            f'<a href="{html.escape(p)}"><img src="{html.escape(p)}" loading="lazy"></a>'
            for p in (f"screenshots/{stem}.png", f"screenshots/{stem}.{NARROW[0]}px.png")
            if (out / p).is_file()
        )
        issues = "".join(f"<li>{html.escape(p)}</li>" for p in rep.problems)
        rows.append(
            f"<section><h2>{html.escape(rep.summary())}</h2><ul>{issues}</ul>{shots}</section>"
        )
    pdfs = "".join(
        f'<li><a href="pdf/{p.name}">{p.name}</a></li>' for p in sorted(out.glob("pdf/*.pdf"))
    )
    (out / "index.html").write_text(
        "<!doctype html><meta charset=utf-8><title>browser check</title>"
        "<style>body{font:14px sans-serif} section{margin:1em 0;border-top:1px solid #ccc}"
        "section>a{display:inline-block;height:600px;overflow-y:auto;margin:4px;"
        "border:1px solid #999;vertical-align:top}"
        "section>a:first-of-type img{width:640px} section>a:last-of-type img{width:195px}"
        "h2{font-size:14px}</style>"
        f"<h1>The book in a browser</h1><p>Printed to PDF:</p><ul>{pdfs}</ul>" + "".join(rows),
        encoding="utf-8",
    )


if __name__ == "__main__":  # python -m booktools.browser build/book/_build/html [OUT]
    import sys

    if len(sys.argv) < 2:
        raise SystemExit("usage: python -m booktools.browser HTML_DIR [OUT_DIR]")
    t = time.perf_counter()
    found = check_book(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
    bad = sum(bool(r.problems) for r in found)
    print(f"{len(found)} pages, {bad} with problems, {time.perf_counter() - t:.0f} s")
    raise SystemExit(1 if bad else 0)
