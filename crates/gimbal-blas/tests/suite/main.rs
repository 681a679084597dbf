//! The BLAS/LAPACK shim against naive references, and Clarabel's SDP path running on it. One test
//! binary: linking is most of a test build.

mod common;

mod blas;
mod clarabel_sdp;
mod lapack;
mod svd_regression;
