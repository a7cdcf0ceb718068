//! Binary VTK XML UnstructuredGrid (`.vtu`) snapshots, readable by ParaView.
//!
//! Each particle is one `VTK_VERTEX` cell. All arrays are stored raw (uncompressed,
//! little-endian) in an `<AppendedData encoding="raw">` block with 64-bit block-size
//! headers. Particles are written in creation-id order ([`Particles::slots_by_id`]), so the
//! point index of a particle is the same in every snapshot as long as none are added or
//! removed.

use super::atomic::write_atomic_with;
use super::text::{find_tags, Tag};
use crate::particles::Particles;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// Scalar type of a data array.
#[derive(Clone, Copy)]
enum Ty {
    F64,
    I64,
    U32,
    U8,
}

impl Ty {
    fn name(self) -> &'static str {
        match self {
            Ty::F64 => "Float64",
            Ty::I64 => "Int64",
            Ty::U32 => "UInt32",
            Ty::U8 => "UInt8",
        }
    }
    fn size(self) -> u64 {
        match self {
            Ty::F64 | Ty::I64 => 8,
            Ty::U32 => 4,
            Ty::U8 => 1,
        }
    }
}

/// What goes into one appended block.
#[derive(Clone, Copy)]
enum Src {
    Time,
    Points,
    Velocity,
    Pressure,
    NumberDensity,
    Viscosity,
    ShearRate,
    Density,
    Kind,
    Phase,
    FreeSurface,
    Id,
    Connectivity,
    Offsets,
    Types,
    /// Caller-supplied scalar array number k.
    Extra(usize),
}

/// XML section holding an array.
#[derive(Clone, Copy, PartialEq)]
enum Section {
    FieldData,
    PointData,
    Points,
    Cells,
}

/// Every array of the file, in XML (and appended-data) order.
const ARRAYS: [(Section, &str, Ty, u64, Src); 15] = [
    (Section::FieldData, "TIME", Ty::F64, 1, Src::Time),
    (Section::PointData, "velocity", Ty::F64, 3, Src::Velocity),
    (Section::PointData, "pressure", Ty::F64, 1, Src::Pressure),
    (
        Section::PointData,
        "number_density",
        Ty::F64,
        1,
        Src::NumberDensity,
    ),
    (Section::PointData, "viscosity", Ty::F64, 1, Src::Viscosity),
    (Section::PointData, "shear_rate", Ty::F64, 1, Src::ShearRate),
    (Section::PointData, "density", Ty::F64, 1, Src::Density),
    (Section::PointData, "kind", Ty::U8, 1, Src::Kind),
    (Section::PointData, "phase", Ty::U8, 1, Src::Phase),
    (
        Section::PointData,
        "free_surface",
        Ty::U8,
        1,
        Src::FreeSurface,
    ),
    (Section::PointData, "id", Ty::U32, 1, Src::Id),
    (Section::Points, "Points", Ty::F64, 3, Src::Points),
    (
        Section::Cells,
        "connectivity",
        Ty::I64,
        1,
        Src::Connectivity,
    ),
    (Section::Cells, "offsets", Ty::I64, 1, Src::Offsets),
    (Section::Cells, "types", Ty::U8, 1, Src::Types),
];

/// Write particle set `p` at simulation time `time_s` (s) as a binary `.vtu` file.
///
/// Points and `velocity` have 3 components (z = 0 when `D == 2`). Point data: `velocity`,
/// `pressure`, `number_density`, `viscosity`, `shear_rate`, `density` (Float64), `kind`
/// ([`crate::particles::Kind::code`]), `phase`, `free_surface` (0/1) (UInt8) and `id`
/// (UInt32); field data `TIME` (Float64). The file is replaced atomically.
///
/// Fails with `InvalidInput` if `D` is not 1, 2 or 3 or the particle arrays have
/// inconsistent lengths.
pub fn write_vtu<const D: usize>(path: &Path, p: &Particles<D>, time_s: f64) -> io::Result<()> {
    write_vtu_with(path, p, time_s, &[])
}

