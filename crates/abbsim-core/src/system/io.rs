//! The system file, `abbsim-system/1`: a JSON (`.json`) or TOML (`.toml`) file that names an
//! `.npz` file of stationary-frame matrices (feature `io`). The one format of the command
//! line's `--system FILE` and of Python's `System.save`/`System.load`.
//!
//! ```toml
//! format = "abbsim-system/1"        # required, exactly this string
//! matrices = "rotor.npz"            # required, relative to this file's folder: arrays "M", "K"
//!                                   # (n x n float64) and optional "C", "C_rot", "G" (zero if absent)
//! omega = 500.0                     # rad/s, spin speed (required)
//! polar_inertia = 0.03              # kg m^2, optional (needed for the drive torque / a motor)
//! coords = ["x0", "y0", "a0", "b0"] # optional coordinate names (length n); default q0 .. q{n-1}
//!
//! [[nodes]]                         # required: every coordinate in exactly one pair
//! name = "disk"                     # optional, default "node{k}"
//! translation = [0, 1]              # indices of x, y
//! tilt = [2, 3]                     # optional: the tilt pair (a about x, b about y; ROSS's alpha, beta)
//!
//! [[balancers]]                     # any number (0 allowed)
//! node = 0                          # index into nodes
//! n_balls = 2
//! ball_mass = 0.01                  # kg
//! radius = 0.05                     # m
//! drag = 1.0e-4                     # N m s
//! offset = 0.0                      # m, optional
//! tilt_terms = true                 # optional (omit: where the node tilts)
//! mu_static = 0.01                  # optional, dimensionless rolling resistance (default 0)
//! mu_kinetic = 0.008                # optional, <= mu_static (default 0)
//!
//! [[imbalances]]
//! node = 0
//! me = 1.0e-5                       # kg m
//! phase = 0.0                       # rad, optional
//! couple = 0.0                      # kg m^2, optional
//! couple_phase = 0.0                # rad, optional
//! polar_inertia = 0.0               # kg m^2, optional
//!
//! [scales]                          # optional, each default 1.0: factors on M, K, C, C_rot, G
//! mass = 1.0
//! stiffness = 1.0
//! damping = 1.0
//! damping_rotating = 1.0
//! gyroscopic = 1.0
//! ```
//!
//! Everything SI, in the stationary frame (the matrices as an FE code gives them, stored
//! unscaled). JSON has the same keys. Unknown keys and unknown arrays are errors. Loading builds
//! [`StationaryRotor::new`] and [`System::new`], so every check of the door applies; each error
//! names the file and the field (`rotor.toml: balancers[1].radius`, `rotor.npz: M`). The `.npz`
//! may be compressed or not (`np.savez`, `np.savez_compressed`); its arrays are little-endian
//! float64 (`<f8`), C or Fortran order, shape (n, n), n at most [`MAX_NDOF`].

use std::io::Read;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Balancer, Imbalance, MatrixScales, System};
use crate::error::{AbbError, Result};
use crate::model::Node;
use crate::model::rotors::stationary::StationaryRotor;

/// The format string of the file.
pub const FORMAT: &str = "abbsim-system/1";

/// Largest number of rotor coordinates a file may have (an n × n float64 matrix of 4096 is
/// 134 MB; five of them are refused above that before they are read).
pub const MAX_NDOF: usize = 4096;

