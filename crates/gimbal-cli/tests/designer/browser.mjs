// Drives the designer page in headless Chromium over the DevTools protocol on a pipe (no npm
// packages), runs the scenarios of the browser test and prints what the page showed as one JSON
// object on stdout; the Rust tests (tests/cli/design.rs, `designer_in_chromium` for the offline
// page, `designer_served_in_chromium` for the page `gimbal designer` serves) compare it with the
// CLI. Usage: node browser.mjs CHROMIUM PAGE.html|URL SCREENSHOT.png
import { spawn } from "node:child_process";
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { pathToFileURL } from "node:url";

const [chromium, pagePath, screenshot] = process.argv.slice(2);
const profile = mkdtempSync(join(tmpdir(), "gimbal-designer-chromium-"));
const browser = spawn(
  chromium,
  [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--user-data-dir=" + profile, "--remote-debugging-pipe", "--window-size=1440,1000", "about:blank",
  ],
  { stdio: ["ignore", "ignore", "pipe", "pipe", "pipe"] },
);
let browserLog = "";
browser.stderr.on("data", (d) => { browserLog += d; });

let nextId = 1;
const waiting = new Map();
const listeners = [];
let buffer = "";
browser.stdio[4].on("data", (chunk) => {
  buffer += chunk.toString("utf8");
  let i;
  while ((i = buffer.indexOf("\0")) >= 0) {
    const msg = JSON.parse(buffer.slice(0, i));
    buffer = buffer.slice(i + 1);
    if (msg.id && waiting.has(msg.id)) {
      const { resolve, reject, method } = waiting.get(msg.id);
      waiting.delete(msg.id);
      if (msg.error) reject(new Error(method + ": " + JSON.stringify(msg.error)));
      else resolve(msg.result);
    } else if (msg.method) {
      for (const l of listeners) l(msg);
    }
  }
});
function send(method, params = {}, sessionId) {
  const id = nextId++;
  const msg = { id, method, params };
  if (sessionId) msg.sessionId = sessionId;
  return new Promise((resolve, reject) => {
    waiting.set(id, { resolve, reject, method });
    browser.stdio[3].write(JSON.stringify(msg) + "\0");
  });
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const dialogs = [];
const consoleErrors = [];
let session;
async function evaluate(expression) {
  const r = await send("Runtime.evaluate", { expression, awaitPromise: true, returnByValue: true }, session);
  if (r.exceptionDetails) throw new Error("page: " + JSON.stringify(r.exceptionDetails).slice(0, 800));
  return r.result.value;
}
async function until(what, expression, timeoutMs = 120000) {
  const t0 = Date.now();
  for (;;) {
    const v = await evaluate(expression);
    if (v) return v;
    if (Date.now() - t0 > timeoutMs) {
      const state = await evaluate("JSON.stringify({state: document.body.dataset.state, verdict: document.getElementById('verdict').textContent})");
      throw new Error("timed out waiting for " + what + ": " + state);
    }
    await sleep(50);
  }
}
// The page: a file (the offline page) or the served URL, which holds the server's secret.
const base = /^https?:/.test(pagePath) ? pagePath : pathToFileURL(pagePath).href;
async function open(query) {
  const url = query && base.includes("?") ? base + "&" + query.slice(1) : base + query;
  await send("Page.navigate", { url }, session);
  await until("the page", "document.readyState === 'complete' && !!window.gimbalDesigner");
  return settle(0, 0);
}
// Waits until the page has answered `designs` designs and `experiments` experiment pairs more
// than given, and is idle.
async function settle(designs0, experiments0) {
  await until(
    "the answer",
    `document.body.dataset.state === 'done' && gimbalDesigner.stats.designs > ${designs0}` +
      ` && (document.getElementById('verdict-box').dataset.status !== 'certified' || gimbalDesigner.stats.experiments > ${experiments0})`,
  );
  return snapshot();
}
function snapshot() {
  return evaluate(`(() => {
    const errs = {};
    for (const e of document.querySelectorAll('.field-error')) if (e.textContent) errs[e.id.slice(4)] = e.textContent;
    const s = gimbalDesigner.stats;
    return {
      status: document.getElementById('verdict-box').dataset.status,
      verdict: document.getElementById('verdict').textContent,
      design_json: document.getElementById('design-json').textContent,
      design_toml: gimbalDesigner.toml(),
      field_errors: errs,
      form_error: document.getElementById('form-error').textContent,
      designs: s.designs, experiments: s.experiments, last: s.last,
      iae_rows: document.querySelectorAll('table.iae tbody tr').length,
      plots: document.querySelectorAll('#responses-plots svg').length,
      poles: document.querySelectorAll('#poles svg path').length,
      fields: gimbalDesigner.fields(),
      share_url: gimbalDesigner.shareUrl(),
      frontier_plots: document.querySelectorAll('#frontier svg').length,
      loops_rows: document.querySelectorAll('table.loops tbody tr').length,
      peaks_rows: document.querySelectorAll('table.peaks tbody tr').length,
      frontier_text: document.getElementById('frontier').textContent,
      margins: document.querySelectorAll('table.margins tbody tr').length,
      imgs: document.querySelectorAll('img, iframe, object, embed').length,
      scripts: document.querySelectorAll('script').length,
      pwned: typeof window.__pwned !== 'undefined',
      notice: document.getElementById('notice').textContent,
      elements: document.querySelectorAll('*').length,
      foreign: Array.from(document.querySelectorAll('b, svg[onload], [onerror], [onload], [onmouseover]')).length,
    };
  })()`);
}
async function setField(key, value) {
  const before = await evaluate("[gimbalDesigner.stats.designs, gimbalDesigner.stats.experiments]");
  await evaluate(`(() => {
    const i = document.getElementById(${JSON.stringify("f-" + key.replace(/\./g, "-"))});
    i.value = ${JSON.stringify(value)};
    i.dispatchEvent(new Event(i.tagName === 'SELECT' ? 'change' : 'input', { bubbles: true }));
  })()`);
  return settle(before[0], before[1]);
}

const report = { scenarios: {} };
try {
  const { targetId } = await send("Target.createTarget", { url: "about:blank" });
  ({ sessionId: session } = await send("Target.attachToTarget", { targetId, flatten: true }));
  listeners.push((m) => {
    if (m.method === "Page.javascriptDialogOpening") {
      dialogs.push(m.params.message);
      send("Page.handleJavaScriptDialog", { accept: true }, session).catch(() => {});
    }
    if (m.method === "Runtime.exceptionThrown") consoleErrors.push(JSON.stringify(m.params.exceptionDetails).slice(0, 500));
    if (m.method === "Runtime.consoleAPICalled" && m.params.type === "error") consoleErrors.push(JSON.stringify(m.params.args).slice(0, 500));
  });
  await send("Page.enable", {}, session);
  await send("Runtime.enable", {}, session);
  await send("Emulation.setDeviceMetricsOverride", { width: 1440, height: 1000, deviceScaleFactor: 1, mobile: false }, session);

  const sc = report.scenarios;
  // 1. a design from the query string, then one control changed
  // the first load, timed from the request to the certified verdict and the design JSON shown
  const t0 = Date.now();
  await send("Page.navigate", { url: base.includes("?") ? base + "&c2=120&alpha=0.3" : base + "?c2=120&alpha=0.3" }, session);
  await until("the first verdict", "!!document.getElementById('verdict-box') && document.getElementById('verdict-box').dataset.status === 'certified' && document.getElementById('design-json').textContent.length > 0");
  const firstVerdictMs = Date.now() - t0;
  sc.query = await settle(0, 0);
  sc.query.first_verdict_ms = firstVerdictMs;
  sc.query.wall_ms = Date.now() - t0;
  const shot = await send("Page.captureScreenshot", { format: "png", captureBeyondViewport: true }, session);
  writeFileSync(screenshot, Buffer.from(shot.data, "base64"));
  sc.changed = await setField("c2", "150");
  sc.changed_again = await setField("alpha", "0.25");
  // the link round-trips: every key set (a section's list, a matrix, a menu) comes back the same
  sc.roundtrip = await open("?c2=120&alpha=0.3&R=" + encodeURIComponent("[[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]") +
    "&hinf.gamma=50&hinf.outputs=" + encodeURIComponent("1, 3") + "&scheduling=exact&solver.max_iter=150");
  {
    const link = sc.roundtrip.share_url;
    await send("Page.navigate", { url: link }, session);
    await until("the page", "document.readyState === 'complete' && !!window.gimbalDesigner");
    sc.roundtrip.again = await settle(0, 0);
  }
  // 2. infeasible
  sc.infeasible = await open("?c2=1.5");
  // 3. a bad value: the field's error, the CLI's message
  sc.bad = await open("?c1=2&c2=1.5");
  sc.bad_alpha = await open("?alpha=-1");
  sc.bad_fixed = await setField("alpha", "0.2");
  // 4. script injection from a shared link
  sc.injection = await open("?c2=" + encodeURIComponent("<img src=x onerror=alert(1)>"));
  await sleep(300);
  sc.injection.after = await snapshot();
  sc.injection2 = await open("?alpha=" + encodeURIComponent('"><script>window.__pwned=1</script>') + "&mode=" +
    encodeURIComponent("<svg onload=alert(2)>") + "&" + encodeURIComponent("<b onmouseover=alert(3)>") + "=1");
  await sleep(300);
  sc.injection2.after = await snapshot();
  // 5. a panic in the module is reported and survived
  sc.panic_before = await open("");
  await evaluate("gimbalDesigner.testPanic()");
  sc.panic = await snapshot();
  sc.after_panic = await setField("c2", "160");
  // 6. a preset: the shipped min-c2 example
  {
    const before = await evaluate("[gimbalDesigner.stats.designs, gimbalDesigner.stats.experiments]");
    await evaluate("(() => { const s = document.getElementById('preset'); s.value = 'design-min-c2'; s.dispatchEvent(new Event('change')); })()");
    sc.preset = await settle(before[0], before[1]);
  }
  // 7. timing: the same design answered again, several times (no timed assertion: see docs)
  const timings = [];
  for (const c2 of ["140", "145", "150", "155", "160"]) {
    await open("?c2=" + c2);
    timings.push(await evaluate("gimbalDesigner.stats.last"));
  }
  report.timings = timings;
  report.module_bytes = await evaluate("document.getElementById('wasm').textContent.length * 3 / 4");
} catch (e) {
  report.error = String(e && e.stack ? e.stack : e);
}
report.dialogs = dialogs;
report.console_errors = consoleErrors;
process.stdout.write(JSON.stringify(report));
browser.kill();
await sleep(200);
rmSync(profile, { recursive: true, force: true });
if (report.error) {
  process.stderr.write(browserLog.slice(-4000));
  process.exitCode = 1;
}
