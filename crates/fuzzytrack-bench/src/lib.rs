//! Support for the criterion benchmarks in `benches/`: the hand-written C++ references they
//! measure against ([`cpp`], compiled from `cpp/reference.cpp` by the build script) and the
//! textbook scenario those references implement ([`textbook`]).
//!
//! `cargo test -p fuzzytrack-bench` runs `tests/cpp_reference.rs`, which checks that each C++
//! reference computes what the Rust code computes; the crate is not among the workspace's
//! default members, so the plain `cargo test` neither builds it nor compiles criterion.

pub mod cpp;
pub mod textbook;
