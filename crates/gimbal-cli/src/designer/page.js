// The designer page: form and URL -> design TOML -> worker (synthesis) -> verdict, gains, poles,
// margins, design JSON -> two workers (paper-pitch, paper-yaw on the nonlinear plant) -> plots and
// the IAE/ISE table. Every value from the URL or a field reaches the page as text (textContent,
// attribute values, form values), never as markup.
"use strict";

(function () {
  const SVG = "http://www.w3.org/2000/svg";
  // The query parameter of the local server's per-run secret (gimbal designer without --offline).
  const SECRET_PARAM = "key";
  const $ = (id) => document.getElementById(id);

  // ---- the design keys offered: every key of the design file, generated from the library's one
  // schema (gimbal::config::design::design_keys) when the page is made. kind: number, integer,
  // bool, choice (options), list (len numbers), text, matrix (a keyword or a list of rows).
  const FIELDS = JSON.parse($("fields").textContent);
  const BY_KEY = new Map(FIELDS.map((f) => [f.key, f]));
  const PRESETS = JSON.parse($("presets").textContent);
  const MENU = (f) => f.kind === "choice" || f.kind === "bool";

  // ---- state: the raw text of every field (the source of truth), from the URL, a preset or the
  // form; an empty field is a key left out, so that its default applies (shown as the placeholder)
  let values = {};
  function defaults() {
    const v = {};
    for (const f of FIELDS) v[f.key] = "";
    return v;
  }
  function shownDefault(f) {
    if (f.default === null || f.default === undefined) return "none";
    return f.default.replace(/^"(.*)"$/, "$1");
  }

  // ---- TOML from the values: one key per line, so that a parse message's line names its key ----
  const TOML_NUMBER = /^[+-]?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?$/;
  function tomlString(s) {
    let out = '"';
    for (const ch of s) {
      const c = ch.codePointAt(0);
      if (ch === '"') out += '\\"';
      else if (ch === "\\") out += "\\\\";
      else if (c < 0x20 || c === 0x7f) out += "\\u" + c.toString(16).padStart(4, "0");
      else out += ch;
    }
    return out + '"';
  }
  function tomlNumber(s) {
    if (TOML_NUMBER.test(s) || /^[+-]?(inf|nan)$/.test(s)) return s;
    // 0.5 typed as .5 or 5. is still the number meant
    if (/^[+-]?([0-9]*\.[0-9]*)([eE][+-]?[0-9]+)?$/.test(s) && /[0-9]/.test(s) && isFinite(Number(s))) {
      return String(Number(s));
    }
    return null;
  }
  // A value that is not of the key's kind goes to the library as a TOML string, so that its
  // message names the field.
  function tomlValue(f, raw) {
    const s = raw.trim();
    switch (f.kind) {
      case "choice":
      case "text":
        return tomlString(s);
      case "bool":
        return s === "true" || s === "false" ? s : tomlString(s);
      case "list": {
        const parts = s.replace(/^\[(.*)\]$/, "$1").split(/[\s,]+/).filter((x) => x !== "");
        const nums = parts.map(tomlNumber);
        return parts.length && nums.every((x) => x !== null) ? "[" + nums.join(", ") + "]" : tomlString(s);
      }
      case "matrix":
        // a list of rows: brackets, numbers, commas and blanks only (never other TOML)
        return /^\[[\[\]0-9eE+\-.,\s]*\]$/.test(s) ? s.replace(/\s+/g, " ") : tomlString(s);
      default:
        return tomlNumber(s) || tomlString(s);
    }
  }
  function toToml(v) {
    const top = [];
    const tables = new Map();
    for (const f of FIELDS) {
      let raw = v[f.key] === undefined ? "" : String(v[f.key]);
      // analysis mode analyses the paper's eq 48 gains unless others are given
      if (f.key === "gains" && raw.trim() === "" && v.mode === "analysis") raw = "paper";
      if (raw.trim() === "") continue; // an empty field is a key left out: its default applies
      const dot = f.key.indexOf(".");
      if (dot < 0) {
        top.push(f.key + " = " + tomlValue(f, raw));
      } else {
        const t = f.key.slice(0, dot);
        if (!tables.has(t)) tables.set(t, []);
        tables.get(t).push(f.key.slice(dot + 1) + " = " + tomlValue(f, raw));
      }
    }
    let text = "# gimbal designer settings: gimbal design --config designer.toml --out design.json\n";
    text += top.join("\n") + (top.length ? "\n" : "");
    for (const [t, lines] of tables) text += "\n[" + t + "]\n" + lines.join("\n") + "\n";
    return text;
  }

  // ---- the form: one fieldset per group, the first four open, the others (the file's optional
  // sections) folded unless one of their keys is set ----
  const controls = new Map();
  const groups = new Map();
  function buildForm() {
    const form = $("form");
    for (const f of FIELDS) {
      if (!groups.has(f.group)) {
        const box = document.createElement("details");
        box.className = "group";
        box.open = groups.size < 4;
        const sum = document.createElement("summary");
        sum.textContent = f.group;
        box.appendChild(sum);
        form.appendChild(box);
        groups.set(f.group, box);
      }
      const row = document.createElement("div");
      row.className = "field";
      row.dataset.key = f.key;
      const label = document.createElement("label");
      const id = "f-" + f.key.replace(/\./g, "-");
      label.htmlFor = id;
      label.textContent = f.key.slice(f.key.indexOf(".") + 1);
      row.appendChild(label);
      let input;
      if (MENU(f)) {
        input = document.createElement("select");
        const opts = f.kind === "bool" ? [["true", ""], ["false", ""]] : f.options;
        const o = document.createElement("option");
        o.value = "";
        o.textContent = "default: " + shownDefault(f);
        input.appendChild(o);
        for (const [value, text] of opts) {
          const o = document.createElement("option");
          o.value = value;
          o.textContent = text ? value + " (" + text + ")" : value;
          input.appendChild(o);
        }
      } else {
        input = document.createElement("input");
        input.type = "text";
        input.inputMode = f.kind === "number" || f.kind === "integer" ? "decimal" : "text";
        input.autocomplete = "off";
        input.spellcheck = false;
        input.placeholder = shownDefault(f);
      }
      input.id = id;
      input.name = f.key;
      const unit = document.createElement("span");
      unit.className = "unit";
      unit.textContent = f.unit || "";
      row.appendChild(input);
      row.appendChild(unit);
      row.title = f.key + ": " + f.help + (f.default ? " (absent: " + shownDefault(f) + ")" : "");
      const err = document.createElement("div");
      err.className = "field-error";
      err.id = "err-" + f.key.replace(/\./g, "-");
      err.setAttribute("role", "alert");
      row.appendChild(err);
      groups.get(f.group).appendChild(row);
      controls.set(f.key, { f, input, row, err });
      input.addEventListener(MENU(f) ? "change" : "input", () => {
        values[f.key] = input.value;
        if (MENU(f)) dropInvalidOption(input);
        onChange(MENU(f) ? 0 : 250);
      });
    }
    const sel = $("preset");
    for (const p of PRESETS) {
      const o = document.createElement("option");
      o.value = p.name;
      o.textContent = p.title;
      sel.appendChild(o);
    }
    sel.addEventListener("change", () => {
      const p = PRESETS.find((x) => x.name === sel.value);
      if (!p) return;
      values = defaults();
      for (const [k, v] of Object.entries(p.values)) setValue(k, v);
      showValues();
      onChange(0);
    });
  }
  function dropInvalidOption(select) {
    for (const o of Array.from(select.options)) if (o.dataset.invalid && o.value !== select.value) o.remove();
  }
  function setValue(key, raw) {
    if (BY_KEY.has(key)) values[key] = String(raw);
    else unknownKeys.push(key);
  }
  let unknownKeys = [];
  function showValues() {
    for (const { f, input } of controls.values()) {
      const v = values[f.key] === undefined ? "" : String(values[f.key]);
      if (MENU(f) && !Array.from(input.options).some((o) => o.value === v)) {
        // a value no option has (from a link): kept as typed, for the library to refuse by name
        const o = document.createElement("option");
        o.value = v;
        o.textContent = v + " (invalid)";
        o.dataset.invalid = "1";
        input.appendChild(o);
      }
      input.value = v;
      if (v !== "") groups.get(f.group).open = true;
    }
  }
  function readUrl() {
    const q = new URLSearchParams(location.search);
    for (const [k, v] of q) {
      if (k === "preset") {
        const p = PRESETS.find((x) => x.name === v);
        if (p) for (const [pk, pv] of Object.entries(p.values)) setValue(pk, pv);
        else unknownKeys.push("preset=" + v);
        continue;
      }
      if (k === SECRET_PARAM) continue;
      setValue(k, v);
    }
  }
  // The settings as a link: every key that is set, in the schema's order (the server's secret
  // is kept, so that the link works on this server; it is worthless anywhere else).
  function shareUrl() {
    const q = new URLSearchParams();
    const secret = new URLSearchParams(location.search).get(SECRET_PARAM);
    if (secret !== null) q.set(SECRET_PARAM, secret);
    for (const f of FIELDS) {
      const v = values[f.key];
      if (v !== undefined && String(v) !== "") q.set(f.key, v);
    }
    const s = q.toString();
    return location.href.split(/[?#]/)[0] + (s ? "?" + s : "");
  }

  // ---- engines: Web Workers running the WebAssembly module (--offline), or the local server
  // that served the page (the same requests, answered natively) ----
  const ENGINE = JSON.parse($("engine").textContent).kind;
  const WASM = ENGINE === "wasm" ? base64Bytes($("wasm").textContent) : null;
  const WORKER_URL = ENGINE === "wasm" ? URL.createObjectURL(new Blob([$("worker-src").textContent], { type: "text/javascript" })) : null;
  class WorkerEngine {
    constructor(name) {
      this.name = name;
      this.next = 1;
      this.pending = new Map();
      this.ready = this.start();
    }
    start() {
      this.w = new Worker(WORKER_URL, { name: this.name });
      this.w.onmessage = (ev) => {
        const p = this.pending.get(ev.data.id);
        if (!p) return;
        this.pending.delete(ev.data.id);
        p(ev.data);
      };
      this.w.onerror = (ev) => {
        for (const p of this.pending.values()) p({ panic: "worker error: " + (ev.message || ev) });
        this.pending.clear();
      };
      return this.post({ kind: "init", wasm: WASM });
    }
    post(msg) {
      const id = this.next++;
      return new Promise((resolve) => {
        this.pending.set(id, resolve);
        this.w.postMessage(Object.assign({ id }, msg));
      });
    }
    call(request) {
      return this.ready.then(() => this.post({ kind: "call", request }));
    }
    testPanic() {
      return this.ready.then(() => this.post({ kind: "test-panic" }));
    }
    busy() {
      return this.pending.size > 0;
    }
    restart() {
      // stop a run whose answer is no longer wanted
      this.w.terminate();
      for (const p of this.pending.values()) p({ cancelled: true });
      this.pending.clear();
      this.ready = this.start();
    }
  }
  class ServerEngine {
    constructor(name) {
      this.name = name;
      this.aborts = new Set();
      this.ready = Promise.resolve();
    }
    async call(request) {
      const ctl = new AbortController();
      this.aborts.add(ctl);
      const key = new URLSearchParams(location.search).get(SECRET_PARAM) || "";
      try {
        const r = await fetch("/api?" + SECRET_PARAM + "=" + encodeURIComponent(key), {
          method: "POST",
          headers: { "Content-Type": "application/json" },
          body: JSON.stringify(request),
          signal: ctl.signal,
          cache: "no-store",
        });
        const text = await r.text();
        let body = null;
        try { body = JSON.parse(text); } catch (e) { /* not JSON: the server's plain-text refusal */ }
        if (r.ok && body) return { answer: body };
        if (body && body.panic) return { panic: body.panic };
        return { panic: "the designer's server answered HTTP " + r.status + ": " + ((body && body.error) || text.trim()) };
      } catch (e) {
        if (ctl.signal.aborted) return { cancelled: true };
        return { panic: "the designer's server does not answer (was it stopped?): " + e };
      } finally {
        this.aborts.delete(ctl);
      }
    }
    testPanic() {
      return this.call({ op: "test-panic" });
    }
    busy() {
      return this.aborts.size > 0;
    }
    restart() {
      // the server finishes the run; its answer is no longer wanted
      for (const c of this.aborts) c.abort();
    }
  }
  const Engine = ENGINE === "wasm" ? WorkerEngine : ServerEngine;
  function base64Bytes(s) {
    const bin = atob(s.replace(/\s+/g, ""));
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }
  const designer = new Engine("design");
  const runners = { "paper-pitch": new Engine("paper-pitch"), "paper-yaw": new Engine("paper-yaw") };
  const looper = new Engine("loops");

  // ---- the loop: debounce, run the latest settings, drop stale answers ----
  let timer = null;
  let generation = 0;
  let designBusy = false;
  let queued = false;
  const stats = { designs: 0, experiments: 0, design_ms: [], experiments_ms: [], last: {} };
  window.gimbalDesigner = {
    stats,
    toml: () => toToml(values),
    shareUrl,
    fields: () => Array.from(document.querySelectorAll("#form [name]")).map((e) => e.name),
    testPanic: () => designer.testPanic().then(showPanic),
  };
  function onChange(delay) {
    clearTimeout(timer);
    showValues();
    updateShare();
    timer = setTimeout(runDesign, delay);
  }
  function updateShare() {
    const toml = toToml(values);
    $("design-toml").textContent = toml;
    const url = shareUrl();
    $("share").href = url;
    $("share-url").value = url;
  }
  function setState(s) {
    document.body.dataset.state = s;
  }
  async function runDesign() {
    if (designBusy) {
      queued = true;
      return;
    }
    designBusy = true;
    const gen = ++generation;
    const toml = toToml(values);
    setState("designing");
    setBusy("verdict-box", true);
    const t0 = performance.now();
    const r = await designer.call({ op: "design", toml });
    const ms = performance.now() - t0;
    designBusy = false;
    if (queued) {
      queued = false;
      runDesign();
      return;
    }
    if (gen !== generation) return;
    setBusy("verdict-box", false);
    if (r.panic) {
      showPanic(r);
      return;
    }
    stats.designs++;
    stats.design_ms.push(ms);
    stats.last.design_ms = ms;
    stats.last.design_rust_ms = r.answer.elapsed_ms;
    showDesign(r.answer, ms);
    if (r.answer.status === "certified") runExperiments(gen, r.answer.design_json);
    else {
      clearExperiments(r.answer.status === "input" ? "Fix the marked field to see the responses." : "No certified design: nothing to simulate.");
      setState("done");
    }
  }
  async function runExperiments(gen, designJson) {
    setState("experimenting");
    setBusy("responses", true);
    const t0 = performance.now();
    const names = Object.keys(runners);
    for (const n of names) if (runners[n].busy()) runners[n].restart();
    if (looper.busy()) looper.restart();
    const loopsP = looper.call({ op: "loops", design_json: designJson });
    const answers = await Promise.all(names.map((n) => runners[n].call({ op: "experiment", name: n, design_json: designJson })));
    const loops = await loopsP;
    if (gen !== generation) return;
    const ms = performance.now() - t0;
    setBusy("responses", false);
    const bad = answers.find((a) => a.panic || (a.answer && a.answer.status !== "ok"));
    if (answers.some((a) => a.cancelled) || loops.cancelled) return;
    if (bad) {
      clearExperiments(bad.panic ? "internal error: " + bad.panic : "experiment failed: " + bad.answer.error);
      setState("done");
      return;
    }
    stats.experiments++;
    stats.experiments_ms.push(ms);
    stats.last.experiments_ms = ms;
    stats.last.runs_ms = answers.map((a) => a.answer.elapsed_ms);
    showExperiments(answers.map((a) => a.answer));
    showFrontier(answers.map((a) => a.answer), loops);
    $("timing").textContent =
      "design " + fmtMs(stats.last.design_ms) + " · both experiments " + fmtMs(ms) + " (4 runs of 13 s, 130,000 RK4 steps each, " + (ENGINE === "wasm" ? "two workers)" : "two server threads)");
    setState("done");
  }
  function fmtMs(ms) {
    return ms < 1000 ? Math.round(ms) + " ms" : (ms / 1000).toFixed(2) + " s";
  }
  function setBusy(id, busy) {
    $(id).classList.toggle("busy", busy);
  }
  function showPanic(r) {
    const box = $("verdict");
    const msg = r.panic || "unknown";
    // the server stopped or refused: not a bug in the engine
    box.textContent = msg.startsWith("the designer's server") ? msg : "internal error (a bug in gimbal, please report it with the link): " + msg;
    $("verdict-box").dataset.status = "panic";
    setBusy("verdict-box", false);
    setState("done");
  }

  // ---- rendering ----
  function el(tag, text, cls) {
    const e = document.createElement(tag);
    if (text !== undefined && text !== null) e.textContent = text;
    if (cls) e.className = cls;
    return e;
  }
  function clear(node) {
    while (node.firstChild) node.removeChild(node.firstChild);
  }
  function num(x, d) {
    if (x === null || x === undefined) return "—";
    if (x === 0) return "0";
    const a = Math.abs(x);
    if (a >= 1e5 || a < 1e-3) return x.toExponential((d || 4) - 1);
    return Number(x.toPrecision(d || 4)).toString();
  }
  function showErrors(error) {
    for (const c of controls.values()) {
      c.err.textContent = "";
      c.row.classList.remove("invalid");
      c.input.removeAttribute("aria-invalid");
    }
    $("form-error").textContent = "";
    if (!error) return;
    let key = error.field;
    // a key (or an entry of one, R[0][1]) maps to its control; a section or no field to the form
    const c = key && (controls.get(key) || controls.get(key.split("[")[0]));
    if (c) {
      c.err.textContent = error.message;
      c.row.classList.add("invalid");
      c.input.setAttribute("aria-invalid", "true");
      groups.get(c.f.group).open = true;
    } else {
      $("form-error").textContent = error.message;
    }
  }
  function showDesign(a, ms) {
    const box = $("verdict-box");
    box.dataset.status = a.status;
    $("verdict").textContent = a.verdict;
    showErrors(a.error);
    const dj = $("design-json");
    const dl = $("download-json");
    if (a.design_json) {
      dj.textContent = a.design_json;
      dl.disabled = false;
      const d = JSON.parse(a.design_json);
      showGains(d);
      showPoles(d);
      showMargins(d);
      showWarnings(d);
    } else {
      dj.textContent = "";
      dl.disabled = true;
      for (const id of ["gains", "margins", "poles", "warnings"]) clear($(id));
      $("gains").appendChild(el("p", "No design for these settings.", "muted"));
    }
    $("timing").textContent = "design " + fmtMs(ms) + " · experiments running…";
  }
  function showWarnings(d) {
    const w = $("warnings");
    clear(w);
    for (const t of d.warnings.concat(d.settings.notes)) w.appendChild(el("li", t));
  }
  function showGains(d) {
    const g = $("gains");
    clear(g);
    const t = el("table", null, "gains");
    const head = el("tr");
    const vh = d.settings.theta_min !== d.settings.theta_max ? "vertex (ωax, ωay, θ)" : "vertex (ωax, ωay)";
    for (const h of [vh, "", "∫ω_ey", "ω_ey", "∫ω_ez", "ω_ez"]) head.appendChild(el("th", h));
    t.appendChild(el("thead")).appendChild(head);
    const body = el("tbody");
    d.gains.forEach((k, j) => {
      const v = d.vertices[j];
      const ranged = d.settings.theta_min !== d.settings.theta_max;
      const where = "K" + (j + 1) + " (" + sgn(v.omega_ax) + ", " + sgn(v.omega_ay) + (ranged ? ", " + num((v.theta * 180) / Math.PI, 3) + "°" : "") + ")";
      k.forEach((row, i) => {
        const tr = el("tr");
        if (i === 0) {
          const th = el("th", where);
          th.rowSpan = 2;
          tr.appendChild(th);
        }
        tr.appendChild(el("td", i === 0 ? "u_el" : "u_az", "muted"));
        for (const x of row) tr.appendChild(el("td", num(x, 4), "n"));
        body.appendChild(tr);
      });
    });
    t.appendChild(body);
    g.appendChild(t);
    const c = d.certificate;
    g.appendChild(
      el("p", "u = K(p) x, x = [∫ω_ey, ω_ey, ∫ω_ez, ω_ez]; gains in N m/rad and N m s/rad. c2 certified = " + num(c.c2, 6) +
        " (condition (41) admits c2 ≥ " + num(c.c2_lmi, 4) + "); LMI Lab tmin = " + num(d.tmin, 3) + "; solver " + d.solver.status +
        " in " + d.solver.iterations + " iterations, " + d.solver.solves + " solve(s).", "muted")
    );
  }
  function sgn(x) {
    return (x >= 0 ? "+" : "−") + num(Math.abs(x), 3);
  }
  function showMargins(d) {
    const m = $("margins");
    clear(m);
    const conds = d.certificate.conditions;
    const t = el("table", null, "margins");
    const head = el("tr");
    for (const h of ["condition", "margin λmin(F)", ""]) head.appendChild(el("th", h));
    t.appendChild(el("thead")).appendChild(head);
    const body = el("tbody");
    const logs = conds.map((c) => Math.log10(Math.max(Math.abs(c.margin), 1e-12)));
    const lo = Math.min(...logs, -8);
    const hi = Math.max(...logs, 0);
    conds.forEach((c, i) => {
      const tr = el("tr", null, c.passed ? "" : "fail");
      tr.appendChild(el("td", c.name));
      tr.appendChild(el("td", num(c.margin, 3) + (c.passed ? "" : "  FAIL"), "n"));
      const bar = el("td", null, "bar");
      const b = el("span");
      b.style.width = (100 * (logs[i] - lo)) / (hi - lo || 1) + "%";
      bar.appendChild(b);
      tr.appendChild(bar);
      body.appendChild(tr);
    });
    t.appendChild(body);
    m.appendChild(t);
  }
  function svg(tag, attrs, text) {
    const e = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function ticks(lo, hi, n) {
    const span = hi - lo || 1;
    const step0 = span / n;
    const mag = Math.pow(10, Math.floor(Math.log10(step0)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= step0) || step0;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(Math.abs(v) < 1e-12 * span ? 0 : v);
    return out;
  }
  // A plot: series [{x, y, cls, label}], axes labels; returns an <svg>.
  function plot(opts) {
    const W = opts.width || 520, H = opts.height || 220;
    const m = { l: 58, r: 12, t: 24, b: 34 };
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const s of opts.series)
      for (let i = 0; i < s.x.length; i++) {
        x0 = Math.min(x0, s.x[i]); x1 = Math.max(x1, s.x[i]);
        y0 = Math.min(y0, s.y[i]); y1 = Math.max(y1, s.y[i]);
      }
    if (opts.xr) [x0, x1] = opts.xr;
    if (opts.zeroY) { y0 = Math.min(y0, 0); y1 = Math.max(y1, 0); }
    if (opts.zeroX) { x0 = Math.min(x0, 0); x1 = Math.max(x1, 0); }
    if (!(y1 > y0)) { y0 -= 1; y1 += 1; }
    const pad = 0.06 * (y1 - y0); y0 -= pad; y1 += pad;
    if (opts.padX) { const p = 0.08 * (x1 - x0 || 1); x0 -= p; x1 += p; }
    const X = (v) => m.l + ((v - x0) / (x1 - x0)) * (W - m.l - m.r);
    const Y = (v) => H - m.b - ((v - y0) / (y1 - y0)) * (H - m.t - m.b);
    const s = svg("svg", { viewBox: "0 0 " + W + " " + H, class: "plot", role: "img" });
    s.appendChild(svg("title", {}, opts.title));
    s.appendChild(svg("text", { x: m.l, y: 15, class: "ptitle" }, opts.title));
    const g = svg("g", { class: "grid" });
    for (const v of ticks(x0, x1, 6)) {
      g.appendChild(svg("line", { x1: X(v), x2: X(v), y1: m.t, y2: H - m.b }));
      s.appendChild(svg("text", { x: X(v), y: H - m.b + 14, class: "tick", "text-anchor": "middle" }, num(v, 3)));
    }
    for (const v of ticks(y0, y1, 5)) {
      g.appendChild(svg("line", { x1: m.l, x2: W - m.r, y1: Y(v), y2: Y(v) }));
      s.appendChild(svg("text", { x: m.l - 5, y: Y(v) + 4, class: "tick", "text-anchor": "end" }, num(v, 3)));
    }
    s.insertBefore(g, s.firstChild.nextSibling);
    s.appendChild(svg("rect", { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b, class: "frame" }));
    if (y0 < 0 && y1 > 0) s.appendChild(svg("line", { x1: m.l, x2: W - m.r, y1: Y(0), y2: Y(0), class: "axis0" }));
    if (x0 < 0 && x1 > 0 && opts.zeroX) s.appendChild(svg("line", { x1: X(0), x2: X(0), y1: m.t, y2: H - m.b, class: "axis0" }));
    for (const ser of opts.series) {
      if (ser.points) {
        for (let i = 0; i < ser.x.length; i++) {
          const cx = X(ser.x[i]), cy = Y(ser.y[i]);
          s.appendChild(svg("path", { d: "M" + (cx - 4) + " " + (cy - 4) + "L" + (cx + 4) + " " + (cy + 4) + "M" + (cx - 4) + " " + (cy + 4) + "L" + (cx + 4) + " " + (cy - 4), class: ser.cls }));
          if (ser.labels) s.appendChild(svg("text", { x: cx + 6, y: cy - 5, class: "tick" }, ser.labels[i]));
        }
        continue;
      }
      let d = "";
      for (let i = 0; i < ser.x.length; i++) d += (i ? "L" : "M") + X(ser.x[i]).toFixed(1) + " " + Y(ser.y[i]).toFixed(1);
      s.appendChild(svg("path", { d, class: "line " + ser.cls }));
    }
    s.appendChild(svg("text", { x: (m.l + W - m.r) / 2, y: H - 4, class: "alabel", "text-anchor": "middle" }, opts.xlabel));
    s.appendChild(svg("text", { x: 12, y: (m.t + H - m.b) / 2, class: "alabel", "text-anchor": "middle", transform: "rotate(-90 12 " + (m.t + H - m.b) / 2 + ")" }, opts.ylabel));
    let lx = W - m.r - 6;
    for (const ser of opts.series.slice().reverse()) {
      if (!ser.label) continue;
      const t = svg("text", { x: lx, y: m.t + 13, class: "legend " + ser.cls, "text-anchor": "end" }, ser.label);
      s.appendChild(t);
      lx -= 12 + 6.2 * ser.label.length;
    }
    return s;
  }
  function showPoles(d) {
    const p = $("poles");
    clear(p);
    const series = d.spectra.vertices.map((v, j) => ({
      x: v.eigenvalues.map((e) => e[0]),
      y: v.eigenvalues.map((e) => e[1]),
      cls: "v" + (j % 8),
      label: "K" + (j + 1),
      points: true,
    }));
    p.appendChild(plot({ title: "Closed-loop poles A_j + B_j K_j", xlabel: "Re (1/s)", ylabel: "Im (1/s)", series, zeroX: true, zeroY: true, padX: true, height: 260 }));
    const gw = d.spectra.grid_worst;
    p.appendChild(el("p", "Box grid (" + d.spectra.grid_points + " points, A(p) + B(p) K(p)): largest real part " + num(gw.max_real, 4) +
      " 1/s at ωax = " + num(gw.omega_ax, 3) + ", ωay = " + num(gw.omega_ay, 3) + " rad/s, θ = " + num((gw.theta * 180) / Math.PI, 3) + "°" +
      (d.spectra.hurwitz ? " — stable." : " — NOT stable."), "muted"));
  }
  function clearExperiments(msg) {
    clear($("responses-plots"));
    clear($("iae"));
    clear($("frontier"));
    $("responses-plots").appendChild(el("p", msg, "muted"));
    $("timing").textContent = "design " + fmtMs(stats.last.design_ms || 0);
  }
  const DEG = 180 / Math.PI;
  const CTL = { ftb: "this design", pi: "paper PI (eq 55)", "pi-matched": "matched PI" };
  const run = (x, c) => x.runs.find((r) => r.controller === c);
  function showExperiments(exps) {
    const host = $("responses-plots");
    clear(host);
    for (const x of exps) {
      const other = x.commanded === "pitch" ? "yaw" : "pitch";
      const t = x.t;
      const toDeg = (a) => a.map((v) => v * DEG);
      for (const [role, title] of [["tracking_error", x.commanded + " tracking error"], ["coupling_error", other + " coupling error"]]) {
        host.appendChild(plot({
          title: x.name + ": " + title,
          xlabel: "t (s)", ylabel: "deg/s", xr: [0, t[t.length - 1]],
          series: ["pi", "pi-matched", "ftb"].map((c) => ({ x: t, y: toDeg(run(x, c)[role]), cls: c, label: CTL[c] })),
        }));
      }
    }
    const tab = el("table", null, "iae");
    const hr = el("tr");
    for (const h of ["experiment", "error", "", CTL.ftb, CTL.pi, CTL["pi-matched"], "design / paper PI", "design / matched PI"]) hr.appendChild(el("th", h));
    tab.appendChild(el("thead")).appendChild(hr);
    const body = el("tbody");
    for (const x of exps) {
      const [ftb, pi, mpi] = ["ftb", "pi", "pi-matched"].map((c) => run(x, c));
      for (const role of ["tracking", "coupling"]) {
        for (const [q, unit, f] of [["iae", "IAE (rad)", (s) => s.iae], ["ise", "ISE (rad²/s)", (s) => s.ise], ["max", "max |e| (deg/s)", (s) => s.max_abs * DEG]]) {
          const tr = el("tr", null, q === "iae" ? "first" : "");
          tr.appendChild(el("td", q === "iae" ? x.name : ""));
          tr.appendChild(el("td", q === "iae" ? role : ""));
          tr.appendChild(el("td", unit, "muted"));
          const [a, b, c] = [f(ftb[role]), f(pi[role]), f(mpi[role])];
          for (const v of [a, b, c]) tr.appendChild(el("td", num(v, 4), "n"));
          tr.appendChild(el("td", num(a / b, 3) + "×", "n " + (a <= b ? "better" : "worse")));
          tr.appendChild(el("td", num(a / c, 3) + "×", "n " + (a <= c ? "better" : "worse")));
          body.appendChild(tr);
        }
      }
    }
    tab.appendChild(body);
    const iae = $("iae");
    clear(iae);
    iae.appendChild(tab);
    const notes = el("ul", null, "notes");
    for (const x of exps) {
      const f = run(x, "ftb");
      if (!f.ftb) continue;
      notes.appendChild(el("li", x.name + ": max x'Rx = " + num(f.ftb.max_xrx, 4) + " against c2² = " + num(f.ftb.c2_sq, 4) +
        (f.within_c2 ? " (within)" : " (EXCEEDED)") + "; disturbance energy ∫w'w = " + num(f.ftb.w_energy.residual, 4) + " against d² = " +
        num(f.ftb.w_energy.d2, 4) + (f.hypotheses_hold ? ": the certificate covers this run." : ": outside the certificate's hypotheses, it promises nothing for this run.") +
        " Peak torques " + num(f.peak_torque[0], 3) + " / " + num(f.peak_torque[1], 3) + " N m."));
    }
    iae.appendChild(notes);
  }
  // The frontier: what each controller buys (tracking IAE) for what it spends (crossover, torque);
  // margins with and without a sample of computation delay; the certificate's peak against the runs.
  function showFrontier(exps, loops) {
    const host = $("frontier");
    clear(host);
    if (loops.panic || !loops.answer || loops.answer.status !== "ok") {
      host.appendChild(el("p", "loop analysis failed: " + (loops.panic || (loops.answer && loops.answer.error)), "muted"));
      return;
    }
    const L = loops.answer;
    const loopOf = (c) => L.controllers.find((x) => x.controller === c);
    const plots = el("div", null, "frontier-plots");
    for (const [what, xlabel, xOf] of [
      ["crossover", "crossover of the commanded axis (Hz, continuous loop)", (x, c, axis) => (loopOf(c) ? loopOf(c).continuous[axis].crossover_hz : null)],
      ["torque", "peak torque of the commanded axis (N m)", (x, c, axis) => run(x, c).peak_torque[axis]],
    ]) {
      const series = [];
      for (const c of ["ftb", "pi", "pi-matched"]) {
        const xs = [], ys = [], labels = [];
        for (const x of exps) {
          const axis = x.commanded === "pitch" ? 0 : 1;
          const v = xOf(x, c, axis);
          if (v === null || v === undefined) continue;
          xs.push(v);
          ys.push(run(x, c).tracking.iae);
          labels.push(x.commanded);
        }
        series.push({ x: xs, y: ys, labels, cls: c, label: CTL[c], points: true });
      }
      plots.appendChild(plot({ title: "tracking IAE against " + what + " (both experiments)", xlabel, ylabel: "IAE (rad)", series, zeroY: true, zeroX: true, padX: true, height: 240 }));
    }
    host.appendChild(plots);
    const tab = el("table", null, "loops");
    const hr = el("tr");
    for (const h of ["controller", "axis", "crossover (Hz)", "phase margin", "gain margin", "PM at " + num(L.sample_rate_hz, 4) + " Hz", "PM + 1 sample delay", "GM + 1 sample delay"]) hr.appendChild(el("th", h));
    tab.appendChild(el("thead")).appendChild(hr);
    const body = el("tbody");
    const deg = (v) => (v === null || v === undefined ? "—" : num(v, 3) + "°");
    const dB = (v) => (v === null || v === undefined ? "∞" : num(v, 3) + " dB");
    for (const c of L.controllers) {
      [0, 1].forEach((axis) => {
        const tr = el("tr", null, axis === 0 ? "first" : "");
        tr.appendChild(el("td", axis === 0 ? CTL[c.controller] : ""));
        tr.appendChild(el("td", axis === 0 ? "elevation" : "azimuth"));
        const [m, s, d] = [c.continuous[axis], c.sampled[axis], c.sampled_delay[axis]];
        tr.appendChild(el("td", num(m.crossover_hz, 3), "n"));
        tr.appendChild(el("td", deg(m.phase_margin_deg), "n"));
        tr.appendChild(el("td", dB(m.gain_margin_db), "n"));
        tr.appendChild(el("td", deg(s.phase_margin_deg) + (s.stable ? "" : " unstable"), "n"));
        tr.appendChild(el("td", deg(d.phase_margin_deg) + (d.stable ? "" : " unstable"), "n " + (d.stable ? "" : "worse")));
        tr.appendChild(el("td", dB(d.gain_margin_db), "n"));
        body.appendChild(tr);
      });
    }
    tab.appendChild(body);
    host.appendChild(tab);
    host.appendChild(el("p", "Loops linearised at the centre of the box (θ = " + num(L.point[2] * DEG, 3) + "°, ω = 0) on the derived model, loop-at-a-time; sampled: zero-order hold at " +
      num(L.sample_rate_hz, 4) + " Hz, delay: the torque of sample k applied at k + 1. The runs above are continuous.", "muted"));
    // guaranteed against measured peak errors, per LOS channel
    const pk = el("table", null, "peaks");
    const ph = el("tr");
    for (const h of ["LOS-rate error", "guaranteed (certificate)", "measured max (this design)", "runs within the hypotheses"]) ph.appendChild(el("th", h));
    pk.appendChild(el("thead")).appendChild(ph);
    const pb = el("tbody");
    ["pitch", "yaw"].forEach((ch, i) => {
      let worst = 0, held = 0, n = 0;
      for (const x of exps) {
        const f = run(x, "ftb");
        const stats = x.commanded === ch ? f.tracking : f.coupling;
        worst = Math.max(worst, stats.max_abs * DEG);
        n++;
        if (f.hypotheses_hold) held++;
      }
      const tr = el("tr");
      tr.appendChild(el("td", ch === "pitch" ? "e_y (pitch)" : "e_z (yaw)"));
      tr.appendChild(el("td", num(L.guaranteed_peak_deg_s[i], 4) + " deg/s", "n"));
      tr.appendChild(el("td", num(worst, 4) + " deg/s", "n " + (worst <= L.guaranteed_peak_deg_s[i] ? "better" : "worse")));
      tr.appendChild(el("td", held + " of " + n, "n"));
      pb.appendChild(tr);
    });
    pk.appendChild(pb);
    host.appendChild(pk);
    host.appendChild(el("p", "Guaranteed: c2·√(R⁻¹)ᵢᵢ with the certified c2, for runs within the certificate's hypotheses (x(0)'Rx(0) ≤ c1², ∫w'w ≤ d²). " +
      "The matched PI (the paper's PI with its gains matched to this design's rate gains) is the strongest PI here; the best PI tuner of issue #21 is not in this build.", "muted"));
  }

  // ---- downloads and copy ----
  function download(name, text, type) {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([text], { type }));
    a.download = name;
    document.body.appendChild(a);
    a.click();
    setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
  }

  // ---- start ----
  values = defaults();
  buildForm();
  readUrl();
  showValues();
  if (unknownKeys.length) $("notice").textContent = "Ignored unknown link parameters: " + unknownKeys.join(", ");
  $("download-json").addEventListener("click", () => download("design.json", $("design-json").textContent, "application/json"));
  $("download-toml").addEventListener("click", () => download("designer.toml", toToml(values), "application/toml"));
  $("copy-link").addEventListener("click", () => {
    const u = $("share-url");
    u.select();
    if (navigator.clipboard) navigator.clipboard.writeText(u.value).catch(() => {});
  });
  $("reset").addEventListener("click", () => {
    values = defaults();
    $("preset").value = "";
    onChange(0);
  });
  onChange(0);
})();
