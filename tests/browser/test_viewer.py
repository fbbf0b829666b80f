#!/usr/bin/env python3
"""test_viewer.py — `vdbvox view` in a real browser (headless Chromium).

    test_viewer.py VDBVOX_EXE DATA_DIR [--bench [--quick]] [--screenshot PNG] [--res N]

Converts the bunny (bun_zipper.ply) to an .mxo, starts `vdbvox view` on it
(any free port, 2 threads), and drives the page with Selenium through
Debian's chromium and chromium-driver: the canvas shows the model (pixels
differ from the background), a scripted drag changes the view, a mode switch
changes the image, the stats overlay updates, the screenshot endpoint gives
a PNG, and requests without (or with a wrong) token get 403.  Exit 77 (ctest:
skipped) with a message where Chromium, its driver or Selenium is missing.

With --bench it measures instead, through the page's own timing
(window.vdbvoxStats): the time from a drag's first move to the first frame
that shows it, and from the view coming to rest to the full-resolution
frame, over several drags of the 512^3 bunny at 1920x1080 on 2 threads
(--quick: 128^3, 640x360), and prints the benchmark record on stdout for
bench_common.sh's bench_record.
"""
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

SKIP = 77


def log(text):
    print(text, file=sys.stderr, flush=True)


def skip(why):
    log("test_viewer: skipped: " + why)
    if "--bench" in sys.argv:
        print(json.dumps({"preset": "quick" if "--quick" in sys.argv else "full",
                          "skipped": [{"what": "bench_view", "why": why}], "tables": []}))
        sys.exit(0)
    sys.exit(SKIP)


