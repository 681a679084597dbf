//! The WebAssembly module of `gimbal designer`'s page: [`gimbal::designer::handle`] behind four
//! plain exports, JSON text in and out through the module's linear memory. Built for
//! `wasm32-wasip1` (see `docs/designer.md`); the page supplies the few WASI imports std needs.
//!
//! The calling sequence (the page's worker does it):
//!
//! 1. `p = gimbal_alloc(n)`, copy the request's `n` UTF-8 bytes to `p`;
//! 2. `gimbal_call(p, n)`: answers the request (and frees it);
//! 3. read `gimbal_answer_len()` bytes at `gimbal_answer_ptr()`: the answer's JSON, valid until the
//!    next call.
//!
//! A panic (a bug) aborts the call with a trap after std has written its message to stderr; the
//! page reports it and starts a fresh instance.

use std::cell::RefCell;

thread_local! {
    static ANSWER: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

/// Allocates `len` bytes for a request and returns their address.
#[unsafe(no_mangle)]
pub extern "C" fn gimbal_alloc(len: usize) -> *mut u8 {
    let mut v = Vec::<u8>::with_capacity(len.max(1));
    let p = v.as_mut_ptr();
    std::mem::forget(v);
    p
}

/// Answers the request of `len` bytes at `ptr` (from [`gimbal_alloc`], freed here).
///
/// # Safety
/// `ptr` must come from `gimbal_alloc(len)` and hold `len` initialised bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn gimbal_call(ptr: *mut u8, len: usize) {
    // SAFETY: the caller passes back the allocation of `gimbal_alloc(len)`, filled.
    let bytes = unsafe { Vec::from_raw_parts(ptr, len, len.max(1)) };
    let answer = match std::str::from_utf8(&bytes) {
        Ok(request) => gimbal::designer::handle(request),
        Err(_) => "{\"status\":\"error\",\"error\":\"bad request: not UTF-8\"}".to_string(),
    };
    ANSWER.with(|a| *a.borrow_mut() = answer.into_bytes());
}

/// The address of the last answer.
#[unsafe(no_mangle)]
pub extern "C" fn gimbal_answer_ptr() -> *const u8 {
    ANSWER.with(|a| a.borrow().as_ptr())
}

/// The length of the last answer, bytes.
#[unsafe(no_mangle)]
pub extern "C" fn gimbal_answer_len() -> usize {
    ANSWER.with(|a| a.borrow().len())
}

/// Panics on purpose: lets the page's test prove that a panic is reported and survived.
#[unsafe(no_mangle)]
pub extern "C" fn gimbal_test_panic() {
    panic!("a deliberate panic (gimbal_test_panic)");
}
