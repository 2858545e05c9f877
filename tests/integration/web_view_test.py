"""The web view in a real browser: siloflowd with --http and a local worker on loopback (free
ports), two short jobs submitted with the CLI, and headless Chromium driven by Selenium.

Checks what a physicist sees: the queue lists the jobs and its progress updates without a reload;
a running job's block chart grows; the finished run is in the runs table with the Q the CLI
reports, and a filter narrows the table; an owner named <script>...</script> and a label with markup are shown as text;
the API refuses a missing token and names a bad filter; the page logs no JavaScript error; the
server stops cleanly with a live stream open. A screenshot of each page is written to
$SILOFLOW_SCREENSHOTS.

Run by ctest with SILOFLOWD and SILOFLOW_CLI naming the binaries.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest
import urllib.error
import urllib.request

from selenium import webdriver
from selenium.common.exceptions import NoAlertPresentException
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from waiting import wait_for  # noqa: E402  (tests/waiting.py)

SCRIPT_OWNER = "<script>alert(1)</script>"
SCRIPT_LABEL = "fig. 2b <img src=x onerror=alert(2)> <script>alert(3)</script>"
# Small runs in a 3 cm silo, reinjected. The first (1500 beads) measures blocks for some ten
# seconds, so that the job's page sees it run: with 500 beads it could finish before the page had
# loaded on a fast machine, and the chart then never grew. The second (500 beads) is short.
LONG_JOB = "--width 3cm --radius 0.4cm --beads 1500 --reinject --blocks 14 --block-size 20 " \
           "--settle-time 0.05s"
SHORT_JOB = "--width 3cm --radius 0.5cm --beads 500 --reinject --blocks 3 --block-size 20 " \
            "--settle-time 0.05s"


class WebViewTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="siloflow_web_")
        cls.shots = os.environ.get("SILOFLOW_SCREENSHOTS", cls.dir)
        os.makedirs(cls.shots, exist_ok=True)
        tokens = os.path.join(cls.dir, "tokens.txt")
        with open(tokens, "w") as f:
            f.write(f"tok-ana ana user\ntok-x {SCRIPT_OWNER} user\ntok-w w1 worker\n")
        os.chmod(tokens, 0o600)
        cls.log = open(os.path.join(cls.dir, "server.log"), "w+")
        cls.server = subprocess.Popen(
            [os.environ["SILOFLOWD"], "--listen", "127.0.0.1:0", "--http", "127.0.0.1:0",
             "--db", os.path.join(cls.dir, "runs.sqlite"), "--tokens", tokens,
             "--local-workers", "1"],
            stdout=cls.log, stderr=subprocess.STDOUT)

        def addresses():
            cls.log.seek(0)
            text = cls.log.read()
            grpc = re.search(r"listening on (127\.0\.0\.1:\d+)", text)
            web = re.search(r"web view on (http://127\.0\.0\.1:\d+)/", text)
            return (grpc.group(1), web.group(1)) if grpc and web else None

        try:
            cls.address, cls.base = wait_for(addresses, 10, "siloflowd to listen")
        except AssertionError:
            cls.tearDownClass()
            raise
        options = Options()
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1280,860"):
            options.add_argument(arg)
        options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
        cls.browser = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
        cls.browser.set_page_load_timeout(30)

    @classmethod
    def tearDownClass(cls):
        browser = getattr(cls, "browser", None)
        if browser is not None:
            browser.quit()
        if cls.server.poll() is None:
            cls.server.send_signal(signal.SIGTERM)
            try:
                cls.server.wait(timeout=15)
            except subprocess.TimeoutExpired:
                cls.server.kill()
        cls.log.close()
        if not os.environ.get("SILOFLOW_KEEP_TEST_DIRS"):
            shutil.rmtree(cls.dir, ignore_errors=True)

    # --- helpers ---------------------------------------------------------------------------
    def cli(self, args, token="tok-ana", more=()):
        env = dict(os.environ, SILOFLOW_SERVER=self.address, SILOFLOW_TOKEN=token)
        out = subprocess.run([os.environ["SILOFLOW_CLI"], *args.split(), *more], env=env,
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        return out.stdout

    def api(self, path, token="tok-ana"):
        request = urllib.request.Request(self.base + path)
        if token:
            request.add_header("Authorization", "Bearer " + token)
        try:
            with urllib.request.urlopen(request, timeout=15) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())

    def open(self, path):
        self.browser.get(self.base + path)
        WebDriverWait(self.browser, 15).until(
            lambda b: b.execute_script("return document.readyState") == "complete")

    def shot(self, name):
        self.browser.save_screenshot(os.path.join(self.shots, f"{name}.png"))

    def text_of(self, selector):
        return self.browser.execute_script(
            "const e = document.querySelector(arguments[0]); return e ? e.innerText : ''",
            selector)

    def job_row_text(self, job, cell=None):
        # Read in one script: the live table replaces its rows as events arrive.
        selector = f"tr[data-job='{job}']" + (f" td:nth-child({cell})" if cell else "")
        return self.browser.execute_script(
            "const e = document.querySelector(arguments[0]); return e ? e.innerText : ''",
            selector)

    def severe_browser_logs(self):
        return [e for e in self.browser.get_log("browser") if e["level"] == "SEVERE"]

    # --- the test, in the order a user meets the page ----------------------------------------
    def test_the_lab_window(self):
        # The API: no token, no data; a bad filter named; a token signs in.
        self.assertEqual(self.api("/api/jobs", token=None)[0], 401)
        self.assertEqual(self.api("/api/session", token=None), (200, {"user": None}))
        status, body = self.api("/api/runs?radius=abc")
        self.assertEqual(status, 400)
        self.assertIn("--radius", body["error"])

        self.open("/")
        self.shot("login")
        self.browser.find_element(By.ID, "token").send_keys("tok-ana")
        self.browser.find_element(By.CSS_SELECTOR, "form.login button").click()
        WebDriverWait(self.browser, 10).until(lambda b: b.find_elements(By.TAG_NAME, "h1")
                                              and "Queue" in b.find_element(By.TAG_NAME, "h1").text)
        self.browser.execute_script("window.notReloaded = true")

        long_job = re.search(r"job (\d+)", self.cli("submit " + LONG_JOB)).group(1)
        short_job = re.search(r"job (\d+)", self.cli("submit " + SHORT_JOB, token="tok-x",
                                                more=["--label", SCRIPT_LABEL])).group(1)
        # A new job reloads the list in place (no page load): both show, and the running one's
        # progress changes while the page stays.
        wait_for(lambda: self.job_row_text(long_job) and self.job_row_text(short_job), 20,
                 "both jobs in the queue")
        first = wait_for(lambda: "blocks" in self.job_row_text(long_job) and
                         self.job_row_text(long_job), 60, "the long job's progress")
        wait_for(lambda: self.job_row_text(long_job) != first, 30, "the progress to change")
        self.assertTrue(self.browser.execute_script("return window.notReloaded === true"),
                        "the queue updated without a reload")
        self.assertEqual(self.job_row_text(short_job, cell=2), SCRIPT_OWNER,
                         "a <script> owner is shown as text")
        self.assertEqual(self.job_row_text(short_job, cell=3), SCRIPT_LABEL,
                         "a label with markup is shown as text")
        self.assertFalse(self.browser.find_elements(By.CSS_SELECTOR, "#queue img"),
                         "no element was made from the label")
        self.shot("queue")

        # The running job's page: its block chart grows without a reload.
        self.open(f"/jobs/{long_job}")
        self.browser.execute_script("window.notReloaded = true")
        count = ("const c = window.Chart && Chart.getChart('blocks-chart');"
                 "return c ? c.data.datasets[0].data.length : -1")
        wait_for(lambda: self.browser.execute_script(count) >= 1, 60, "a first block")
        before = self.browser.execute_script(count)
        wait_for(lambda: self.browser.execute_script(count) > before, 60, "another block")
        self.assertTrue(self.browser.execute_script("return window.notReloaded === true"))
        self.shot("job")

        # Both finish; the runs table has the CLI's Q, and a filter narrows it.
        wait_for(lambda: all(j["state"] == "succeeded"
                             for j in self.api("/api/jobs")[1]["jobs"]), 180, "both jobs to finish")
        runs = json.loads(self.cli("runs --json"))
        self.assertEqual(len(runs), 2)
        self.open("/runs")
        wait_for(lambda: self.browser.find_elements(By.CSS_SELECTOR, "#runs tbody tr"), 10, "rows")
        table = self.text_of("#runs")
        for run in runs:
            q = run["flow_rate_mean_beads_per_s"]
            shown = f"{q:.4g}"  # the page's 4 significant digits of the CLI's number
            self.assertIn(shown, table, f"run {run['run_id']}'s Q {q} as the CLI reports it")
        self.assertIn(SCRIPT_OWNER, table)
        self.shot("runs")
        radius = self.browser.find_element(By.CSS_SELECTOR, "form.filters input[name='radius']")
        radius.send_keys("0.4cm")
        self.browser.find_element(By.CSS_SELECTOR, "form.filters button").click()
        wait_for(lambda: "1 runs match" in self.text_of("#runs-count"), 10, "the filter")
        self.assertIn("radius=0.4cm", self.browser.current_url, "the filter is in the URL")
        self.assertEqual(len(self.browser.find_elements(By.CSS_SELECTOR, "#runs tbody tr")), 1)

        # A run's page and the figures draw (their charts exist); the export downloads.
        long_run = [r for r in runs if abs(r["orifice_radius_cm"] - 0.4) < 1e-9][0]["run_id"]
        self.open(f"/runs/{long_run}")
        wait_for(lambda: len(self.browser.find_elements(By.CSS_SELECTOR, "canvas")) >= 4, 10,
                 "the run's charts")
        # Whether its flow was steady, as the CLI's row says (14 blocks: their halves compared).
        row = [r for r in runs if r["run_id"] == long_run][0]
        steady = self.text_of("#run-steady")
        self.assertTrue(steady.startswith("yes" if row["steady_flow"] else "NO"), steady)
        self.shot("run")
        self.browser.set_window_size(390, 844)  # a phone
        self.browser.refresh()
        wait_for(lambda: len(self.browser.find_elements(By.CSS_SELECTOR, "canvas")) >= 4, 10,
                 "the run's charts on a phone")
        self.shot("run-phone")
        self.browser.set_window_size(1280, 860)
        status, _ = self.api(f"/api/runs/{long_run}")
        self.assertEqual(status, 200)
        with urllib.request.urlopen(urllib.request.Request(
                f"{self.base}/api/runs/{long_run}/blocks.csv",
                headers={"Authorization": "Bearer tok-ana"}), timeout=15) as r:
            lines = r.read().decode().splitlines()
        self.assertEqual(lines[0], "run_id,index,t_start_s,t_end_s,rate_beads_per_s")
        self.assertEqual(len(lines), 1 + 14)
        self.open("/figures")
        wait_for(lambda: len(self.browser.find_elements(By.CSS_SELECTOR, "canvas")) >= 5, 10,
                 "the figures")
        self.shot("figures")

        with self.assertRaises(NoAlertPresentException):
            self.browser.switch_to.alert.text
        self.assertEqual(self.severe_browser_logs(), [], "the page logged errors")

        # A live stream is open (the figures page keeps one): SIGTERM still stops the server.
        self.server.send_signal(signal.SIGTERM)
        self.assertEqual(self.server.wait(timeout=15), 0)


class WebViewRefusalsTest(unittest.TestCase):
    """A --http siloflowd cannot serve is refused at start, with the reason, before it serves."""

    def start(self, http):
        d = tempfile.mkdtemp(prefix="siloflow_web_bad_")
        self.addCleanup(shutil.rmtree, d, True)
        with open(f"{d}/tokens.txt", "w") as f:
            f.write("tok-ana ana user\n")
        os.chmod(f"{d}/tokens.txt", 0o600)
        return subprocess.run([os.environ["SILOFLOWD"], "--listen", "127.0.0.1:0", "--http", http,
                               "--db", f"{d}/runs.sqlite", "--tokens", f"{d}/tokens.txt"],
                              capture_output=True, text=True, timeout=30)

    def test_an_address_that_is_not_host_port(self):
        r = self.start("127.0.0.1:notaport")
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("--http: '127.0.0.1:notaport' is not HOST:PORT", r.stderr)

    def test_plain_text_on_an_address_other_hosts_reach(self):
        r = self.start("0.0.0.0:0")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--http 0.0.0.0:0 is reachable from other hosts", r.stderr)


class WebViewTlsTest(unittest.TestCase):
    """With --tls-cert the view is HTTPS only, and its cookie is Secure."""

    def test_serves_https_with_the_servers_certificate(self):
        d = tempfile.mkdtemp(prefix="siloflow_web_tls_")
        try:
            subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout",
                            f"{d}/key.pem", "-out", f"{d}/cert.pem", "-days", "1", "-subj",
                            "/CN=localhost", "-addext", "subjectAltName=IP:127.0.0.1"],
                           check=True, capture_output=True)
            with open(f"{d}/tokens.txt", "w") as f:
                f.write("tok-ana ana user\n")
            os.chmod(f"{d}/tokens.txt", 0o600)
            with open(f"{d}/server.log", "w+") as log:
                server = subprocess.Popen(
                    [os.environ["SILOFLOWD"], "--listen", "127.0.0.1:0", "--http", "127.0.0.1:0",
                     "--db", f"{d}/runs.sqlite", "--tokens", f"{d}/tokens.txt",
                     "--tls-cert", f"{d}/cert.pem", "--tls-key", f"{d}/key.pem"],
                    stdout=log, stderr=subprocess.STDOUT)
                try:
                    def port():
                        log.seek(0)
                        m = re.search(r"web view on https://127\.0\.0\.1:(\d+)/", log.read())
                        return m and m.group(1)
                    p = wait_for(port, 10, "the HTTPS view")
                    import ssl
                    context = ssl.create_default_context(cafile=f"{d}/cert.pem")
                    request = urllib.request.Request(f"https://127.0.0.1:{p}/api/login",
                                                     data=b"tok-ana", method="POST")
                    with urllib.request.urlopen(request, context=context, timeout=10) as r:
                        cookie = r.headers["Set-Cookie"]
                    self.assertIn("HttpOnly", cookie)
                    self.assertIn("SameSite=Strict", cookie)
                    self.assertIn("Secure", cookie)
                    with self.assertRaises(Exception):  # plain HTTP gets no page
                        urllib.request.urlopen(f"http://127.0.0.1:{p}/", timeout=5).read()
                finally:
                    server.send_signal(signal.SIGTERM)
                    self.assertEqual(server.wait(timeout=15), 0)
        finally:
            shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
