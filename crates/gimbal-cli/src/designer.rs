//! `gimbal designer`: the interactive designer, served over loopback with the native engine, or
//! (`--offline`) written as one self-contained HTML page with the synthesis and the nonlinear
//! simulation compiled to WebAssembly (docs/designer.md).

mod server;

use gimbal::error::{Error, Result};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Open the interactive designer: a page on this machine's loopback, answered by this binary
///
/// The page's settings are every key of the design file, as form fields and as URL query
/// parameters (?c2=120&alpha=0.3), with the paper's setting and the shipped examples as presets.
/// It shows the verdict, the vertex gains, the pole map, every condition's margin, the design JSON
/// (as `gimbal design --out` writes it), the loop margins and the nonlinear paper-pitch and
/// paper-yaw experiments against the paper's PI. The server listens on 127.0.0.1 only and answers
/// only its own page (a per-run secret in the URL, Host and Origin checked); Ctrl-C stops it.
/// With --offline, writes DIR/designer.html instead: one page that runs everything in the
/// browser (WebAssembly), loads nothing and works from file:// (for sharing). See docs/designer.md.
#[derive(clap::Args)]
pub struct Args {
    /// Write the offline page DIR/designer.html (WebAssembly) instead of serving the designer
    #[arg(long)]
    offline: bool,
    /// With --offline: output directory (created if missing)
    #[arg(long, value_name = "DIR", default_value = "out", requires = "offline")]
    out: PathBuf,
    /// Port on 127.0.0.1 (default: a free one)
    #[arg(long, default_value_t = 0, conflicts_with = "offline")]
    port: u16,
    /// Print the URL only; do not open a browser
    #[arg(long, conflicts_with = "offline")]
    no_browser: bool,
}

/// The WebAssembly module, as built by `cargo build --profile wasm --target wasm32-wasip1 -p
/// gimbal-wasm` before this crate (empty if it was not: see build.rs).
const MODULE: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/designer.wasm"));

/// The design files shipped in examples/ that the page offers as presets, after the paper's
/// setting (the empty file).
const PRESETS: [(&str, &str, &str); 4] = [
    ("paper", "the paper's setting (sec. 3)", ""),
    ("design-paper", "examples/design-paper.toml", include_str!("../../../examples/design-paper.toml")),
    (
        "design-min-c2",
        "examples/design-min-c2.toml (ref. [23], gain bound 50)",
        include_str!("../../../examples/design-min-c2.toml"),
    ),
    (
        "design-spec",
        "examples/design-spec.toml (to the loop as it runs: 1 kHz, one sample of delay, the search takes seconds)",
        include_str!("../../../examples/design-spec.toml"),
    ),
];

pub fn run(args: Args) -> Result<()> {
    if args.offline {
        return write_offline(&args.out);
    }
    let server = server::Server::bind(args.port, page(Engine::Server)?)?;
    let url = server.url();
    println!("gimbal designer: {url}");
    println!("(the address holds this run's secret: only this page can drive the server; Ctrl-C stops it)");
    if !args.no_browser {
        match server::open_browser(&url) {
            Ok(how) => println!("opened in a browser ({how})"),
            Err(why) => println!("{why}: open the address above in a browser"),
        }
    }
    let _ = std::io::stdout().flush();
    server.run()
}

fn write_offline(out: &Path) -> Result<()> {
    if MODULE.is_empty() {
        return Err(Error::Io {
            path: PathBuf::from(env!("GIMBAL_DESIGNER_WASM_PATH")),
            action: "this gimbal was built without the designer's WebAssembly module",
            source: std::io::Error::other(
                "`gimbal designer` (without --offline) serves the designer from this binary; for the \
                 offline page build the module, then gimbal: `rustup target add wasm32-wasip1 && cargo \
                 build --profile wasm --target wasm32-wasip1 -p gimbal-wasm && cargo build --release -p \
                 gimbal-cli` (docs/designer.md)",
            ),
        });
    }
    gimbal::io::check_output_tree(out)?;
    let page = page(Engine::Wasm)?;
    let path = out.join("designer.html");
    gimbal::io::write_tree(out, &[(PathBuf::from("designer.html"), page.as_bytes())])?;
    println!(
        "wrote {} ({:.1} MB, WebAssembly module {:.1} MB): open it in a browser, no network needed",
        path.display(),
        page.len() as f64 / 1e6,
        MODULE.len() as f64 / 1e6
    );
    Ok(())
}

/// Where the page's requests are answered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Engine {
    /// By the WebAssembly module inlined in the page, in Web Workers (`--offline`).
    Wasm,
    /// By the local server that served the page.
    Server,
}

/// The page, with the scripts, the fields, the presets and (for [`Engine::Wasm`]) the module
/// inlined.
pub fn page(engine: Engine) -> Result<String> {
    let mut presets = Vec::new();
    for (name, title, text) in PRESETS {
        let values =
            gimbal::designer::preset_values(text, Path::new(title.split(' ').next().unwrap_or(name)))?;
        let values: serde_json::Map<String, serde_json::Value> =
            values.into_iter().map(|(k, v)| (k, serde_json::Value::String(v))).collect();
        presets.push(serde_json::json!({ "name": name, "title": title, "values": values }));
    }
    let presets = serde_json::to_string(&presets)
        .map_err(|e| Error::Numerical(format!("cannot serialise the presets: {e}")))?
        // inside <script>: never close the element
        .replace("</", "<\\/");
    use base64::Engine as _;
    let (wasm, worker, kind, connect, note) = match engine {
        Engine::Wasm => (
            base64::engine::general_purpose::STANDARD.encode(MODULE),
            include_str!("designer/worker.js"),
            "wasm",
            "worker-src blob:; script-src 'unsafe-inline' 'wasm-unsafe-eval'",
            "runs offline in this tab: Clarabel SDP + independent re-check + nonlinear simulation, compiled to \
             WebAssembly",
        ),
        Engine::Server => (
            String::new(),
            "",
            "server",
            "connect-src 'self'; script-src 'unsafe-inline'",
            "answered by the gimbal binary that served it (127.0.0.1): Clarabel SDP + independent re-check + \
             nonlinear simulation",
        ),
    };
    let script = include_str!("designer/page.js");
    debug_assert!(!worker.contains("</script") && !script.contains("</script"));
    Ok(include_str!("designer/page.html")
        .replace("{{VERSION}}", env!("CARGO_PKG_VERSION"))
        .replace("{{CSP}}", connect)
        .replace("{{ENGINE}}", kind)
        .replace("{{ENGINE_NOTE}}", note)
        .replace("{{PRESETS}}", &presets)
        .replace("{{FIELDS}}", &gimbal::designer::fields_json().replace("</", "<\\/"))
        .replace("{{WORKER}}", worker)
        .replace("{{PAGE}}", script)
        .replace("{{WASM}}", &wasm))
}
