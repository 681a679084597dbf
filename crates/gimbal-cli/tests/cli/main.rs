//! The `gimbal` binary end to end: each subcommand on the shipped examples, the bad-input corpus,
//! sharded runs merged, and `reproduce` with its report.

mod bad_inputs;
mod closed_loop;
mod design;
mod reproduce;
mod scenarios;
mod shard;
mod study;
