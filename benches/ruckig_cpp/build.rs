//! Compiles `shim.cpp` against the headers of the `ruckig` crate's C++ sources.
//!
//! The `ruckig` crate (a dependency of this crate) compiles Ruckig's `.cpp` files into a
//! static library; the shim instantiates `ruckig::Ruckig<5>` from the headers and links
//! against that library. The crate declares no `links` key, so its source directory is
//! found in Cargo's registry (`$CARGO_HOME/registry/src/*/ruckig-<version>`), or given by
//! `RUCKIG_SOURCE_DIR`.

use std::path::PathBuf;

/// Must equal the `=` version pinned in Cargo.toml.
const RUCKIG_VERSION: &str = "0.19.4";

fn ruckig_source_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("RUCKIG_SOURCE_DIR") {
        return Some(PathBuf::from(dir));
    }
    let cargo_home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")))?;
    let registry = cargo_home.join("registry").join("src");
    std::fs::read_dir(registry)
        .ok()?
        .filter_map(Result::ok)
        .map(|index| index.path().join(format!("ruckig-{RUCKIG_VERSION}")))
        .find(|dir| {
            dir.join("include")
                .join("ruckig")
                .join("ruckig.hpp")
                .is_file()
        })
}

fn main() {
    println!("cargo:rerun-if-changed=shim.cpp");
    println!("cargo:rerun-if-env-changed=RUCKIG_SOURCE_DIR");
    let Some(src) = ruckig_source_dir() else {
        panic!(
            "ruckig {RUCKIG_VERSION} sources not found in $CARGO_HOME/registry/src; \
             set RUCKIG_SOURCE_DIR to the crate's directory"
        );
    };
    cc::Build::new()
        .cpp(true)
        .std("c++20")
        .include(src.join("include"))
        .file("shim.cpp")
        .opt_level(3)
        .compile("ruckig_shim");
}
