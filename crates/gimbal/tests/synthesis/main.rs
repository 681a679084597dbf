//! The LMI synthesis: the paper's design, the modes, the tables, and designs checked in simulation.

mod support;

mod modes;
mod paper;
mod pi_best;
mod simulation;
mod tables;