/// The names of the arrays of the `.npz` file, in the order of [`StationaryRotor::new`].
pub const ARRAYS: [&str; 5] = ["M", "K", "C", "C_rot", "G"];

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileNode {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    translation: [usize; 2],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tilt: Option<[usize; 2]>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileBalancer {
    node: usize,
    n_balls: usize,
    ball_mass: f64,
    radius: f64,
    drag: f64,
    #[serde(default)]
    offset: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tilt_terms: Option<bool>,
    #[serde(default, skip_serializing_if = "is_zero")]
    mu_static: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    mu_kinetic: f64,
}

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileImbalance {
    node: usize,
    me: f64,
    #[serde(default)]
    phase: f64,
    #[serde(default)]
    couple: f64,
    #[serde(default)]
    couple_phase: f64,
    #[serde(default)]
    polar_inertia: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScales {
    #[serde(default = "one")]
    mass: f64,
    #[serde(default = "one")]
    stiffness: f64,
    #[serde(default = "one")]
    damping: f64,
    #[serde(default = "one")]
    damping_rotating: f64,
    #[serde(default = "one")]
    gyroscopic: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSystem {
    format: String,
    matrices: String,
    omega: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    polar_inertia: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    coords: Option<Vec<String>>,
    nodes: Vec<FileNode>,
    #[serde(default)]
    balancers: Vec<FileBalancer>,
    #[serde(default)]
    imbalances: Vec<FileImbalance>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scales: Option<FileScales>,
}

/// An error of the file `path` about `field`: an invalid option named `FILE: FIELD`.
fn bad(path: &Path, field: &str, value: impl ToString, rule: impl Into<String>) -> AbbError {
    AbbError::option(format!("{}: {field}", path.display()), value, rule)
}

/// The error `e` of the door, its name prefixed with the file.
fn in_file(path: &Path, e: AbbError) -> AbbError {
    let f = |name: String| format!("{}: {name}", path.display());
    match e {
        AbbError::Parameter { name, value, rule } => AbbError::Parameter {
            name: f(name),
            value,
            rule,
        },
        AbbError::InvalidOption { name, value, rule } => AbbError::InvalidOption {
            name: f(name),
            value,
            rule,
        },
        other => other,
    }
}

enum Kind {
    Json,
    Toml,
}

fn kind_of(path: &Path) -> Result<Kind> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("json") => Ok(Kind::Json),
        Some(e) if e.eq_ignore_ascii_case("toml") => Ok(Kind::Toml),
        _ => Err(AbbError::option(
            "system",
            path.display(),
            "a system file must end in .json or .toml",
        )),
    }
}

/// Read a system from its file (module docs).
///
/// # Errors
/// [`AbbError::InvalidOption`] naming the file (and the field, `FILE: balancers[1].node`) for a
/// file that cannot be read or parsed, a missing or unknown key, a wrong format string, an
/// `.npz` that cannot be read or holds an array of the wrong type, shape or name;
/// [`AbbError::Parameter`] / [`AbbError::InvalidOption`] of [`StationaryRotor::new`] and
/// [`System::new`] with the file prefixed to the field's name.
pub fn load(path: &Path) -> Result<System> {
    let kind = kind_of(path)?;
    let text = std::fs::read_to_string(path)
        .map_err(|e| AbbError::option("system", path.display(), format!("cannot read: {e}")))?;
    let value: serde_json::Value = match kind {
        Kind::Json => serde_json::from_str(&text)
            .map_err(|e| bad(path, "(file)", "JSON", format!("not valid JSON: {e}")))?,
        Kind::Toml => toml::from_str(&text)
            .map_err(|e| bad(path, "(file)", "TOML", format!("not valid TOML: {e}")))?,
    };
    let spec: FileSystem = serde_path_to_error::deserialize(value).map_err(|e| {
        let field = e.path().to_string();
        let field = if field == "." {
            "(top level)".to_string()
        } else {
            field
        };
        bad(path, &field, "(as given)", e.inner().to_string())
    })?;
    if spec.format != FORMAT {
        return Err(bad(
            path,
            "format",
            &spec.format,
            format!("must be exactly \"{FORMAT}\""),
        ));
    }
    let folder = path.parent().unwrap_or(Path::new(""));
    let npz: PathBuf = folder.join(&spec.matrices);
    let mut arrays = read_npz(&npz)?;
    let n = arrays
        .iter()
        .find(|(name, _)| name == "M")
        .map(|(_, (n, _))| *n)
        .ok_or_else(|| bad(&npz, "M", "missing", "the mass matrix M is required"))?;
    if !arrays.iter().any(|(name, _)| name == "K") {
        return Err(bad(
            &npz,
            "K",
            "missing",
            "the stiffness matrix K is required",
        ));
    }
    for (name, (m, _)) in &arrays {
        if *m != n {
            return Err(bad(
                &npz,
                name,
                format!("{m} x {m}"),
                format!("must be n x n = {n} x {n}, as M"),
            ));
        }
    }
    let mut take = |name: &str| -> Vec<f64> {
        arrays
            .iter()
            .position(|(a, _)| a == name)
            .map(|i| arrays.swap_remove(i).1.1)
            .unwrap_or_default()
    };
    let (m, k, c, c_rot, g) = (take("M"), take("K"), take("C"), take("C_rot"), take("G"));
    let coords = match spec.coords {
        Some(c) if c.len() != n => {
            return Err(bad(
                path,
                "coords",
                format!("{} names", c.len()),
                format!(
                    "must name each of the n = {n} coordinates of {}",
                    npz.display()
                ),
            ));
        }
        Some(c) => c,
        None => (0..n).map(|i| format!("q{i}")).collect(),
    };
    let nodes = spec
        .nodes
        .iter()
        .enumerate()
        .map(|(i, nd)| Node {
            name: nd.name.clone().unwrap_or_else(|| format!("node{i}")),
            translation: nd.translation,
            tilt: nd.tilt,
        })
        .collect();
    let rotor = StationaryRotor::new(coords, m, k, c, c_rot, g, nodes, spec.polar_inertia)
        .map_err(|e| in_file(path, e))?;
    let balancers = spec
        .balancers
        .iter()
        .map(|b| Balancer {
            node: b.node,
            n_balls: b.n_balls,
            ball_mass: b.ball_mass,
            radius: b.radius,
            drag: b.drag,
            offset: b.offset,
            tilt_terms: b.tilt_terms,
            mu_static: b.mu_static,
            mu_kinetic: b.mu_kinetic,
        })
        .collect();
    let imbalances = spec
        .imbalances
        .iter()
        .map(|m| Imbalance {
            node: m.node,
            me: m.me,
            phase: m.phase,
            couple: m.couple,
            couple_phase: m.couple_phase,
            polar_inertia: m.polar_inertia,
        })
        .collect();
    let mut sys =
        System::new(rotor, balancers, imbalances, spec.omega).map_err(|e| in_file(path, e))?;
    if let Some(s) = spec.scales {
        for (name, v, positive) in [
            ("scales.mass", s.mass, true),
            ("scales.stiffness", s.stiffness, true),
            ("scales.damping", s.damping, false),
            ("scales.damping_rotating", s.damping_rotating, false),
            ("scales.gyroscopic", s.gyroscopic, false),
        ] {
            let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
            if !ok {
                return Err(AbbError::parameter(
                    format!("{}: {name}", path.display()),
                    v,
                    if positive {
                        "must be finite and > 0"
                    } else {
                        "must be finite and >= 0"
                    },
                ));
            }
        }
        sys.scales = MatrixScales {
            mass: s.mass,
            stiffness: s.stiffness,
            damping: s.damping,
            damping_rotating: s.damping_rotating,
            gyroscopic: s.gyroscopic,
        };
    }
    Ok(sys)
}

/// Every array of the `.npz` file `path`: (name, (n, row-major n × n values)).
fn read_npz(path: &Path) -> Result<Vec<(String, (usize, Vec<f64>))>> {
    let file = std::fs::File::open(path).map_err(|e| {
        bad(
            path,
            "matrices",
            path.display(),
            format!("cannot open the matrix file: {e}"),
        )
    })?;
    let mut zip = zip::ZipArchive::new(std::io::BufReader::new(file)).map_err(|e| {
        bad(
            path,
            "matrices",
            path.display(),
            format!("not an .npz (zip) file: {e}"),
        )
    })?;
    let names: Vec<String> = zip
        .file_names()
        .map(|n| n.map(|s| s.to_string()))
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| bad(path, "matrices", path.display(), format!("unreadable: {e}")))?;
    let mut out = Vec::new();
    for member in names {
        let name = member.strip_suffix(".npy").unwrap_or(&member).to_string();
        if !ARRAYS.contains(&name.as_str()) {
            return Err(bad(
                path,
                &name,
                "an unknown array",
                format!("the arrays are {}", ARRAYS.join(", ")),
            ));
        }
        if out.iter().any(|(a, _)| *a == name) {
            return Err(bad(path, &name, "twice", "each array at most once"));
        }
        let mut f = zip
            .by_name(&member)
            .map_err(|e| bad(path, &name, "unreadable", e.to_string()))?;
        // bounded: the header is read first, the data only if its size fits the bound
        let a = read_npy(&mut f).map_err(|rule| bad(path, &name, "(array)", rule))?;
        out.push((name, a));
    }
    Ok(out)
}

