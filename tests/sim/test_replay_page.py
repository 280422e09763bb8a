"""The replay page in a real browser (Debian's chromium and chromedriver,
driven by Selenium): loaded from the file, stepped, played, and read back;
it shows the trace's state and logs no error."""
import json
import os
import shutil
import tempfile
import time

import pytest

from sim_examples import example2  # noqa: F401 - a fixture

CHROMIUM, DRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run",
         "--window-size=1280,900"]


@pytest.fixture(scope="module")
def browser():
    webdriver = pytest.importorskip("selenium.webdriver",
                                    reason="selenium is not installed (the test extra)")
    from selenium.webdriver.chrome.service import Service
    for path in (CHROMIUM, DRIVER):
        if not os.path.exists(path):
            pytest.skip(f"no {path}: apt-get install chromium chromium-driver")
    profile = tempfile.mkdtemp(prefix="gr1kit-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS + [f"--user-data-dir={profile}"]:
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=opts)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


def _text(driver, id_):
    return driver.find_element("id", id_).text


def test_the_replay_page_shows_the_run(browser, example2):
    with open(os.path.join(example2.directory, "trace.jsonl")) as fh:
        rows = [json.loads(line) for line in fh]
    last = rows[-1]["step"]
    browser.get("file://" + os.path.abspath(example2.replay))
    assert browser.title.startswith("gr1kit simulate: example2_classroom")
    assert _text(browser, "status").startswith(f"step 0 of {last} ")
    assert _text(browser, "region") == rows[0]["region"] == "classroom1"

    found = example2.summary["resyntheses"][0]["step"]             # new1, in hall1
    for _ in range(found):
        browser.find_element("id", "next").click()
    assert _text(browser, "status").startswith(f"step {found} of")
    assert _text(browser, "region") == rows[found]["region"]
    assert _text(browser, "goal") == rows[found]["goal_id"]
    assert _text(browser, "value-newClassroom") == "true"
    assert _text(browser, "value-re_synthesize") == "true"
    assert f"step {found}: new1 found in hall1, large" in _text(browser, "events")

    # Jump with the slider to the first step that senses the cone.
    coned = next(r["step"] for r in rows if r["inputs"]["hazardous"])
    tick = next(k for k, x in enumerate(example2.log["ticks"]) if x[4] == coned)
    browser.execute_script(
        "const s = document.getElementById('slider'); s.value = arguments[0];"
        " s.dispatchEvent(new Event('input'));", tick)
    assert _text(browser, "status").startswith(f"step {coned} of")
    assert _text(browser, "value-hazardous") == "true" == _text(browser, "value-flag")

    # Play, then pause: the clock moves on.
    before = _text(browser, "clock")
    browser.find_element("id", "play").click()
    assert _text(browser, "play") == "Pause"
    time.sleep(0.6)
    browser.find_element("id", "play").click()
    assert _text(browser, "play") == "Play" and _text(browser, "clock") != before

    # Something is drawn: the grid's three shades and more.
    colours = browser.execute_script(
        "const c = document.getElementById('map'), d = c.getContext('2d')"
        ".getImageData(0, 0, c.width, c.height).data, seen = new Set();"
        " for (let i = 0; i < d.length; i += 4 * 97) seen.add(d[i] + ',' + d[i+1] + ',' + d[i+2]);"
        " return seen.size;")
    assert colours > 5
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "WARNING")]
    assert not errors, errors
