// The designer's Web Worker: one instance of the gimbal WebAssembly module (wasm32-wasip1, see
// docs/designer.md), answering {id, request} messages with {id, answer | panic}. The few WASI calls
// std makes are provided here; nothing is read from or sent to anywhere.
"use strict";

let module = null;
let instance = null;
let stderr = "";
const decoder = new TextDecoder();
const encoder = new TextEncoder();

class Exit extends Error {}

// WASI's "function not supported" errno, for the calls std never makes on the designer's paths.
const ENOSYS = 52;

function wasi(memory) {
  const view = () => new DataView(memory().buffer);
  const impl = {
    fd_write(fd, iovs, iovsLen, nwritten) {
      const v = view();
      let n = 0;
      for (let i = 0; i < iovsLen; i++) {
        const ptr = v.getUint32(iovs + 8 * i, true);
        const len = v.getUint32(iovs + 8 * i + 4, true);
        const text = decoder.decode(new Uint8Array(memory().buffer, ptr, len));
        if (fd === 2) stderr += text;
        n += len;
      }
      v.setUint32(nwritten, n, true);
      return 0;
    },
    proc_exit(code) {
      throw new Exit("proc_exit(" + code + ")");
    },
    environ_sizes_get(count, size) {
      view().setUint32(count, 0, true);
      view().setUint32(size, 0, true);
      return 0;
    },
    environ_get() {
      return 0;
    },
    args_sizes_get(count, size) {
      view().setUint32(count, 0, true);
      view().setUint32(size, 0, true);
      return 0;
    },
    args_get() {
      return 0;
    },
    clock_time_get(id, _precision, out) {
      // 0: realtime, else monotonic; nanoseconds as u64
      const ms = id === 0 ? Date.now() : performance.timeOrigin + performance.now();
      view().setBigUint64(out, BigInt(Math.round(ms * 1e6)), true);
      return 0;
    },
    random_get(ptr, len) {
      crypto.getRandomValues(new Uint8Array(memory().buffer, ptr, len));
      return 0;
    },
    sched_yield() {
      return 0;
    },
    fd_prestat_get() {
      return 8; // EBADF: no preopened directories, no files
    },
  };
  return impl;
}

async function start(bytes) {
  module = await WebAssembly.compile(bytes);
  instantiate();
}

function instantiate() {
  let mem = null;
  const shim = wasi(() => mem);
  const imports = {};
  for (const imp of WebAssembly.Module.imports(module)) {
    if (imp.kind !== "function") continue;
    imports[imp.module] = imports[imp.module] || {};
    imports[imp.module][imp.name] = shim[imp.name] || (() => ENOSYS);
  }
  instance = new WebAssembly.Instance(module, imports);
  mem = instance.exports.memory;
  if (instance.exports._initialize) instance.exports._initialize();
}

function call(request) {
  const x = instance.exports;
  const bytes = encoder.encode(JSON.stringify(request));
  const ptr = x.gimbal_alloc(bytes.length);
  new Uint8Array(x.memory.buffer, ptr, bytes.length).set(bytes);
  x.gimbal_call(ptr, bytes.length);
  const out = new Uint8Array(x.memory.buffer, x.gimbal_answer_ptr(), x.gimbal_answer_len());
  return JSON.parse(decoder.decode(out));
}

self.onmessage = async (ev) => {
  const { id, kind, request, wasm } = ev.data;
  if (kind === "init") {
    try {
      const t0 = performance.now();
      await start(wasm);
      self.postMessage({ id, ready: true, ms: performance.now() - t0 });
    } catch (e) {
      self.postMessage({ id, panic: "cannot start the WebAssembly module: " + e });
    }
    return;
  }
  stderr = "";
  const t0 = performance.now();
  try {
    let answer;
    if (kind === "test-panic") {
      instance.exports.gimbal_test_panic();
      answer = { status: "error", error: "no panic" };
    } else {
      answer = call(request);
    }
    self.postMessage({ id, answer, ms: performance.now() - t0 });
  } catch (e) {
    // A trap (a panic in Rust aborts) leaves the instance unusable: report and start afresh.
    const msg = stderr.trim() || String(e);
    try {
      instantiate();
    } catch (e2) {
      self.postMessage({ id, panic: msg + "; restarting the module failed: " + e2 });
      return;
    }
    self.postMessage({ id, panic: msg, ms: performance.now() - t0 });
  }
};