/// One `.npy` array: little-endian float64, shape (n, n), n ≤ [`MAX_NDOF`]; the values
/// row-major. Errors are the rule broken, in words.
fn read_npy(r: &mut impl Read) -> std::result::Result<(usize, Vec<f64>), String> {
    let mut magic = [0u8; 8];
    r.read_exact(&mut magic)
        .map_err(|e| format!("not an .npy array: {e}"))?;
    if &magic[..6] != b"\x93NUMPY" {
        return Err("not an .npy array (no \\x93NUMPY magic)".into());
    }
    let header_len = match magic[6] {
        1 => {
            let mut b = [0u8; 2];
            r.read_exact(&mut b).map_err(|e| e.to_string())?;
            u16::from_le_bytes(b) as usize
        }
        2 | 3 => {
            let mut b = [0u8; 4];
            r.read_exact(&mut b).map_err(|e| e.to_string())?;
            u32::from_le_bytes(b) as usize
        }
        v => {
            return Err(format!(
                ".npy format version {v} is not supported (1, 2, 3)"
            ));
        }
    };
    if header_len > 1 << 16 {
        return Err(format!("an .npy header of {header_len} bytes is too long"));
    }
    let mut h = vec![0u8; header_len];
    r.read_exact(&mut h).map_err(|e| e.to_string())?;
    let h = String::from_utf8_lossy(&h);
    let field = |key: &str| -> Option<String> {
        let at = h.find(&format!("'{key}'"))? + key.len() + 2;
        let rest = h[at..].trim_start().strip_prefix(':')?.trim_start();
        let end = if rest.starts_with('(') {
            rest.find(')')? + 1
        } else {
            rest.find([',', '}'])?
        };
        Some(rest[..end].trim().to_string())
    };
    let descr = field("descr").ok_or("the .npy header has no descr")?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    if descr != "<f8" && descr != "f8" {
        return Err(format!(
            "dtype {descr}: the matrices must be little-endian float64 (<f8)"
        ));
    }
    let fortran = match field("fortran_order").as_deref() {
        Some("False") => false,
        Some("True") => true,
        other => return Err(format!("fortran_order {other:?} is not True or False")),
    };
    let shape = field("shape").ok_or("the .npy header has no shape")?;
    let dims: Vec<usize> = shape
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("shape {shape} is not a tuple of whole numbers"))?;
    let n = match dims.as_slice() {
        [a, b] if a == b => *a,
        _ => return Err(format!("shape {shape}: must be square (n, n)")),
    };
    if n > MAX_NDOF {
        return Err(format!(
            "shape {shape}: at most {MAX_NDOF} x {MAX_NDOF} coordinates ({} MB each)",
            MAX_NDOF * MAX_NDOF * 8 / 1_000_000
        ));
    }
    let mut bytes = vec![0u8; n * n * 8];
    r.read_exact(&mut bytes)
        .map_err(|e| format!("shape {shape}: the data is shorter than n x n float64 ({e})"))?;
    let mut extra = [0u8; 1];
    if r.read(&mut extra).map_err(|e| e.to_string())? != 0 {
        return Err(format!(
            "shape {shape}: more data than n x n float64 values"
        ));
    }
    let v: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            f64::from_le_bytes(b)
        })
        .collect();
    Ok((
        n,
        if fortran {
            (0..n * n).map(|i| v[(i % n) * n + i / n]).collect()
        } else {
            v
        },
    ))
}

