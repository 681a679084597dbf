//! `gimbal designer`: writes the interactive designer, one self-contained offline HTML page with
//! the synthesis and the nonlinear simulation compiled to WebAssembly (docs/designer.md).

use gimbal::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Write the interactive designer: DIR/designer.html, one offline page (open it in a browser)
///
/// The page runs this tool's own synthesis (Clarabel, the independent re-check) and the nonlinear
/// paper-pitch and paper-yaw experiments in the browser, compiled to WebAssembly, in Web Workers;
/// it loads nothing from the network and works from file://. Its settings are the design file's
/// keys, as form fields and as URL query parameters (designer.html?c2=120&alpha=0.3), with the
/// paper's setting and the shipped examples as presets. It shows the verdict, the vertex gains,
/// the pole map, every condition's margin, the design JSON (as `gimbal design --out` writes it)
/// and the responses against the paper's PI. See docs/designer.md.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory (created if missing); the page is written to DIR/designer.html
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
}

/// The WebAssembly module, as built by `cargo build --profile wasm --target wasm32-wasip1 -p
/// gimbal-wasm` before this crate (empty if it was not: see build.rs).
const MODULE: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/designer.wasm"));

/// The design files shipped in examples/ that the page offers as presets, after the paper's
/// setting (the empty file).
const PRESETS: [(&str, &str, &str); 3] = [
    ("paper", "the paper's setting (sec. 3)", ""),
    ("design-paper", "examples/design-paper.toml", include_str!("../../../examples/design-paper.toml")),
    (
        "design-min-c2",
        "examples/design-min-c2.toml (ref. [23], gain bound 50)",
        include_str!("../../../examples/design-min-c2.toml"),
    ),
];

pub fn run(args: Args) -> Result<()> {
    gimbal::io::check_output_tree(&args.out)?;
    let page = page()?;
    let path = args.out.join("designer.html");
    gimbal::io::write_tree(&args.out, &[(PathBuf::from("designer.html"), page.as_bytes())])?;
    println!(
        "wrote {} ({:.1} MB, WebAssembly module {:.1} MB): open it in a browser, no network needed",
        path.display(),
        page.len() as f64 / 1e6,
        MODULE.len() as f64 / 1e6
    );
    Ok(())
}

/// The page, with the module, the scripts and the presets inlined.
pub fn page() -> Result<String> {
    if MODULE.is_empty() {
        return Err(Error::Io {
            path: PathBuf::from(env!("GIMBAL_DESIGNER_WASM_PATH")),
            action: "this gimbal was built without the designer's WebAssembly module",
            source: std::io::Error::other(
                "build it, then gimbal: `rustup target add wasm32-wasip1 && cargo build --profile wasm \
                 --target wasm32-wasip1 -p gimbal-wasm && cargo build --release -p gimbal-cli` \
                 (docs/designer.md)",
            ),
        });
    }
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
    let wasm = base64::engine::general_purpose::STANDARD.encode(MODULE);
    let worker = include_str!("designer/worker.js");
    let script = include_str!("designer/page.js");
    debug_assert!(!worker.contains("</script") && !script.contains("</script"));
    Ok(include_str!("designer/page.html")
        .replace("{{VERSION}}", env!("CARGO_PKG_VERSION"))
        .replace("{{PRESETS}}", &presets)
        .replace("{{WORKER}}", worker)
        .replace("{{PAGE}}", script)
        .replace("{{WASM}}", &wasm))
}
