// The hash of the solver sources that keys the run cache (shared with `build.rs`, which
// `include!`s this file, so the unit tests check the same code the build runs).

use std::path::{Path, PathBuf};

/// 64-bit FNV-1a step over `bytes`, continuing from `h`.
fn fnv1a64_extend(mut h: u64, bytes: &[u8]) -> u64 {
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Every `.rs` file under `dir` (recursively), sorted by path.
pub fn rust_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d)? {
            let p = entry?.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// FNV-1a 64 over every `.rs` file of `roots` (each root's files in sorted path order):
/// the file's path relative to its root, a NUL, its bytes, a NUL. As 16 hex digits.
pub fn source_hash(roots: &[&Path]) -> std::io::Result<String> {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for root in roots {
        for f in rust_files(root)? {
            let rel = f.strip_prefix(root).unwrap_or(&f);
            let rel = rel.to_string_lossy().replace('\\', "/");
            h = fnv1a64_extend(h, rel.as_bytes());
            h = fnv1a64_extend(h, &[0]);
            h = fnv1a64_extend(h, &std::fs::read(&f)?);
            h = fnv1a64_extend(h, &[0]);
        }
    }
    Ok(format!("{h:016x}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(files: &[(&str, &str)]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "slurry-source-hash-{}-{}",
            std::process::id(),
            files.iter().map(|f| f.1.len()).sum::<usize>() + files.len() * 1000
        ));
        let _ = std::fs::remove_dir_all(&dir);
        for (p, text) in files {
            let path = dir.join(p);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, text).unwrap();
        }
        dir
    }

    #[test]
    fn the_hash_changes_with_any_rust_source_and_only_with_those() {
        let a = tree(&[
            ("lib.rs", "fn a() {}"),
            ("m/b.rs", "fn b() {}"),
            ("x.txt", "1"),
        ]);
        let h = source_hash(&[&a]).unwrap();
        assert_eq!(h.len(), 16);
        assert!(h.chars().all(|c| c.is_ascii_hexdigit()));
        assert_eq!(source_hash(&[&a]).unwrap(), h, "deterministic");
        assert_eq!(rust_files(&a).unwrap().len(), 2, "only .rs files");
        std::fs::write(a.join("x.txt"), "2").unwrap();
        assert_eq!(source_hash(&[&a]).unwrap(), h, "other files do not count");
        std::fs::write(a.join("m/b.rs"), "fn b() { }").unwrap();
        let h2 = source_hash(&[&a]).unwrap();
        assert_ne!(h2, h, "a one-byte edit changes the hash");
        std::fs::write(a.join("m/c.rs"), "").unwrap();
        assert_ne!(
            source_hash(&[&a]).unwrap(),
            h2,
            "a new empty file changes the hash"
        );
        std::fs::remove_dir_all(&a).unwrap();
    }

    #[test]
    fn the_build_hashed_the_current_solver_sources() {
        let own = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let core = Path::new(env!("CARGO_MANIFEST_DIR")).join("../mps-core/src");
        assert_eq!(
            source_hash(&[&core, &own]).unwrap(),
            crate::inverse::SOLVER_SOURCE_HASH
        );
    }
}
