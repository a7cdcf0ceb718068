//! Build script of `slurry`: hashes the solver sources (every `.rs` file of
//! `crates/mps-core/src` and `crates/slurry/src`) into `SLURRY_SOLVER_HASH`, the key of
//! the forward-run cache (`inverse::SOLVER_SOURCE_HASH`), so that a code change never
//! reuses runs of the old code (docs/inverse-and-reproduce.md).

include!("src/inverse/source_hash.rs");

fn main() {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let own = Path::new(&manifest).join("src");
    let core = Path::new(&manifest).join("../mps-core/src");
    for root in [&own, &core] {
        // A directory makes cargo rerun on any change below it (new files too).
        println!("cargo:rerun-if-changed={}", root.display());
    }
    println!("cargo:rerun-if-changed=build.rs");
    let hash = source_hash(&[&core, &own]).expect("reading the solver sources");
    println!("cargo:rustc-env=SLURRY_SOLVER_HASH={hash}");
}
