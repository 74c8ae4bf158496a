"""A lecture's shared session in real Chromium against a real server: a long pause (past
the idle limit, shortened here so the test outlives it several times), a presenter tab
hidden behind slides, a presenter reload and a dropped network: the viewers keep the same
run and code throughout, without reloading.  The code shows large, its QR code decodes to
the link, and an ended viewer page has a box for a new code."""

from __future__ import annotations

import io

import pytest

from pagehelpers import READY, watch

pytestmark = [pytest.mark.browser, pytest.mark.timeout(600)]

IDLE_S = 3.0          # the server's idle limit: the pause below lasts three of them
SETUP = "L=40&eps0=0.2&view=window&acc=preview"

#: what a viewer page knows of the run it shows
VIEWER_JS = """() => { const a = window.crackscope, s = a.started();
  return { runs: a.runs, L: s && s.params.L, watching: a.watching, ready: a.socket.ready,
           frames: a.frames, state: document.getElementById('stat-state').textContent }; }"""


@pytest.fixture(scope="module")
def lecture_server(tmp_path_factory):
    from crackscope.api.settings import Settings
    from crackscope.api.testing import running_server

    settings = Settings(max_live=2, live_idle_s=IDLE_S, share_grace_s=120.0,
                        db_path=tmp_path_factory.mktemp("lecture") / "j.db")
    with running_server(settings) as (url, app):
        yield url, app


def open_page(chromium, url: str, width: int, height: int):
    """A page at its first frame (generous: a loaded machine draws its first late)."""
    page = chromium.new_page(viewport={"width": width, "height": height})
    problems = watch(page)
    page.goto(url, timeout=120_000)
    page.wait_for_function(READY, timeout=120_000)
    return page, problems


def decode_qr(png: bytes) -> str:
    import zxingcpp
    from PIL import Image

    found = zxingcpp.read_barcodes(Image.open(io.BytesIO(png)))
    assert found, "no QR code found in the picture"
    return found[0].text


def share(presenter) -> str:
    presenter.wait_for_function("!document.getElementById('share').disabled", timeout=30_000)
    presenter.click("#share")
    presenter.wait_for_function("window.crackscope.shareCode", timeout=10_000)
    return presenter.evaluate("window.crackscope.shareCode")


def viewers_keep(viewers, code, before):
    """Every viewer still watches ``code``, on the run it had (no new start), and draws."""
    for v, was in zip(viewers, before):
        v.wait_for_function(f"window.crackscope.frames > {was['frames']}", timeout=30_000)
        now = v.evaluate(VIEWER_JS)
        assert now["runs"] == was["runs"] and now["watching"] == code and now["L"] == 40, (was, now)
        assert now["state"] != "ended"