def main():
    args = [a for a in sys.argv[1:]]
    bench = "--bench" in args
    quick = "--quick" in args
    shot = args[args.index("--screenshot") + 1] if "--screenshot" in args else None
    res_arg = int(args[args.index("--res") + 1]) if "--res" in args else None
    positional = [a for i, a in enumerate(args)
                  if not a.startswith("--") and (i == 0 or args[i - 1] not in ("--screenshot", "--res"))]
    if len(positional) < 2:
        log(__doc__)
        return 2
    exe, data = positional[0], positional[1]
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver") or ("/usr/bin/chromedriver" if os.path.exists("/usr/bin/chromedriver") else None)
    if not chromium or not driver_path:
        skip("Debian's chromium and chromium-driver are not installed (scripts/setup.sh installs them)")
    try:
        os.environ.setdefault("SE_OFFLINE", "true")  # Selenium Manager must not try to download anything
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
        from selenium.webdriver.common.action_chains import ActionChains
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support.ui import Select
    except ImportError as e:
        skip(f"selenium is not importable ({e}); scripts/test.sh installs it into build/venv")
    mesh = os.path.join(data, "meshes", "stanford", "bunny", "bun_zipper.ply")
    if not os.path.exists(mesh):
        skip(mesh + " is not present")

    res = res_arg or (128 if (quick or not bench) else 512)
    width, height = (640, 360) if (quick or not bench) else (1920, 1080)
    if shot:
        width, height = 1280, 720
    work = tempfile.mkdtemp(prefix="vdbvox-view-test-")
    server = None
    browser = None
    try:
        volume = os.path.join(work, "bunny.mxo")
        subprocess.run([exe, "convert", mesh, volume, "--res", str(res), "--threads", "2"], check=True,
                       stdout=subprocess.DEVNULL)
        server = subprocess.Popen([exe, "view", volume, "--port", "0", "--threads", "2"], stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True)
        url = None
        deadline = time.time() + 60
        while time.time() < deadline and url is None:
            line = server.stdout.readline()
            if not line:
                break
            if line.strip().startswith("http://"):
                url = line.strip()
        if url is None:
            raise AssertionError("vdbvox view printed no URL: " + server.stderr.read())
        base, token = url.split("/?token=")
        assert base.startswith("http://127.0.0.1:"), "binds to loopback by default: " + url

        # Without the token, or with another, nothing is served.
        for bad in ("/", "/api/info", "/api/frame?eye=1,1,1&target=0,0,0", "/?token=0123456789abcdef0123456789abcdef"):
            try:
                urllib.request.urlopen(base + bad, timeout=10)
                raise AssertionError(bad + ": served without the right token")
            except urllib.error.HTTPError as e:
                assert e.code == 403, f"{bad}: HTTP {e.code}, expected 403"

        options = webdriver.ChromeOptions()
        options.binary_location = chromium
        for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                  f"--window-size={width},{height}", "--force-device-scale-factor=1", "--no-first-run",
                  "--disable-extensions", "--disable-background-networking"):
            options.add_argument(a)
        browser = webdriver.Chrome(service=Service(executable_path=driver_path), options=options)
        browser.set_window_size(width, height)
        browser.get(url)
        # The page, not the window, gets width x height: add the browser's own bars.
        bars = browser.execute_script("return [window.outerWidth - window.innerWidth, window.outerHeight - window.innerHeight]")
        if bars[0] or bars[1]:
            browser.set_window_size(width + bars[0], height + bars[1])
            browser.get(url)

        def stats():
            return browser.execute_script("return window.vdbvoxStats")

        def wait(condition, what, seconds=60):
            end = time.time() + seconds
            while time.time() < end:
                s = stats()
                if s and s.get("error"):
                    raise AssertionError("the page reports: " + s["error"])
                if s and condition(s):
                    return s
                time.sleep(0.02)
            raise AssertionError("timed out waiting for " + what + f": {stats()}")

        def settled(after):
            # A full frame newer than `after` full frames, and nothing wanted.
            return wait(lambda s: s["fullFrames"] > after, "a full-resolution frame")

        s = settled(0)
        canvas = browser.find_element(By.ID, "view")
        pixels_js = """
            const c = document.getElementById('view'), g = c.getContext('2d');
            const d = g.getImageData(0, 0, c.width, c.height).data;
            let h = 0, differ = 0; const bg = [d[0], d[1], d[2]];
            for (let i = 0; i < d.length; i += 4) {
              h = (h * 31 + d[i] * 7 + d[i + 1] * 3 + d[i + 2]) >>> 0;
              if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 24) differ++;
            }
            return [h, differ / (d.length / 4), c.width, c.height];"""
        h0, covered, cw, ch = browser.execute_script(pixels_js)
        log(f"first frame: {cw}x{ch}, {covered * 100:.1f}% of the pixels differ from the corner's colour")
        assert covered > 0.02, f"the canvas shows no model ({covered * 100:.2f}% covered)"

        def drag(dx, steps=8):
            chain = ActionChains(browser).move_to_element(canvas).click_and_hold()
            for _ in range(steps):
                chain.move_by_offset(dx // steps, 0).pause(0.03)
            chain.release().perform()

        full_before = stats()["fullFrames"]
        drag(120)
        settled(full_before)
        h1 = browser.execute_script(pixels_js)[0]
        assert h1 != h0, "a drag did not change the image"
        overlay = browser.find_element(By.ID, "stats").text
        assert "ms render" in overlay and "voxels" in overlay, "the stats overlay shows no figures: " + overlay

        full_before = stats()["fullFrames"]
        Select(browser.find_element(By.ID, "mode")).select_by_value("mip")
        settled(full_before)
        h2 = browser.execute_script(pixels_js)[0]
        assert h2 != h1, "switching to maximum intensity did not change the image"
        overlay2 = browser.find_element(By.ID, "stats").text
        assert overlay2 != overlay, "the stats overlay did not update"
        assert "#" in browser.current_url and "mode=mip" in browser.current_url, \
            "the URL does not carry the view: " + browser.current_url
        full_before = stats()["fullFrames"]
        Select(browser.find_element(By.ID, "mode")).select_by_value("first")
        browser.find_element(By.ID, "shadows").click()
        settled(full_before)

        # The screenshot endpoint: a full-resolution PNG.
        req = base + "/api/screenshot?token=" + token + "&eye=0,0.1,0.5&target=0,0.1,0&w=320&h=180"
        png = urllib.request.urlopen(req, timeout=60).read()
        assert png[:8] == b"\x89PNG\r\n\x1a\n", "the screenshot is not a PNG"

        if shot:
            # The page as a person sees it (the README's picture), with the
            # list of keys open.
            browser.execute_script("document.getElementById('help').classList.remove('hidden')")
            time.sleep(0.3)
            browser.save_screenshot(shot)
            log("page screenshot: " + shot)
            browser.execute_script("document.getElementById('help').classList.add('hidden')")

        if bench:
            # First hit without shadows: the frame the target is about.
            if browser.find_element(By.ID, "shadows").is_selected():
                full_before = stats()["fullFrames"]
                browser.find_element(By.ID, "shadows").click()
                settled(full_before)
            time.sleep(1.0)
            latencies, refines = [], []
            for i in range(3 if quick else 8):
                full_before = stats()["fullFrames"]
                n_lat = len(stats()["dragLatencyMs"])
                n_ref = len(stats()["refineMs"])
                drag(90 if i % 2 == 0 else -90)
                s = settled(full_before)
                time.sleep(0.8)  # let the last full frame land before the next drag
                s = stats()
                # The first frame after the drag began is the reduced one;
                # the full one arrives after the view rests.
                latencies.append(s["dragLatencyMs"][n_lat])
                refines.append(s["refineMs"][-1] if len(s["refineMs"]) > n_ref else None)
            refines = [r for r in refines if r is not None]
            record = {
                "preset": "quick" if quick else "full",
                "settings": {"resolution": res, "window": f"{width}x{height}", "canvas": f"{cw}x{ch}", "threads": 2,
                             "browser": browser.capabilities.get("browserVersion", "?"), "drags": len(latencies)},
                "tables": [{
                    "name": "view",
                    "caption": "vdbvox view in headless Chromium: drag to first frame, rest to full frame (ms)",
                    "columns": ["resolution", "window", "drags", "drag_to_frame_median_ms", "drag_to_frame_max_ms",
                                "refine_median_ms", "refine_max_ms", "full_frame_server_ms", "full_frame_bytes"],
                    "rows": [[res, f"{cw}x{ch}", len(latencies), statistics.median(latencies),
                              max(latencies), statistics.median(refines), max(refines),
                              stats()["lastServerMs"], stats()["lastBytes"]]]}]}
            log(f"drag to frame: median {statistics.median(latencies):.1f} ms, max {max(latencies):.1f} ms; "
                f"rest to full frame: median {statistics.median(refines):.1f} ms, max {max(refines):.1f} ms")
            print(json.dumps(record))
        log("test_viewer: passed")
        return 0
    finally:
        if browser is not None:
            browser.quit()
        if server is not None:
            server.send_signal(2)  # Ctrl-C: a clean shutdown
            try:
                out, err = server.communicate(timeout=20)
                if server.returncode != 0:
                    raise AssertionError(f"vdbvox view exited {server.returncode} on Ctrl-C: {err}")
                assert "stopped after" in out, "vdbvox view did not report its shutdown: " + out
            except subprocess.TimeoutExpired:
                server.kill()
                raise AssertionError("vdbvox view did not stop on Ctrl-C within 20 s")
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