/// A caller-supplied per-particle scalar array for [`write_vtu_with`]: name and one
/// value per particle slot.
pub type ExtraField = (String, Vec<f64>);

/// The array table with `extra` Float64 point arrays appended to the point data.
fn arrays(extra: &[ExtraField]) -> Vec<(Section, String, Ty, u64, Src)> {
    let mut v: Vec<(Section, String, Ty, u64, Src)> = Vec::new();
    for &(sec, name, ty, comps, src) in &ARRAYS {
        if sec == Section::Points {
            for (k, (n, _)) in extra.iter().enumerate() {
                v.push((Section::PointData, n.clone(), Ty::F64, 1, Src::Extra(k)));
            }
        }
        v.push((sec, name.to_string(), ty, comps, src));
    }
    v
}

/// [`write_vtu`] plus extra Float64 point arrays (e.g. a flowing/immobile flag), each
/// with one value per particle slot.
pub fn write_vtu_with<const D: usize>(
    path: &Path,
    p: &Particles<D>,
    time_s: f64,
    extra: &[ExtraField],
) -> io::Result<()> {
    if let Some((n, _)) = extra.iter().find(|(_, v)| v.len() != p.len()) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("extra VTU field '{n}' does not have one value per particle"),
        ));
    }
    if !(1..=3).contains(&D) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("cannot write {D}-D particles to VTU"),
        ));
    }
    if let Some(e) = super::inconsistent_error(p) {
        return Err(e);
    }
    let n = p.len();
    let table = arrays(extra);
    let header = xml_header(n as u64, &table);
    let order = p.slots_by_id();
    write_atomic_with(path, |w| {
        w.write_all(header.as_bytes())?;
        for &(_, _, ty, comps, src) in &table {
            let tuples = if matches!(src, Src::Time) {
                1
            } else {
                n as u64
            };
            w.write_all(&(tuples * comps * ty.size()).to_le_bytes())?;
            write_block(w, src, p, &order, time_s, extra)?;
        }
        w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")
    })
}

/// The XML part of the file, up to and including the `_` that starts the raw data.
fn xml_header(n: u64, table: &[(Section, String, Ty, u64, Src)]) -> String {
    let mut s = String::new();
    let mut offset = 0u64;
    let mut open = None;
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n  <UnstructuredGrid>\n",
    );
    for (section, name, ty, comps, src) in table {
        let (section, ty, comps, src) = (*section, *ty, *comps, *src);
        if open != Some(section) {
            close_section(&mut s, open);
            match section {
                Section::FieldData => s.push_str("    <FieldData>\n"),
                Section::PointData => {
                    let _ = writeln!(
                        s,
                        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n      \
                         <PointData Scalars=\"pressure\" Vectors=\"velocity\">"
                    );
                }
                Section::Points => s.push_str("      <Points>\n"),
                Section::Cells => s.push_str("      <Cells>\n"),
            }
            open = Some(section);
        }
        let indent = if section == Section::FieldData { 6 } else { 8 };
        let tuples = if matches!(src, Src::Time) { 1 } else { n };
        let _ = write!(
            s,
            "{:indent$}<DataArray type=\"{}\" Name=\"{name}\"",
            "",
            ty.name()
        );
        if section == Section::FieldData {
            let _ = write!(s, " NumberOfTuples=\"1\"");
        }
        if comps != 1 {
            let _ = write!(s, " NumberOfComponents=\"{comps}\"");
        }
        let _ = writeln!(s, " format=\"appended\" offset=\"{offset}\"/>");
        offset += 8 + tuples * comps * ty.size();
    }
    close_section(&mut s, open);
    s.push_str("    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _");
    s
}

fn close_section(s: &mut String, open: Option<Section>) {
    match open {
        None => {}
        Some(Section::FieldData) => s.push_str("    </FieldData>\n"),
        Some(Section::PointData) => s.push_str("      </PointData>\n"),
        Some(Section::Points) => s.push_str("      </Points>\n"),
        Some(Section::Cells) => s.push_str("      </Cells>\n"),
    }
}

