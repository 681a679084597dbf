//! `gimbal designer`'s local server: the designer page over loopback, answered by the native
//! engine ([`gimbal::designer::handle`], the same code the WebAssembly module runs).
//!
//! Who may drive it: only a page that has the URL's per-run secret, on this machine. The socket is
//! bound to 127.0.0.1 (a random port unless `--port`); every request must name the server itself
//! in `Host` (so that a DNS-rebinding page, whose Host is its own name, is refused), carry no
//! foreign `Origin` (another page's script), and hold the secret (`?key=`, 128 random bits,
//! compared in constant time). A refusal is HTTP 403 and a line on stderr; the secret is never
//! logged. Requests are parsed by `httparse`, one per connection, with bounded headers
//! ([`MAX_HEAD`]), bodies ([`MAX_BODY`]), connections ([`MAX_CONNECTIONS`]) and read time
//! ([`READ_TIMEOUT`]): tiny_http, the obvious crate, reads a header line without any limit, so one
//! local client could make it grow without bound. A panic while answering (a bug) becomes a 500
//! answer naming it, and the server goes on.

use gimbal::error::{Error, Result};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// The largest request head (request line and headers), bytes.
pub const MAX_HEAD: usize = 16 * 1024;
/// The largest request body, bytes (a design TOML or a design JSON is a few tens of kB).
pub const MAX_BODY: usize = 4 * 1024 * 1024;
/// Connections answered at once; more are refused with 503.
pub const MAX_CONNECTIONS: usize = 16;
/// How long a client may take to send its request.
pub const READ_TIMEOUT: Duration = Duration::from_secs(10);
/// The query parameter that carries the secret (page.js's `SECRET_PARAM`).
pub const SECRET_PARAM: &str = "key";

/// A listening designer server.
pub struct Server {
    listener: TcpListener,
    port: u16,
    secret: String,
    page: Arc<String>,
}

impl Server {
    /// Binds 127.0.0.1:`port` (0: a free port chosen by the system) and draws the secret.
    pub fn bind(port: u16, page: String) -> Result<Server> {
        let listener = TcpListener::bind(("127.0.0.1", port)).map_err(|e| Error::Io {
            path: format!("127.0.0.1:{port}").into(),
            action: "cannot listen on",
            source: e,
        })?;
        let port = listener.local_addr().map(|a| a.port()).unwrap_or(port);
        let mut bytes = [0u8; 16];
        getrandom::getrandom(&mut bytes).map_err(|e| Error::Io {
            path: "the system's random source".into(),
            action: "cannot draw a secret from",
            source: std::io::Error::other(e.to_string()),
        })?;
        let secret = bytes.iter().map(|b| format!("{b:02x}")).collect();
        Ok(Server { listener, port, secret, page: Arc::new(page) })
    }

    /// The page's URL, secret included.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/?{SECRET_PARAM}={}", self.port, self.secret)
    }

    /// Answers requests until the process is stopped (Ctrl-C).
    pub fn run(self) -> Result<()> {
        let active = Arc::new(AtomicUsize::new(0));
        let ctx = Arc::new(Context { port: self.port, secret: self.secret, page: self.page });
        for stream in self.listener.incoming() {
            let Ok(mut stream) = stream else { continue };
            if active.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
                active.fetch_sub(1, Ordering::SeqCst);
                let _ = respond(&mut stream, 503, "text/plain", b"busy: too many connections\n", &[]);
                continue;
            }
            let (ctx, count) = (Arc::clone(&ctx), Arc::clone(&active));
            let spawned = std::thread::Builder::new().name("designer-connection".into()).spawn(move || {
                ctx.connection(stream);
                count.fetch_sub(1, Ordering::SeqCst);
            });
            if spawned.is_err() {
                // the closure (and its count) is gone with the failed spawn
                active.fetch_sub(1, Ordering::SeqCst);
            }
        }
        Ok(())
    }
}

struct Context {
    port: u16,
    secret: String,
    page: Arc<String>,
}

