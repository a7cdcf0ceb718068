//! Bit-exact binary checkpoints of the full particle state, for restart.
//!
//! Layout (all integers and floats little-endian):
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `SMPSCKP2` |
//! | 4 | `u32` dimension `D` |
//! | 8 | `u64` particle count `n` |
//! | 8 + m | `u64` length `m`, then `m` bytes of JSON: step, time, dt (also as exact bit patterns), user `meta` |
//! | n·… | the [`Particles`] arrays in slot order: `id` u32, `pos` D×f64, `vel` D×f64, `kind` u8 code, `phase` u8, `body` u16, `density`, `pressure`, `number_density`, `viscosity`, `shear_rate`, `wall_distance` f64, `free_surface` u8 0/1 |
//! | 8 | `u64` FNV-1a hash of all bytes before it |
//!
//! Floats are stored as their bit patterns, so a loaded state is identical to the saved one
//! (including slot order), and a restarted run continues exactly.

use super::atomic::write_atomic_with;
use crate::particles::{Kind, Particles};
use crate::vecn::Vector;
use serde::Deserialize;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// First 8 bytes of every checkpoint file (the digit is the format version).
const MAGIC: &[u8; 8] = b"SMPSCKP2";
/// Magic + dimension + count + meta length.
const FIXED_HEADER: u64 = 8 + 4 + 8 + 8;
/// Trailing checksum.
const TRAILER: u64 = 8;

/// Full simulation state at the end of one step.
#[derive(Clone, Debug)]
pub struct Checkpoint<const D: usize> {
    /// All particles, in their current slot order.
    pub particles: Particles<D>,
    /// Number of completed time steps.
    pub step: u64,
    /// Simulation time (s).
    pub time_s: f64,
    /// Time step to use next (s).
    pub dt_s: f64,
    /// Free-form metadata (e.g. configuration hash, program version). Stored as JSON via
    /// `serde_json`; floats inside it are not guaranteed bit-exact.
    pub meta: serde_json::Value,
}

