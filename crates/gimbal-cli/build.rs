//! Embeds the designer's WebAssembly module (crates/gimbal-wasm) into `gimbal designer`, if it has
//! been built; see docs/designer.md. The module is built in its own step, for the wasm32-wasip1
//! target, so that the default build needs nothing but the host toolchain:
//!
//! ```sh
//! rustup target add wasm32-wasip1
//! cargo build --profile wasm --target wasm32-wasip1 -p gimbal-wasm
//! ```
//!
//! which writes `target/wasm32-wasip1/wasm/gimbal_wasm.wasm`, the file looked for here
//! (`GIMBAL_DESIGNER_WASM=path` names another). Without it `gimbal designer` says how to build it.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=GIMBAL_DESIGNER_WASM");
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let module = match env::var_os("GIMBAL_DESIGNER_WASM") {
        Some(p) => PathBuf::from(p),
        None => target_dir(&out).join("wasm32-wasip1").join("wasm").join("gimbal_wasm.wasm"),
    };
    let dest = out.join("designer.wasm");
    if module.is_file() {
        println!("cargo:rerun-if-changed={}", module.display());
        fs::copy(&module, &dest).expect("copy the designer module into OUT_DIR");
    } else {
        // Watch the directory the module will appear in (made here, so that cargo can watch it
        // without re-running this script on every build).
        if let Some(dir) = module.parent() {
            let _ = fs::create_dir_all(dir);
            println!("cargo:rerun-if-changed={}", dir.display());
        }
        fs::write(&dest, b"").expect("write OUT_DIR/designer.wasm");
    }
    println!("cargo:rustc-env=GIMBAL_DESIGNER_WASM_PATH={}", module.display());
}

/// The target directory: OUT_DIR is `<target>/<profile>/build/<package>-<hash>/out`.
fn target_dir(out: &Path) -> PathBuf {
    out.ancestors().nth(4).map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("target"))
}