/// A request as far as the server needs it.
struct Head {
    method: String,
    path: String,
    query: String,
    host: Option<String>,
    origin: Option<String>,
    content_length: Option<usize>,
    chunked: bool,
    /// Bytes of the body read along with the head.
    body_start: Vec<u8>,
}

enum Refusal {
    /// Answered with this status and message, logged.
    Status(u16, String),
    /// Logged only: the client is gone or too slow.
    Gone(String),
}

impl Context {
    fn connection(&self, mut stream: TcpStream) {
        let peer = stream.peer_addr().map(|a| a.to_string()).unwrap_or_else(|_| "?".into());
        let _ = stream.set_read_timeout(Some(READ_TIMEOUT));
        let _ = stream.set_write_timeout(Some(READ_TIMEOUT));
        let head = match read_head(&mut stream) {
            Ok(h) => h,
            Err(Refusal::Status(code, why)) => {
                eprintln!("designer: refused a request from {peer}: {why} (HTTP {code})");
                let _ = respond(&mut stream, code, "text/plain", format!("{why}\n").as_bytes(), &[]);
                return;
            }
            Err(Refusal::Gone(why)) => {
                eprintln!("designer: dropped a connection from {peer}: {why}");
                return;
            }
        };
        let what = format!("{} {}", head.method, head.path);
        if let Err(why) = self.authorise(&head) {
            eprintln!("designer: refused {what} from {peer}: {why} (HTTP 403)");
            let _ = respond(&mut stream, 403, "text/plain", format!("forbidden: {why}\n").as_bytes(), &[]);
            return;
        }
        let (code, kind, body, extra) = match (head.method.as_str(), head.path.as_str()) {
            ("GET", "/") => (200, "text/html; charset=utf-8", self.page.as_bytes().to_vec(), PAGE_HEADERS),
            ("POST", "/api") => match read_body(&mut stream, &head) {
                Ok(body) => {
                    let (code, answer) = answer(&body);
                    (code, "application/json", answer.into_bytes(), &[][..])
                }
                Err(Refusal::Status(code, why)) => {
                    eprintln!("designer: refused {what} from {peer}: {why} (HTTP {code})");
                    (code, "application/json", error_json(&why).into_bytes(), &[][..])
                }
                Err(Refusal::Gone(why)) => {
                    eprintln!("designer: dropped {what} from {peer}: {why}");
                    return;
                }
            },
            (_, "/" | "/api") => (405, "text/plain", b"method not allowed\n".to_vec(), &[][..]),
            _ => (404, "text/plain", b"not found\n".to_vec(), &[][..]),
        };
        let _ = respond(&mut stream, code, kind, &body, extra);
    }

    /// Whether the request comes from this server's own page (see the module documentation).
    fn authorise(&self, h: &Head) -> std::result::Result<(), String> {
        let me = [format!("127.0.0.1:{}", self.port), format!("localhost:{}", self.port)];
        match &h.host {
            None => return Err("no Host header".into()),
            Some(host) if !me.iter().any(|m| m == host) => {
                return Err(format!("Host {host:?} is not this server ({})", me[0]));
            }
            _ => {}
        }
        if let Some(origin) = &h.origin
            && !me.iter().any(|m| *origin == format!("http://{m}"))
        {
            return Err(format!("a request from another origin ({origin:?})"));
        }
        let given = h.query.split('&').find_map(|kv| kv.strip_prefix(SECRET_PARAM)?.strip_prefix('='));
        match given {
            None => Err("no secret in the URL".into()),
            Some(s) if !same_secret(s.as_bytes(), self.secret.as_bytes()) => Err("wrong secret".into()),
            Some(_) => Ok(()),
        }
    }
}