/// Write `system` as the file `path` (`.json` or `.toml`, module docs) and its matrices as the
/// uncompressed `.npz` `matrices` (relative to `path`'s folder), unscaled, with its scales.
///
/// # Errors
/// [`AbbError::InvalidOption`] naming `system` for a path that is not `.json`/`.toml` or a file
/// that cannot be written.
pub fn save(system: &System, path: &Path, matrices: &str) -> Result<()> {
    let kind = kind_of(path)?;
    let r = &system.rotor;
    let s = &system.scales;
    let spec = FileSystem {
        format: FORMAT.to_string(),
        matrices: matrices.to_string(),
        omega: system.omega,
        polar_inertia: r.polar_inertia,
        coords: Some(r.coords.clone()),
        nodes: r
            .nodes
            .iter()
            .map(|n| FileNode {
                name: Some(n.name.clone()),
                translation: n.translation,
                tilt: n.tilt,
            })
            .collect(),
        balancers: system
            .balancers
            .iter()
            .map(|b| FileBalancer {
                node: b.node,
                n_balls: b.n_balls,
                ball_mass: b.ball_mass,
                radius: b.radius,
                drag: b.drag,
                offset: b.offset,
                tilt_terms: b.tilt_terms,
                mu_static: b.mu_static,
                mu_kinetic: b.mu_kinetic,
            })
            .collect(),
        imbalances: system
            .imbalances
            .iter()
            .map(|m| FileImbalance {
                node: m.node,
                me: m.me,
                phase: m.phase,
                couple: m.couple,
                couple_phase: m.couple_phase,
                polar_inertia: m.polar_inertia,
            })
            .collect(),
        scales: Some(FileScales {
            mass: s.mass,
            stiffness: s.stiffness,
            damping: s.damping,
            damping_rotating: s.damping_rotating,
            gyroscopic: s.gyroscopic,
        }),
    };
    let fail = |e: String| AbbError::option("system", path.display(), e);
    let text = match kind {
        Kind::Json => serde_json::to_string_pretty(&spec).map_err(|e| fail(e.to_string()))?,
        Kind::Toml => toml::to_string(&spec).map_err(|e| fail(e.to_string()))?,
    };
    let npz = path.parent().unwrap_or(Path::new("")).join(matrices);
    let n = r.coords.len();
    let file = std::fs::File::create(&npz)
        .map_err(|e| AbbError::option("system", npz.display(), format!("cannot write: {e}")))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let zfail = |e: &dyn std::fmt::Display| {
        AbbError::option("system", npz.display(), format!("cannot write: {e}"))
    };
    for (name, m) in ARRAYS.iter().zip([
        &r.mass,
        &r.stiffness,
        &r.damping,
        &r.damping_rotating,
        &r.gyroscopic,
    ]) {
        zip.start_file(format!("{name}.npy"), opts)
            .map_err(|e| zfail(&e))?;
        std::io::Write::write_all(&mut zip, &npy_bytes(n, m)).map_err(|e| zfail(&e))?;
    }
    zip.finish().map_err(|e| zfail(&e))?;
    std::fs::write(path, text).map_err(|e| fail(format!("cannot write: {e}")))?;
    Ok(())
}