@pytest.mark.parametrize("drop_s", [6, pytest.param(30, marks=pytest.mark.slow)])
def test_viewers_keep_the_run_through_a_pause_a_reload_and_a_network_drop(
        lecture_server, chromium, artifacts, drop_s):
    lecture_server, _ = lecture_server
    presenter, problems = open_page(chromium, f"{lecture_server}/?{SETUP}", 1920, 1080)
    code = share(presenter)
    link = presenter.evaluate("window.crackscope.shareLink")
    assert link.endswith(f"/?watch={code}")
    size = presenter.evaluate("parseFloat(getComputedStyle(document.getElementById('share-code')).fontSize)")
    assert size >= 40, size  # read from the back of the room
    presenter.screenshot(path=str(artifacts / "lecture-presenter-shared-1920x1080.png"))
    assert decode_qr(presenter.locator("#share-qr").screenshot()) == link

    viewers = []
    for w, h in ((1920, 1080), (390, 844)):
        v, more = open_page(chromium, f"{lecture_server}/?watch={code}", w, h)
        problems += more
        v.evaluate("window.__presenter = []; window.crackscope.socket.on('presenter', (m) => window.__presenter.push(m.state))")
        viewers.append(v)
    presenter.wait_for_function("window.crackscope.points().length > 0", timeout=60_000)

    # the presenter's tab hidden (slides in another tab): the shared run goes on
    presenter.evaluate("""() => { Object.defineProperty(document, 'hidden', { value: true, configurable: true });
      document.dispatchEvent(new Event('visibilitychange')); }""")
    t0 = viewers[0].evaluate("window.crackscope.lastStats().t")
    viewers[0].wait_for_function(f"window.crackscope.lastStats().t > {t0} && window.crackscope.lastStats().state === 'running'",
                                 timeout=10_000)
    presenter.evaluate("() => { delete document.hidden; document.dispatchEvent(new Event('visibilitychange')); }")

    # a pause three idle limits long: nothing idles out
    presenter.click("#play")
    for v in viewers:
        v.wait_for_function("window.crackscope.lastStats().state === 'paused'", timeout=10_000)
    before = [v.evaluate(VIEWER_JS) for v in viewers]
    paused_t = viewers[0].evaluate("window.crackscope.lastStats().t")
    viewers[0].wait_for_timeout(3 * IDLE_S * 1000)
    for v, was in zip(viewers, before):
        now = v.evaluate(VIEWER_JS)
        assert now["ready"] and now["runs"] == was["runs"] and now["state"] == "paused", now
        assert v.is_hidden("#cue")  # no "start the crack" on a page that drives nothing
    assert presenter.evaluate("window.crackscope.socket.ready")

    # the presenter reloads: the same run, its code and its points come back, still paused
    points = presenter.evaluate("window.crackscope.points().filter((p) => p.source === 'live').length")
    presenter.reload(timeout=120_000)
    presenter.wait_for_function(READY, timeout=120_000)
    presenter.wait_for_function("window.crackscope.lastStats() && window.crackscope.play.state === 'paused'", timeout=10_000)
    assert presenter.evaluate("window.crackscope.shareCode") == code
    assert presenter.evaluate("window.crackscope.lastStats().t") == paused_t
    assert presenter.evaluate("window.crackscope.points().filter((p) => p.source === 'live').length") == points
    assert "Back in shared session" in presenter.text_content("#message")
    assert presenter.is_hidden("#cue")  # no "start the crack": it ran before the reload
    presenter.click("#play")  # it drives the run again
    for v in viewers:
        v.wait_for_function(f"window.crackscope.lastStats().t > {paused_t}", timeout=10_000)
    viewers_keep(viewers, code, before)
    assert all(v.evaluate("window.__presenter") == ["away", "back"] for v in viewers)

    # the presenter's network drops, then comes back: the run goes on for the viewers
    before = [v.evaluate(VIEWER_JS) for v in viewers]
    presenter.context.set_offline(True)
    presenter.wait_for_timeout(drop_s * 1000)
    viewers_keep(viewers, code, before)  # they never stopped drawing
    presenter.context.set_offline(False)
    presenter.wait_for_function("window.crackscope.socket.ready && window.crackscope.shareCode", timeout=30_000)
    assert presenter.evaluate("window.crackscope.shareCode") == code
    presenter.focus("#eps0")
    presenter.keyboard.press("ArrowRight")  # it drives again: the viewers follow
    eps0 = float(presenter.input_value("#eps0"))
    for v in viewers:
        v.wait_for_function(f"Math.abs(window.crackscope.view.drawnFrame.eps0 - {eps0}) < 1e-6", timeout=15_000)
    viewers_keep(viewers, code, before)
    viewers[1].screenshot(path=str(artifacts / "lecture-viewer-after-drop-390x844.png"))

    # the presenter ends the share: the viewers are told, and get a box for a new code
    presenter.screenshot(path=str(artifacts / "lecture-presenter-after-drop-1920x1080.png"))
    presenter.click("#end-share", timeout=30_000)
    for v in viewers:
        v.wait_for_function("document.getElementById('stat-state').textContent === 'ended'", timeout=10_000)
        assert "presenter ended" in v.text_content("#message")
        assert v.is_visible("#watch-code")
    viewers[0].screenshot(path=str(artifacts / "lecture-viewer-ended-1920x1080.png"))
    presenter.wait_for_function("document.getElementById('share-panel').hidden", timeout=5_000)
    for page in (presenter, *viewers):
        page.close()
    problems = [p for p in problems if "WebSocket" not in p and "ERR_INTERNET_DISCONNECTED" not in p]
    assert not problems, problems


def test_the_link_names_the_servers_lan_address_not_the_loopback_one_typed(lecture_server, chromium):
    """A server on every interface: the teacher typed 127.0.0.1, the link and its QR code name
    the address the class can reach (this test's server listens on loopback only, so the link
    is checked, not opened: tests/api/test_lan.py opens such an address)."""
    from crackscope.api.lan import interface_addresses

    url, app = lecture_server
    lan = interface_addresses()
    if not lan:
        pytest.skip("this machine has no network interface besides loopback")
    app.state.presenters.host = "0.0.0.0"
    try:
        presenter, problems = open_page(chromium, f"{url}/?{SETUP}", 1280, 800)
        code = share(presenter)
        port = url.rsplit(":", 1)[1]
        link = f"http://{lan[0]}:{port}/?watch={code}"
        assert presenter.evaluate("window.crackscope.shareLink") == link
        assert presenter.text_content("#share-note") == ""  # no advice to restart it
        assert decode_qr(presenter.locator("#share-qr").screenshot()) == link
        presenter.click("#end-share")
        presenter.wait_for_function("document.getElementById('share-panel').hidden", timeout=10_000)
        presenter.close()
    finally:
        app.state.presenters.host = "127.0.0.1"
    assert not [p for p in problems if "WebSocket" not in p], problems