/// Constant-time comparison (the length of the secret is public).
fn same_secret(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// The page's own headers: what it may load (nothing but its own server) and that the URL (with
/// the secret) is never sent as a referrer.
const PAGE_HEADERS: &[(&str, &str)] = &[
    (
        "Content-Security-Policy",
        "default-src 'none'; script-src 'unsafe-inline'; connect-src 'self'; style-src 'unsafe-inline'; \
         img-src data: blob:; frame-ancestors 'none'",
    ),
    ("Referrer-Policy", "no-referrer"),
    ("X-Frame-Options", "DENY"),
];

fn read_head(stream: &mut TcpStream) -> std::result::Result<Head, Refusal> {
    let mut buf = Vec::with_capacity(4096);
    let mut chunk = [0u8; 4096];
    loop {
        let n = match stream.read(&mut chunk) {
            Ok(0) => return Err(Refusal::Gone("closed before a complete request".into())),
            Ok(n) => n,
            Err(e) => return Err(Refusal::Gone(format!("reading the request: {e}"))),
        };
        buf.extend_from_slice(&chunk[..n]);
        let mut headers = [httparse::EMPTY_HEADER; 64];
        let mut req = httparse::Request::new(&mut headers);
        match req.parse(&buf) {
            Ok(httparse::Status::Complete(len)) => {
                let header = |name: &str| {
                    req.headers
                        .iter()
                        .find(|h| h.name.eq_ignore_ascii_case(name))
                        .map(|h| String::from_utf8_lossy(h.value).trim().to_string())
                };
                let content_length = match header("Content-Length") {
                    None => None,
                    Some(v) => Some(v.parse::<usize>().map_err(|_| {
                        Refusal::Status(400, format!("malformed request: Content-Length {v:?} is not a size"))
                    })?),
                };
                let chunked =
                    header("Transfer-Encoding").is_some_and(|v| v.to_ascii_lowercase().contains("chunked"));
                let target = req.path.unwrap_or("/");
                let (path, query) = target.split_once('?').unwrap_or((target, ""));
                return Ok(Head {
                    method: req.method.unwrap_or("").to_string(),
                    path: path.to_string(),
                    query: query.to_string(),
                    host: header("Host"),
                    origin: header("Origin"),
                    content_length,
                    chunked,
                    body_start: buf[len..].to_vec(),
                });
            }
            Ok(httparse::Status::Partial) if buf.len() > MAX_HEAD => {
                return Err(Refusal::Status(431, format!("request head larger than {MAX_HEAD} bytes")));
            }
            Ok(httparse::Status::Partial) => {}
            Err(httparse::Error::TooManyHeaders) => {
                return Err(Refusal::Status(431, "more than 64 request headers".into()));
            }
            Err(e) => return Err(Refusal::Status(400, format!("malformed request: {e}"))),
        }
    }
}

fn read_body(stream: &mut TcpStream, h: &Head) -> std::result::Result<Vec<u8>, Refusal> {
    if h.chunked {
        return Err(Refusal::Status(411, "chunked bodies are not accepted: send a Content-Length".into()));
    }
    let Some(len) = h.content_length else {
        return Err(Refusal::Status(411, "a request body needs a Content-Length".into()));
    };
    if len > MAX_BODY {
        return Err(Refusal::Status(413, format!("request body of {len} bytes, at most {MAX_BODY}")));
    }
    let mut body = h.body_start.clone();
    body.truncate(len);
    let mut rest = vec![0u8; len - body.len()];
    stream.read_exact(&mut rest).map_err(|e| Refusal::Gone(format!("reading the body: {e}")))?;
    body.extend_from_slice(&rest);
    Ok(body)
}

fn error_json(why: &str) -> String {
    serde_json::json!({ "status": "error", "error": why }).to_string()
}

/// The answer to one API request: `(HTTP status, JSON)`. A request that is not JSON is 400; a
/// panic (a bug, or the deliberate one of `{"op": "test-panic"}`) is 500 with its message.
fn answer(body: &[u8]) -> (u16, String) {
    let Ok(text) = std::str::from_utf8(body) else {
        return (400, error_json("bad request: the body is not UTF-8"));
    };
    match serde_json::from_str::<serde_json::Value>(text) {
        Err(e) => return (400, error_json(&format!("bad request: not JSON: {e}"))),
        Ok(v) if v["op"] == "test-panic" => {
            let r = std::panic::catch_unwind(|| -> String { panic!("a deliberate panic (test-panic)") });
            return (500, panic_json(r.err()));
        }
        Ok(_) => {}
    }
    let request = match gimbal::designer::parse_request(text) {
        Ok(r) => r,
        Err(e) => return (400, error_json(&e)),
    };
    match std::panic::catch_unwind(|| gimbal::designer::answer(&request)) {
        Ok(a) => (200, a),
        Err(p) => (500, panic_json(Some(p))),
    }
}

fn panic_json(p: Option<Box<dyn std::any::Any + Send>>) -> String {
    let msg = p
        .as_ref()
        .and_then(|p| {
            p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned())
        })
        .unwrap_or_else(|| "a panic".into());
    serde_json::json!({ "status": "error", "panic": msg }).to_string()
}

