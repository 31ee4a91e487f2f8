//! Output writers of a stability map: CSV, NPY and JSON metadata.
//!
//! [`write_map`] writes, into a directory, for a file stem `S`:
//! * `S.csv`: one line per cell, row-major, columns
//!   `iy,ix,<x name>,<y name>,verdict,code,abscissa` (abscissa in rad/s, `NaN` when not computed);
//! * `S_verdict.npy` (`uint8`, shape `(len(y), len(x))`, codes of [`CellVerdict`]),
//!   `S_abscissa.npy` (`float64`, rad/s, same shape), `S_x.npy`, `S_y.npy` (`float64` axes);
//! * `S.json`: axes (name, label, unit, scale, values), shape and layout, the base parameters
//!   (dimensional SI and ratios), the method, verdict codes and counts, failures, the abbsim
//!   version, the file names, and the boundary crossings and curves if given.
//!
//! NPY files follow format version 1.0 (little-endian, C order), readable by `numpy.load`.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde_json::json;
use thiserror::Error;

use crate::base::{AxisKey, MapBase};
use crate::boundary::Boundary;
use crate::fill::{CellVerdict, StabilityMap};

/// A failure to write an output file.
#[derive(Debug, Error)]
pub enum WriteError {
    /// The file system refused.
    #[error("cannot write `{path}`: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// The plot could not be drawn or encoded.
    #[error("cannot draw `{path}`: {message}")]
    Plot {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

pub(crate) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> WriteError + '_ {
    move |e| WriteError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Bytes of an NPY (format 1.0) file holding a C-ordered array of `descr` (e.g. `<f8`, `|u1`)
/// with this shape, followed by `data` (already in that dtype's little-endian bytes).
pub fn npy_bytes(descr: &str, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_txt = if shape.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_txt}, }}");
    // magic (6) + version (2) + header length (2) + header, padded to a multiple of 64 with
    // spaces and ending in a newline.
    let unpadded = 10 + header.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

/// NPY bytes of f64 values.
pub fn npy_f64(shape: &[usize], values: &[f64]) -> Vec<u8> {
    let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    npy_bytes("<f8", shape, &data)
}

/// NPY bytes of u8 values.
pub fn npy_u8(shape: &[usize], values: &[u8]) -> Vec<u8> {
    npy_bytes("|u1", shape, values)
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    fs::write(path, bytes).map_err(io_err(path))
}

/// The JSON metadata of a map (see the module docs), with the boundary if given.
pub fn metadata<B: MapBase>(
    map: &StabilityMap<B>,
    boundary: Option<&Boundary>,
) -> serde_json::Value {
    let g = &map.grid;
    let axis = |a: &crate::grid::Axis<B::Key>| {
        json!({
            "name": a.param().key_name(),
            "label": a.param().key_label(),
            "unit": a.param().key_unit(),
            "scale": a.scale().name(),
            "len": a.len(),
            "values": a.values(),
        })
    };
    let counts = map.counts();
    let mut codes = serde_json::Map::new();
    let mut count_map = serde_json::Map::new();
    for v in CellVerdict::ALL {
        codes.insert(v.name().to_string(), json!(v.code()));
        count_map.insert(v.name().to_string(), json!(counts[v.code() as usize]));
    }
    let mut meta = json!({
        "abbsim_version": env!("CARGO_PKG_VERSION"),
        "method": map.method,
        "shape": [g.y.len(), g.x.len()],
        "layout": "row-major: cell (iy, ix) at index iy * len(x) + ix; parameters base.with(y, y[iy]).with(x, x[ix])",
        "x": axis(&g.x),
        "y": axis(&g.y),
        "base": g.base.describe(),
        "abscissa_unit": "rad/s",
        "verdict_codes": codes,
        "counts": count_map,
        "failures": map.failures,
        "first_failure": map.first_failure,
        "fallbacks": map.fallbacks,
    });
    if let Some(b) = boundary {
        meta["boundary"] = json!({
            "rel_tol": b.rel_tol,
            "evaluations": b.evaluations,
            "crossings": b.crossings,
            "curves": b.curves,
        });
    }
    meta
}

/// Write `stem.csv`, the four NPY files and `stem.json` into `dir` (created if missing).
/// Returns the paths written.
///
/// # Errors
/// [`WriteError::Io`] naming the file that could not be written.
pub fn write_map<B: MapBase>(
    map: &StabilityMap<B>,
    boundary: Option<&Boundary>,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, WriteError> {
    fs::create_dir_all(dir).map_err(io_err(dir))?;
    let g = &map.grid;
    let (ny, nx) = g.shape();
    let mut written = Vec::new();

    let csv = dir.join(format!("{stem}.csv"));
    {
        let f = fs::File::create(&csv).map_err(io_err(&csv))?;
        let mut w = BufWriter::new(f);
        let e = io_err(&csv);
        writeln!(
            w,
            "iy,ix,{},{},verdict,code,abscissa",
            g.x.param().key_name(),
            g.y.param().key_name()
        )
        .map_err(&e)?;
        for iy in 0..ny {
            for ix in 0..nx {
                let v = map.verdict_at(iy, ix);
                writeln!(
                    w,
                    "{iy},{ix},{:e},{:e},{},{},{:e}",
                    g.x.values()[ix],
                    g.y.values()[iy],
                    v.name(),
                    v.code(),
                    map.abscissa_at(iy, ix)
                )
                .map_err(&e)?;
            }
        }
        w.flush().map_err(&e)?;
    }
    written.push(csv);

    let codes: Vec<u8> = map.verdict.iter().map(|v| v.code()).collect();
    let files: [(String, Vec<u8>); 4] = [
        (format!("{stem}_verdict.npy"), npy_u8(&[ny, nx], &codes)),
        (
            format!("{stem}_abscissa.npy"),
            npy_f64(&[ny, nx], &map.abscissa),
        ),
        (format!("{stem}_x.npy"), npy_f64(&[nx], g.x.values())),
        (format!("{stem}_y.npy"), npy_f64(&[ny], g.y.values())),
    ];
    for (name, bytes) in files {
        let path = dir.join(name);
        write_file(&path, &bytes)?;
        written.push(path);
    }

    let json_path = dir.join(format!("{stem}.json"));
    let mut meta = metadata(map, boundary);
    let mut names: Vec<String> = written
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    names.push(format!("{stem}.json"));
    meta["files"] = json!(names);
    let text = serde_json::to_string_pretty(&meta).map_err(|e| WriteError::Io {
        path: json_path.clone(),
        message: e.to_string(),
    })?;
    write_file(&json_path, text.as_bytes())?;
    written.push(json_path);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_npy_header_is_aligned_and_parsable() {
        let b = npy_f64(&[2, 3], &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + hl]).expect("ascii");
        assert!(header.contains("'shape': (2, 3)"), "{header}");
        assert!(header.ends_with('\n'));
        assert_eq!(b.len(), 10 + hl + 48);
        assert_eq!(&b[10 + hl + 8..10 + hl + 16], &1.0f64.to_le_bytes());
        let v = npy_u8(&[4], &[1, 2, 3, 4]);
        let hl = u16::from_le_bytes([v[8], v[9]]) as usize;
        assert!(
            std::str::from_utf8(&v[10..10 + hl])
                .expect("ascii")
                .contains("(4,)")
        );
    }
}