/// Why a checkpoint could not be loaded. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read.
    #[error("cannot read checkpoint {}: {source}", .path.display())]
    Io {
        /// The checkpoint file.
        path: PathBuf,
        /// Underlying error.
        source: io::Error,
    },
    /// The file does not start with the checkpoint magic bytes.
    #[error("{} is not a slurry-mps checkpoint (bad magic bytes)", .path.display())]
    BadMagic {
        /// The checkpoint file.
        path: PathBuf,
    },
    /// The file is shorter than its header says (e.g. a copy interrupted part-way).
    #[error(
        "checkpoint {} is truncated: {actual} bytes, expected {expected}",
        .path.display()
    )]
    Truncated {
        /// The checkpoint file.
        path: PathBuf,
        /// Size implied by the header (or the minimum size, if the header is incomplete).
        expected: u64,
        /// Actual file size.
        actual: u64,
    },
    /// The stored checksum does not match the contents.
    #[error(
        "checkpoint {} is corrupted: checksum mismatch (stored {stored:016x}, computed {computed:016x})",
        .path.display()
    )]
    ChecksumMismatch {
        /// The checkpoint file.
        path: PathBuf,
        /// Checksum stored in the file.
        stored: u64,
        /// Checksum of the file's contents.
        computed: u64,
    },
    /// The checkpoint was written by a run of another dimension.
    #[error("checkpoint {} is {found}-D, this run is {expected}-D", .path.display())]
    DimensionMismatch {
        /// The checkpoint file.
        path: PathBuf,
        /// Dimension stored in the file.
        found: u32,
        /// Dimension of the loading program.
        expected: usize,
    },
    /// A particle has a kind code that is not a [`Kind`].
    #[error("checkpoint {}: particle slot {slot} has invalid kind code {code}", .path.display())]
    InvalidKind {
        /// The checkpoint file.
        path: PathBuf,
        /// Slot of the offending particle.
        slot: usize,
        /// The stored code.
        code: u8,
    },
    /// The JSON metadata block is not valid.
    #[error("checkpoint {}: invalid metadata: {source}", .path.display())]
    Meta {
        /// The checkpoint file.
        path: PathBuf,
        /// Underlying error.
        source: serde_json::Error,
    },
    /// Any other inconsistency in the file's structure.
    #[error("checkpoint {} is corrupted: {reason}", .path.display())]
    Corrupt {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// Field names and their order, stored in the metadata for human inspection.
const FIELDS: [&str; 13] = [
    "id",
    "pos",
    "vel",
    "kind",
    "phase",
    "body",
    "density",
    "pressure",
    "number_density",
    "viscosity",
    "shear_rate",
    "wall_distance",
    "free_surface",
];

/// The part of the JSON block that `load` needs.
#[derive(Deserialize)]
struct MetaBlock {
    step: u64,
    time_s_bits: u64,
    dt_s_bits: u64,
    meta: serde_json::Value,
}

impl<const D: usize> Checkpoint<D> {
    /// Write the checkpoint to `path`, replacing it atomically.
    ///
    /// Fails with `InvalidInput` if the particle arrays have inconsistent lengths.
    pub fn save(&self, path: &Path) -> io::Result<()> {
        let p = &self.particles;
        if let Some(e) = super::inconsistent_error(p) {
            return Err(e);
        }
        let json = serde_json::json!({
            "format": "SMPSCKP2",
            "dimension": D,
            "particles": p.len(),
            "fields": FIELDS,
            "step": self.step,
            "time_s": self.time_s,
            "dt_s": self.dt_s,
            "time_s_bits": self.time_s.to_bits(),
            "dt_s_bits": self.dt_s.to_bits(),
            "meta": self.meta,
        });
        let json = serde_json::to_vec(&json).map_err(io::Error::other)?;
        let dim = u32::try_from(D).map_err(io::Error::other)?;
        write_atomic_with(path, |file| {
            let mut w = HashWriter {
                inner: file,
                hash: FNV_OFFSET,
            };
            w.write_all(MAGIC)?;
            w.write_all(&dim.to_le_bytes())?;
            w.write_all(&(p.len() as u64).to_le_bytes())?;
            w.write_all(&(json.len() as u64).to_le_bytes())?;
            w.write_all(&json)?;
            for &x in &p.id {
                w.write_all(&x.to_le_bytes())?;
            }
            for v in [&p.pos, &p.vel] {
                for x in v.iter().flatten() {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
            for &k in &p.kind {
                w.write_all(&[k.code()])?;
            }
            w.write_all(&p.phase)?;
            for &x in &p.body {
                w.write_all(&x.to_le_bytes())?;
            }
            for v in [
                &p.density,
                &p.pressure,
                &p.number_density,
                &p.viscosity,
                &p.shear_rate,
                &p.wall_distance,
            ] {
                for x in v {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
            for &b in &p.free_surface {
                w.write_all(&[u8::from(b)])?;
            }
            let hash = w.hash;
            w.inner.write_all(&hash.to_le_bytes())
        })
    }

    /// Read a checkpoint written by [`Checkpoint::save`] with the same `D`.
    ///
    /// Rejects, with a [`CheckpointError`] naming the file: files that are not checkpoints,
    /// truncated files, checksum mismatches, checkpoints of another dimension, invalid
    /// kind codes and malformed metadata.
    pub fn load(path: &Path) -> Result<Checkpoint<D>, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let header = Header::check::<D>(path, &bytes)?;
        let mut r = Cursor {
            bytes: &bytes,
            pos: header.body_start,
        };
        // The length check of the header guarantees every read below is in bounds.
        let meta: MetaBlock =
            serde_json::from_slice(r.take(header.meta_len)).map_err(|source| {
                CheckpointError::Meta {
                    path: path.to_path_buf(),
                    source,
                }
            })?;
        let particles = read_particles::<D>(path, &mut r, header.n)?;
        debug_assert_eq!(r.pos, header.body_len);
        Ok(Checkpoint {
            particles,
            step: meta.step,
            time_s: f64::from_bits(meta.time_s_bits),
            dt_s: f64::from_bits(meta.dt_s_bits),
            meta: meta.meta,
        })
    }
}

/// The checked fixed header of a checkpoint file: where the body starts and ends.
struct Header {
    /// Particles.
    n: usize,
    /// Bytes of the JSON metadata block.
    meta_len: usize,
    /// Offset of the metadata block (just after the fixed header fields).
    body_start: usize,
    /// Offset of the checksum trailer.
    body_len: usize,
}

impl Header {
    /// Magic, plausible dimension and size, exact length, checksum, then the dimension
    /// against `D` — in that order, so a corrupt file is reported as corrupt rather than
    /// as another dimension.
    fn check<const D: usize>(path: &Path, bytes: &[u8]) -> Result<Header, CheckpointError> {
        let pb = || path.to_path_buf();
        let actual = bytes.len() as u64;
        let truncated = |expected| CheckpointError::Truncated {
            path: pb(),
            expected,
            actual,
        };
        let corrupt = |reason: String| CheckpointError::Corrupt { path: pb(), reason };
        let m = bytes.len().min(MAGIC.len());
        if bytes[..m] != MAGIC[..m] {
            return Err(CheckpointError::BadMagic { path: pb() });
        }
        if actual < FIXED_HEADER + TRAILER {
            return Err(truncated(FIXED_HEADER + TRAILER));
        }
        let mut r = Cursor { bytes, pos: 8 };
        let dim = r.u32();
        let n = r.u64();
        let meta_len = r.u64();
        if !(1..=3).contains(&dim) {
            return Err(corrupt(format!("implausible dimension {dim}")));
        }
        let per_particle = 4 + 16 * u64::from(dim) + 1 + 1 + 2 + 6 * 8 + 1;
        let expected = n
            .checked_mul(per_particle)
            .and_then(|b| b.checked_add(FIXED_HEADER + TRAILER))
            .and_then(|b| b.checked_add(meta_len))
            .ok_or_else(|| corrupt(format!("implausible header ({n} particles)")))?;
        if actual < expected {
            return Err(truncated(expected));
        }
        if actual > expected {
            return Err(corrupt(format!(
                "{} bytes of trailing data after the checksum",
                actual - expected
            )));
        }
        let body_len = bytes.len() - TRAILER as usize;
        let stored = u64::from_le_bytes(bytes[body_len..].try_into().expect("8 bytes"));
        let computed = fnv1a(FNV_OFFSET, &bytes[..body_len]);
        if stored != computed {
            return Err(CheckpointError::ChecksumMismatch {
                path: pb(),
                stored,
                computed,
            });
        }
        if dim as usize != D {
            return Err(CheckpointError::DimensionMismatch {
                path: pb(),
                found: dim,
                expected: D,
            });
        }
        Ok(Header {
            n: n as usize,
            meta_len: meta_len as usize,
            body_start: r.pos,
            body_len,
        })
    }
}

/// The particle arrays of a checked checkpoint body, in the order [`Checkpoint::save`]
/// writes them; kind codes and free-surface bytes are validated.
fn read_particles<const D: usize>(
    path: &Path,
    r: &mut Cursor<'_>,
    n: usize,
) -> Result<Particles<D>, CheckpointError> {
    let mut p = Particles::<D>::new();
    p.id = (0..n).map(|_| r.u32()).collect();
    p.pos = (0..n).map(|_| r.vector()).collect();
    p.vel = (0..n).map(|_| r.vector()).collect();
    p.kind = r
        .take(n)
        .iter()
        .enumerate()
        .map(|(slot, &code)| {
            Kind::from_code(code).ok_or_else(|| CheckpointError::InvalidKind {
                path: path.to_path_buf(),
                slot,
                code,
            })
        })
        .collect::<Result<_, _>>()?;
    p.phase = r.take(n).to_vec();
    p.body = (0..n).map(|_| u16::from_le_bytes(r.array::<2>())).collect();
    p.density = (0..n).map(|_| r.f64()).collect();
    p.pressure = (0..n).map(|_| r.f64()).collect();
    p.number_density = (0..n).map(|_| r.f64()).collect();
    p.viscosity = (0..n).map(|_| r.f64()).collect();
    p.shear_rate = (0..n).map(|_| r.f64()).collect();
    p.wall_distance = (0..n).map(|_| r.f64()).collect();
    p.free_surface = r
        .take(n)
        .iter()
        .enumerate()
        .map(|(slot, &b)| match b {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(CheckpointError::Corrupt {
                path: path.to_path_buf(),
                reason: format!("particle slot {slot} has free_surface byte {b}"),
            }),
        })
        .collect::<Result<_, _>>()?;
    Ok(p)
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// 64-bit FNV-1a of `bytes`, continuing from `hash`.
fn fnv1a(mut hash: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(FNV_PRIME);
    }
    hash
}

/// Writer that hashes everything passing through it.
struct HashWriter<'a, W: Write> {
    inner: &'a mut W,
    hash: u64,
}

impl<W: Write> Write for HashWriter<'_, W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hash = fnv1a(self.hash, &buf[..n]);
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// Sequential reader over a buffer whose length has already been validated.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, len: usize) -> &'a [u8] {
        let s = &self.bytes[self.pos..self.pos + len];
        self.pos += len;
        s
    }
    fn array<const N: usize>(&mut self) -> [u8; N] {
        self.take(N).try_into().expect("slice of length N")
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.array())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.array())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.array())
    }
    fn vector<const D: usize>(&mut self) -> Vector<D> {
        let mut v = [0.0; D];
        for x in &mut v {
            *x = self.f64();
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_dir;

    fn sample<const D: usize>(n: usize) -> Checkpoint<D> {
        let mut p = Particles::<D>::new();
        for i in 0..n {
            let mut x = [0.0; D];
            for (k, xk) in x.iter_mut().enumerate() {
                *xk = (i as f64 + 0.1 * k as f64).sqrt() / 7.0;
            }
            let kind = [Kind::Fluid, Kind::Wall, Kind::Dummy][i % 3];
            p.push(x, kind, 1000.0 + i as f64 / 3.0);
            p.vel[i] = [(i as f64).cos() * 1e-3; D];
            p.phase[i] = (i % 4) as u8;
            p.body[i] = (i * 257 % 65536) as u16;
            p.pressure[i] = (i as f64).sin() * 1e5;
            p.number_density[i] = 6.0 + 1e-12 * i as f64;
            p.viscosity[i] = 1e-3 * (1.0 + i as f64).ln();
            p.shear_rate[i] = 1.0 / (1.0 + i as f64);
            p.free_surface[i] = i % 5 == 0;
        }
        if n > 2 {
            p.pressure[1] = -0.0;
            p.shear_rate[2] = f64::from_bits(0x7ff8_dead_beef_0001); // NaN with payload
            p.permute(&(0..n).rev().collect::<Vec<_>>());
        }
        Checkpoint {
            particles: p,
            step: 123_456_789_012,
            time_s: 0.1 + 0.2,
            dt_s: 1.0 / 3.0 * 1e-4,
            meta: serde_json::json!({"config": "dam-break", "seed": 42}),
        }
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn assert_identical<const D: usize>(a: &Checkpoint<D>, b: &Checkpoint<D>) {
        let (p, q) = (&a.particles, &b.particles);
        assert_eq!(p.id, q.id);
        let flat = |v: &[Vector<D>]| bits(&v.iter().flatten().copied().collect::<Vec<_>>());
        assert_eq!(flat(&p.pos), flat(&q.pos));
        assert_eq!(flat(&p.vel), flat(&q.vel));
        assert_eq!(p.kind, q.kind);
        assert_eq!(p.phase, q.phase);
        assert_eq!(p.body, q.body);
        assert_eq!(bits(&p.density), bits(&q.density));
        assert_eq!(bits(&p.pressure), bits(&q.pressure));
        assert_eq!(bits(&p.number_density), bits(&q.number_density));
        assert_eq!(bits(&p.viscosity), bits(&q.viscosity));
        assert_eq!(bits(&p.shear_rate), bits(&q.shear_rate));
        assert_eq!(p.free_surface, q.free_surface);
        assert_eq!(a.step, b.step);
        assert_eq!(a.time_s.to_bits(), b.time_s.to_bits());
        assert_eq!(a.dt_s.to_bits(), b.dt_s.to_bits());
        assert_eq!(a.meta, b.meta);
    }

    fn round_trip<const D: usize>(n: usize) {
        let dir = test_dir("ckp");
        let path = dir.join("state.ckp");
        let c = sample::<D>(n);
        c.save(&path).unwrap();
        let back = Checkpoint::<D>::load(&path).unwrap();
        assert_identical(&c, &back);
        // Deterministic bytes: saving the loaded state reproduces the file.
        let path2 = dir.join("again.ckp");
        back.save(&path2).unwrap();
        assert_eq!(
            std::fs::read(&path).unwrap(),
            std::fs::read(&path2).unwrap()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn round_trip_2d_bit_exact() {
        round_trip::<2>(100);
    }

    #[test]
    fn round_trip_3d_bit_exact() {
        round_trip::<3>(77);
    }

    #[test]
    fn round_trip_empty() {
        round_trip::<3>(0);
    }

    #[test]
    fn flipped_byte_detected_everywhere() {
        let dir = test_dir("ckp-flip");
        let path = dir.join("c.ckp");
        sample::<2>(10).save(&path).unwrap();
        let good = std::fs::read(&path).unwrap();
        // Flip one bit in each byte position in turn (skipping the magic): every change must
        // be rejected, whatever the position.
        for i in 8..good.len() {
            let mut bad = good.clone();
            bad[i] ^= 0x10;
            std::fs::write(&path, &bad).unwrap();
            let e = Checkpoint::<2>::load(&path).unwrap_err();
            assert!(e.to_string().contains("c.ckp"), "{e}");
        }
        let mut bad = good.clone();
        let mid = good.len() / 2;
        bad[mid] ^= 1;
        std::fs::write(&path, &bad).unwrap();
        let e = Checkpoint::<2>::load(&path).unwrap_err();
        assert!(matches!(e, CheckpointError::ChecksumMismatch { .. }), "{e}");
        assert!(e.to_string().contains("checksum mismatch"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn truncation_detected() {
        let dir = test_dir("ckp-trunc");
        let path = dir.join("c.ckp");
        sample::<3>(10).save(&path).unwrap();
        let good = std::fs::read(&path).unwrap();
        for len in [0, 5, 20, 40, good.len() / 2, good.len() - 1] {
            std::fs::write(&path, &good[..len]).unwrap();
            let e = Checkpoint::<3>::load(&path).unwrap_err();
            assert!(matches!(e, CheckpointError::Truncated { .. }), "{len}: {e}");
            assert!(e.to_string().contains("c.ckp is truncated"), "{e}");
        }
        let mut long = good.clone();
        long.push(0);
        std::fs::write(&path, &long).unwrap();
        assert!(matches!(
            Checkpoint::<3>::load(&path).unwrap_err(),
            CheckpointError::Corrupt { .. }
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn dimension_mismatch_and_bad_magic_detected() {
        let dir = test_dir("ckp-dim");
        let path = dir.join("c3.ckp");
        sample::<3>(4).save(&path).unwrap();
        let e = Checkpoint::<2>::load(&path).unwrap_err();
        assert!(
            matches!(
                e,
                CheckpointError::DimensionMismatch {
                    found: 3,
                    expected: 2,
                    ..
                }
            ),
            "{e}"
        );
        assert_eq!(
            e.to_string(),
            format!("checkpoint {} is 3-D, this run is 2-D", path.display())
        );
        let junk = dir.join("junk.ckp");
        std::fs::write(&junk, b"SMPSVTU1 and more bytes than the header needs..").unwrap();
        let e = Checkpoint::<2>::load(&junk).unwrap_err();
        assert!(matches!(e, CheckpointError::BadMagic { .. }), "{e}");
        assert!(e.to_string().contains("junk.ckp"), "{e}");
        let e = Checkpoint::<2>::load(&dir.join("missing.ckp")).unwrap_err();
        assert!(matches!(e, CheckpointError::Io { .. }), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn invalid_kind_detected() {
        let dir = test_dir("ckp-kind");
        let path = dir.join("k.ckp");
        let c = sample::<2>(6);
        c.save(&path).unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        // Locate the kind array: header, meta, then id (4n) + pos + vel (2 * 16n).
        let meta_len = u64::from_le_bytes(bytes[20..28].try_into().unwrap()) as usize;
        let kind_at = 28 + meta_len + 4 * 6 + 2 * 16 * 6;
        assert_eq!(bytes[kind_at], c.particles.kind[0].code());
        bytes[kind_at + 2] = 9;
        let body = bytes.len() - 8;
        let sum = fnv1a(FNV_OFFSET, &bytes[..body]);
        bytes[body..].copy_from_slice(&sum.to_le_bytes());
        std::fs::write(&path, &bytes).unwrap();
        let e = Checkpoint::<2>::load(&path).unwrap_err();
        assert!(
            matches!(
                e,
                CheckpointError::InvalidKind {
                    slot: 2,
                    code: 9,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("k.ckp"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn inconsistent_particles_not_saved() {
        let dir = test_dir("ckp-bad");
        let mut c = sample::<2>(3);
        c.particles.body.pop();
        let path = dir.join("x.ckp");
        assert_eq!(
            c.save(&path).unwrap_err().kind(),
            io::ErrorKind::InvalidInput
        );
        assert!(!path.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn fnv1a_reference_values() {
        assert_eq!(fnv1a(FNV_OFFSET, b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(FNV_OFFSET, b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(FNV_OFFSET, b"foobar"), 0x8594_4171_f739_67e8);
    }
}