fn respond(
    stream: &mut TcpStream,
    code: u16,
    kind: &str,
    body: &[u8],
    extra: &[(&str, &str)],
) -> std::io::Result<()> {
    let reason = match code {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        411 => "Length Required",
        413 => "Payload Too Large",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        _ => "Service Unavailable",
    };
    let mut head = format!(
        "HTTP/1.1 {code} {reason}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n",
        body.len()
    );
    for (k, v) in extra {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes())?;
    stream.write_all(body)?;
    stream.flush()?;
    // Tell the client we are done, and drain what it still sends (a refused body), so that the
    // close does not reset the connection before it has read the answer.
    let _ = stream.shutdown(std::net::Shutdown::Write);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(200)));
    let mut sink = [0u8; 4096];
    let mut drained = 0usize;
    while let Ok(n) = stream.read(&mut sink) {
        drained += n;
        if n == 0 || drained > MAX_BODY {
            break;
        }
    }
    Ok(())
}

/// Opens `url` in the user's browser, if there is one, without putting the secret on a command
/// line (which every user of the machine can read): the browser is given a private file that
/// redirects to it, removed again after a minute. Returns what was tried, for the message.
pub fn open_browser(url: &str) -> std::result::Result<String, String> {
    let dir = std::env::temp_dir().join(format!("gimbal-designer-{}", std::process::id()));
    let file = dir.join("open.html");
    let write = || -> std::io::Result<()> {
        let mut b = std::fs::DirBuilder::new();
        #[cfg(unix)]
        std::os::unix::fs::DirBuilderExt::mode(&mut b, 0o700);
        // not recursive: a directory someone else made under this name is refused, not used
        b.create(&dir)?;
        let page = format!(
            "<!DOCTYPE html><meta charset=\"utf-8\"><meta name=\"referrer\" content=\"no-referrer\">\
             <meta http-equiv=\"refresh\" content=\"0;url={url}\"><title>gimbal designer</title>\
             <p>Opening the designer: <a href=\"{url}\">{url}</a></p>\n"
        );
        std::fs::write(&file, page)
    };
    write().map_err(|e| format!("cannot write {}: {e}", file.display()))?;
    let target = file.to_string_lossy().into_owned();
    let tried = launch(&target);
    let cleanup = dir.clone();
    std::thread::spawn(move || {
        std::thread::sleep(Duration::from_secs(60));
        let _ = std::fs::remove_dir_all(cleanup);
    });
    if tried.is_err() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    tried
}

fn launch(target: &str) -> std::result::Result<String, String> {
    use std::process::{Command, Stdio};
    let mut candidates: Vec<(String, Vec<String>)> = Vec::new();
    if let Ok(b) = std::env::var("BROWSER")
        && !b.trim().is_empty()
    {
        candidates.push((b, vec![target.into()]));
    }
    if cfg!(target_os = "macos") {
        candidates.push(("open".into(), vec![target.into()]));
    } else if cfg!(windows) {
        candidates.push(("cmd".into(), vec!["/C".into(), "start".into(), "".into(), target.into()]));
    } else if std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some() {
        candidates.push(("xdg-open".into(), vec![target.into()]));
    }
    for (cmd, args) in &candidates {
        let spawned = Command::new(cmd)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn();
        if spawned.is_ok() {
            return Ok(cmd.clone());
        }
    }
    Err(if candidates.is_empty() {
        "no browser found (no display)".into()
    } else {
        "no browser could be started".into()
    })
}
