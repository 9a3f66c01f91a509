//! Compiles the hand-written C++ references of `cpp/reference.cpp` (see `src/cpp.rs`) with -O3,
//! whatever the cargo profile, so that the reference is the same optimised code in a bench run
//! and in the test that checks it against the Rust code.

fn main() {
    println!("cargo::rerun-if-changed=cpp/reference.cpp");
    cc::Build::new()
        .cpp(true)
        .file("cpp/reference.cpp")
        .opt_level(3)
        .flag_if_supported("-std=c++17")
        .compile("fuzzytrack_cpp_reference");
}