/// Write the payload of one appended block (without its size header).
fn write_block<const D: usize>(
    w: &mut BufWriter<File>,
    src: Src,
    p: &Particles<D>,
    order: &[usize],
    time_s: f64,
    extra: &[ExtraField],
) -> io::Result<()> {
    let f64s = |w: &mut BufWriter<File>, v: &[f64]| -> io::Result<()> {
        for &i in order {
            w.write_all(&v[i].to_le_bytes())?;
        }
        Ok(())
    };
    let u8s = |w: &mut BufWriter<File>, f: &dyn Fn(usize) -> u8| -> io::Result<()> {
        for &i in order {
            w.write_all(&[f(i)])?;
        }
        Ok(())
    };
    let vec3 = |w: &mut BufWriter<File>, v: &[[f64; D]]| -> io::Result<()> {
        for &i in order {
            let mut x = [0.0; 3];
            x[..D].copy_from_slice(&v[i]); // D <= 3 was checked by `write_vtu`
            for c in x {
                w.write_all(&c.to_le_bytes())?;
            }
        }
        Ok(())
    };
    match src {
        Src::Time => w.write_all(&time_s.to_le_bytes()),
        Src::Points => vec3(w, &p.pos),
        Src::Velocity => vec3(w, &p.vel),
        Src::Pressure => f64s(w, &p.pressure),
        Src::NumberDensity => f64s(w, &p.number_density),
        Src::Viscosity => f64s(w, &p.viscosity),
        Src::ShearRate => f64s(w, &p.shear_rate),
        Src::Density => f64s(w, &p.density),
        Src::Extra(k) => f64s(w, &extra[k].1),
        Src::Kind => u8s(w, &|i| p.kind[i].code()),
        Src::Phase => u8s(w, &|i| p.phase[i]),
        Src::FreeSurface => u8s(w, &|i| u8::from(p.free_surface[i])),
        Src::Id => {
            for &i in order {
                w.write_all(&p.id[i].to_le_bytes())?;
            }
            Ok(())
        }
        Src::Connectivity | Src::Offsets => {
            let first = if matches!(src, Src::Offsets) { 1 } else { 0 };
            for c in first..order.len() as i64 + first {
                w.write_all(&c.to_le_bytes())?;
            }
            Ok(())
        }
        Src::Types => {
            for _ in order {
                w.write_all(&[VTK_VERTEX])?;
            }
            Ok(())
        }
    }
}

/// Read back the point coordinates and the `pressure` array of a `.vtu` file written by
/// [`write_vtu`] (raw appended data, UInt64 headers, little-endian). Not a general VTU
/// reader: meant for tests and tools that inspect this crate's own output.
pub fn read_vtu_points(path: &Path) -> io::Result<(Vec<[f64; 3]>, Vec<f64>)> {
    let file = VtuFile::open(path)?;
    let coords = file.f64_array("Points", None, 3)?;
    let points = coords.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let pressure = file.f64_array("PointData", Some("pressure"), 1)?;
    Ok((points, pressure))
}

/// A `.vtu` file in memory, split into its XML header and raw appended data.
struct VtuFile<'p> {
    path: &'p Path,
    bytes: Vec<u8>,
    header: String,
    /// Offset of the first byte after the `_` marker.
    data_start: usize,
    points: u64,
}