/// An `.npy` (version 1) of the row-major n × n float64 matrix `m`.
fn npy_bytes(n: usize, m: &[f64]) -> Vec<u8> {
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {n}), }}");
    // magic (6) + version (2) + length (2) + header + '\n', padded to a multiple of 64
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * m.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in m {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    fn replaced(b: &[u8], from: &str, to: &str) -> Vec<u8> {
        let at = b
            .windows(from.len())
            .position(|w| w == from.as_bytes())
            .expect("present");
        let mut out = b[..at].to_vec();
        out.extend_from_slice(to.as_bytes());
        out.extend_from_slice(&b[at + from.len()..]);
        out
    }

    #[test]
    fn npy_round_trip_fortran_order_and_refusals() {
        let m = [1.0, 2.0, 3.0, 4.0];
        let b = npy_bytes(2, &m);
        assert_eq!((b.len() - 32) % 64, 0, "header padded to 64 bytes");
        let (n, v) = read_npy(&mut b.as_slice()).expect("read");
        assert_eq!((n, v.as_slice()), (2, &m[..]));
        let f = replaced(&b, "'fortran_order': False", "'fortran_order': True ");
        let (_, v) = read_npy(&mut f.as_slice()).expect("read");
        assert_eq!(v, vec![1.0, 3.0, 2.0, 4.0]);
        let e = read_npy(&mut replaced(&b, "<f8", "<f4").as_slice()).expect_err("f4");
        assert!(e.contains("float64"), "{e}");
        let e = read_npy(&mut replaced(&b, "(2, 2)", "(2, 3)").as_slice()).expect_err("shape");
        assert!(e.contains("square"), "{e}");
        let e = read_npy(&mut &b[..b.len() - 8]).expect_err("short");
        assert!(e.contains("shorter"), "{e}");
        let big = replaced(&b, "(2, 2)", "(9999, 9999)");
        let e = read_npy(&mut big.as_slice()).expect_err("too large");
        assert!(e.contains("at most 4096"), "{e}");
    }

    #[test]
    fn save_then_load_is_the_system() {
        let dir = std::env::temp_dir().join(format!("abbsim-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        for p in [
            Params::paper(),
            Params::paper().with_rotor(crate::RotorKind::RigidTwoPlane),
        ] {
            let mut s = System::from_params(&p).expect("system");
            s.scales.stiffness = 1.25;
            for ext in ["json", "toml"] {
                let path = dir.join(format!("sys.{ext}"));
                save(&s, &path, "sys.npz").expect("save");
                assert_eq!(load(&path).expect("load"), s, "{ext}");
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
