//! The `gimbal` binary end to end: each subcommand on the shipped examples, the bad-input corpus,
//! sharded runs merged, and `reproduce` with its report.

mod bad_inputs;
mod closed_loop;
mod design;
mod reproduce;
mod scenarios;
mod shard;
mod study;

/// Runs the built `gimbal` binary.
pub fn gimbal(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_gimbal"))
        .args(args)
        .output()
        .expect("cannot run the gimbal binary")
}

/// Bytes as text, for messages.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