impl<'p> VtuFile<'p> {
    fn open(path: &'p Path) -> io::Result<Self> {
        let bytes = std::fs::read(path)
            .map_err(|e| io::Error::new(e.kind(), format!("reading {}: {e}", path.display())))?;
        let bad = |msg: &str| invalid(path, msg);
        let marker = b"<AppendedData";
        let app = find_bytes(&bytes, marker).ok_or_else(|| bad("no <AppendedData> block"))?;
        let header = std::str::from_utf8(&bytes[..app])
            .map_err(|_| bad("XML header is not UTF-8"))?
            .to_string();
        let tag_end = app + find_bytes(&bytes[app..], b">").ok_or_else(|| bad("bad tag"))?;
        let tag = String::from_utf8_lossy(&bytes[app..=tag_end]);
        if find_tags(&tag, "AppendedData")
            .first()
            .and_then(|t| t.get("encoding"))
            != Some("raw")
        {
            return Err(bad("appended data is not raw-encoded"));
        }
        let underscore = tag_end
            + find_bytes(&bytes[tag_end..], b"_").ok_or_else(|| bad("no '_' data marker"))?;
        let vtk = find_tags(&header, "VTKFile");
        let vtk = vtk.first().ok_or_else(|| bad("no <VTKFile> tag"))?;
        if vtk.get("type") != Some("UnstructuredGrid")
            || vtk.get("byte_order") != Some("LittleEndian")
            || vtk.get("header_type") != Some("UInt64")
        {
            return Err(bad(
                "expected a little-endian UnstructuredGrid with UInt64 headers",
            ));
        }
        let points = find_tags(&header, "Piece")
            .first()
            .and_then(|t| t.get("NumberOfPoints"))
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| bad("no NumberOfPoints"))?;
        Ok(Self {
            path,
            bytes,
            header,
            data_start: underscore + 1,
            points,
        })
    }

    /// The `<DataArray>` tag in `section`, the first one or the one called `name`.
    fn array_tag(&self, section: &str, name: Option<&str>) -> io::Result<Tag> {
        let what = name.unwrap_or(section);
        let sec = find_tags(&self.header, section);
        let sec = sec
            .first()
            .ok_or_else(|| invalid(self.path, &format!("no <{section}> section")))?;
        let close = format!("</{section}>");
        let end = self.header[sec.end..]
            .find(&close)
            .map_or(self.header.len(), |i| sec.end + i);
        find_tags(&self.header[sec.end..end], "DataArray")
            .into_iter()
            .find(|t| name.is_none() || t.get("Name") == name)
            .ok_or_else(|| invalid(self.path, &format!("no array `{what}`")))
    }

    /// Raw payload of array `name` in `section`, checked to be `comps`-component Float64
    /// with one tuple per point.
    fn f64_array(&self, section: &str, name: Option<&str>, comps: u64) -> io::Result<Vec<f64>> {
        let tag = self.array_tag(section, name)?;
        let what = name.unwrap_or(section);
        let bad = |msg: &str| invalid(self.path, &format!("array `{what}`: {msg}"));
        if tag.get("format") != Some("appended") || tag.get("type") != Some("Float64") {
            return Err(bad("expected appended Float64 data"));
        }
        let nc: u64 = tag
            .get("NumberOfComponents")
            .map_or(Some(1), |s| s.parse().ok())
            .ok_or_else(|| bad("bad NumberOfComponents"))?;
        if nc != comps {
            return Err(bad("unexpected number of components"));
        }
        let offset: u64 = tag
            .get("offset")
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| bad("missing offset"))?;
        let data = self
            .block(offset)
            .ok_or_else(|| bad("block out of range"))?;
        if data.len() as u64 != self.points * comps * 8 {
            return Err(bad("block size does not match the number of points"));
        }
        Ok(data
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    /// Payload of the appended block at `offset` (after its UInt64 size header).
    fn block(&self, offset: u64) -> Option<&[u8]> {
        let start = self.data_start.checked_add(usize::try_from(offset).ok()?)?;
        let size = self.bytes.get(start..start.checked_add(8)?)?;
        let size = usize::try_from(u64::from_le_bytes(size.try_into().ok()?)).ok()?;
        self.bytes.get(start + 8..(start + 8).checked_add(size)?)
    }
}

fn find_bytes(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn invalid(path: &Path, msg: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!("{}: {msg}", path.display()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_dir;
    use crate::particles::Kind;

    fn sample<const D: usize>(n: usize) -> Particles<D> {
        let mut p = Particles::<D>::new();
        for i in 0..n {
            let mut x = [0.0; D];
            for (k, xk) in x.iter_mut().enumerate() {
                *xk = (i as f64 * 0.1 + k as f64) / 3.0 - 1e-9 * i as f64;
            }
            let kind = [Kind::Fluid, Kind::Wall, Kind::Dummy][i % 3];
            p.push(x, kind, 1000.0 + i as f64);
            p.pressure[i] = (i as f64).sin() * 1e5 / 7.0;
            p.vel[i] = [0.5 - i as f64; D];
            p.free_surface[i] = i % 2 == 0;
        }
        p
    }

    fn check_round_trip<const D: usize>(p: &Particles<D>) {
        let dir = test_dir("vtu");
        let path = dir.join("snap.vtu");
        write_vtu(&path, p, 1.25).unwrap();
        let (pts, pr) = read_vtu_points(&path).unwrap();
        let order = p.slots_by_id();
        assert_eq!(pts.len(), p.len());
        assert_eq!(pr.len(), p.len());
        for (j, &i) in order.iter().enumerate() {
            let mut want = [0.0f64; 3];
            want[..D].copy_from_slice(&p.pos[i]);
            assert_eq!(pts[j].map(f64::to_bits), want.map(f64::to_bits));
            assert_eq!(pr[j].to_bits(), p.pressure[i].to_bits());
        }
        let file = VtuFile::open(&path).unwrap();
        let time = file.array_tag("FieldData", Some("TIME")).unwrap();
        let t = file.block(time.get("offset").unwrap().parse().unwrap());
        assert_eq!(t, Some(&1.25f64.to_le_bytes()[..]));
        let id = file.array_tag("PointData", Some("id")).unwrap();
        let ids = file
            .block(id.get("offset").unwrap().parse().unwrap())
            .unwrap();
        assert_eq!(ids.len(), 4 * p.len());
        for (j, &i) in order.iter().enumerate() {
            assert_eq!(ids[4 * j..4 * j + 4], p.id[i].to_le_bytes());
        }
        let kind = file.array_tag("PointData", Some("kind")).unwrap();
        let kinds = file
            .block(kind.get("offset").unwrap().parse().unwrap())
            .unwrap();
        let want: Vec<u8> = order.iter().map(|&i| p.kind[i].code()).collect();
        assert_eq!(kinds, &want[..]);
        let vel = file.f64_array("PointData", Some("velocity"), 3).unwrap();
        assert_eq!(vel.len(), 3 * p.len());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn round_trip_2d() {
        let mut p = sample::<2>(50);
        p.pos[3] = [-0.0, f64::MIN_POSITIVE / 4.0];
        p.pressure[4] = f64::NAN;
        check_round_trip(&p);
    }

    #[test]
    fn round_trip_3d_permuted() {
        let mut p = sample::<3>(41);
        let order: Vec<usize> = (0..41).map(|i| (i * 17) % 41).collect();
        p.permute(&order);
        check_round_trip(&p);
    }

    #[test]
    fn empty_set() {
        check_round_trip(&Particles::<3>::new());
    }

    #[test]
    fn header_offsets_follow_block_sizes() {
        let n = 10u64;
        let extra = vec![("flag".to_string(), vec![0.0; n as usize])];
        let table = arrays(&extra);
        let h = xml_header(n, &table);
        let tags = find_tags(&h, "DataArray");
        assert_eq!(tags.len(), ARRAYS.len() + 1);
        assert!(tags.iter().any(|t| t.get("Name") == Some("flag")));
        let mut expect = 0u64;
        for (t, (_, name, ty, comps, src)) in tags.iter().zip(&table) {
            let (ty, comps, src) = (*ty, *comps, *src);
            assert_eq!(t.get("Name"), Some(name.as_str()));
            assert_eq!(t.get("offset").unwrap().parse::<u64>().unwrap(), expect);
            let tuples = if matches!(src, Src::Time) { 1 } else { n };
            expect += 8 + tuples * comps * ty.size();
        }
    }

    #[test]
    fn rejects_inconsistent_particles() {
        let dir = test_dir("vtu-bad");
        let mut p = sample::<2>(3);
        p.pressure.pop();
        let e = write_vtu(&dir.join("x.vtu"), &p, 0.0).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(!dir.join("x.vtu").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
